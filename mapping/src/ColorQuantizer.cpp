#include "travex/mapping/ColorQuantizer.hpp"

#include <cmath>

namespace travex::mapping {

namespace {

constexpr std::array<Rgb8, kDescriptorBins> kPrototypes{{{55, 55, 55},
                                                         {230, 230, 230},
                                                         {135, 135, 132},
                                                         {165, 60, 50},
                                                         {85, 62, 45},
                                                         {195, 170, 125},
                                                         {125, 110, 65},
                                                         {85, 140, 55},
                                                         {45, 75, 35}}};
constexpr std::array<const char*, kDescriptorBins> kNames{
    "dark", "white", "gray", "red", "dark brown", "tan", "straw", "green", "dark green"};

/// Weight of the lightness difference in the prototype distance (see the header).
constexpr float kLightnessWeight = 0.5f;

/// sRGB 8-bit → linear [0, 1].
const std::array<float, 256>& linearTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

float labF(float t) {
  constexpr float kEps = 216.0f / 24389.0f;
  constexpr float kKappa = 24389.0f / 27.0f;
  return t > kEps ? std::cbrt(t) : (kKappa * t + 16.0f) / 116.0f;
}

struct PrototypeLab {
  std::array<std::array<float, 3>, kDescriptorBins> lab{};
};

const PrototypeLab& prototypeLab() {
  static const PrototypeLab p = [] {
    PrototypeLab out;
    for (int b = 0; b < kDescriptorBins; ++b)
      out.lab[static_cast<std::size_t>(b)] =
          ColorQuantizer::toLab(kPrototypes[static_cast<std::size_t>(b)]);
    return out;
  }();
  return p;
}

}  // namespace

std::array<float, 3> ColorQuantizer::toLab(const Rgb8& c) {
  const auto& lin = linearTable();
  const float r = lin[c.r], g = lin[c.g], b = lin[c.b];
  // sRGB (D65) → XYZ, normalised by the D65 white point.
  const float x = (0.4124564f * r + 0.3575761f * g + 0.1804375f * b) / 0.95047f;
  const float y = 0.2126729f * r + 0.7151522f * g + 0.0721750f * b;
  const float z = (0.0193339f * r + 0.1191920f * g + 0.9503041f * b) / 1.08883f;
  const float fx = labF(x), fy = labF(y), fz = labF(z);
  return {116.0f * fy - 16.0f, 500.0f * (fx - fy), 200.0f * (fy - fz)};
}

int ColorQuantizer::quantize(const Rgb8& c) {
  const auto lab = toLab(c);
  const auto& protos = prototypeLab().lab;
  int best = 0;
  float best_d = INFINITY;
  for (int b = 0; b < kDescriptorBins; ++b) {
    const auto& p = protos[static_cast<std::size_t>(b)];
    const float dl = kLightnessWeight * (lab[0] - p[0]);
    const float da = lab[1] - p[1], db = lab[2] - p[2];
    const float d = dl * dl + da * da + db * db;
    if (d < best_d) {
      best_d = d;
      best = b;
    }
  }
  return best;
}

Rgb8 ColorQuantizer::prototypeColor(int bin) {
  if (bin < 0 || bin >= kDescriptorBins) return Rgb8{0, 0, 0};
  return kPrototypes[static_cast<std::size_t>(bin)];
}

const char* ColorQuantizer::prototypeName(int bin) {
  if (bin < 0 || bin >= kDescriptorBins) return "?";
  return kNames[static_cast<std::size_t>(bin)];
}

}  // namespace travex::mapping
