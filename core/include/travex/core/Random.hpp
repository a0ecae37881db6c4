#pragma once
// Seeded randomness. One run seed is split into independent per-module streams so that adding a
// draw in one module does not change another module's numbers.

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

namespace travex {

using Rng = std::mt19937_64;

/// SplitMix64 finaliser: a well-mixed 64-bit hash of x.
inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A generator for the named stream of a run seed (e.g. makeRng(seed, "camera")).
inline Rng makeRng(std::uint64_t seed, std::string_view stream) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the stream name
  for (char c : stream) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return Rng(splitMix64(seed ^ splitMix64(h)));
}

/// Standard normal draw that does not depend on the standard library's distribution internals
/// (Box–Muller on two uniform draws), so a seed reproduces across toolchains.
inline double standardNormal(Rng& rng) {
  constexpr double kTwoPi = 6.283185307179586;
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  const double u2 = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

/// Uniform double in [0, 1).
inline double uniform01(Rng& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

/// Uniform integer in [0, n) (n > 0), independent of the standard library's distributions.
inline std::uint64_t uniformIndex(Rng& rng, std::uint64_t n) {
  return static_cast<std::uint64_t>(uniform01(rng) * static_cast<double>(n)) % n;
}

}  // namespace travex
