#pragma once
// Helpers for perception tests: a temporary folder removed at the end, the message of an expected
// InvalidInput, and writers for small hand-made files (so bad and exotic inputs are tested with
// exact known content).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"
#include "travex/core/Error.hpp"

namespace travex::perception::test {

namespace fs = std::filesystem;

// The temporary folder and whole-file helpers are the CLI tests' (tests/tools/RunTravex.hpp).
using travex::test::lineCount;
using travex::test::slurp;
using travex::test::TempDir;
using travex::test::writeFile;

/// The message of the InvalidInput that `f` throws, "" when it throws none (other exceptions
/// propagate and fail the test).
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

/// Appends the raw bytes of a value.
template <typename T>
void appendRaw(std::string& bytes, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  bytes.append(buf, sizeof(T));
}

/// Header of a PCD v0.7 file.
inline std::string pcdHeader(const std::string& fields, const std::string& sizes,
                             const std::string& types, int width, int height,
                             const std::string& data,
                             const std::string& viewpoint = "0 0 0 1 0 0 0") {
  std::string counts;
  std::size_t n = 1;
  for (char c : fields) n += c == ' ';
  for (std::size_t i = 0; i < n; ++i) counts += (i ? " 1" : "1");
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT " + viewpoint + "\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data + "\n";
}

/// Random bytes of a given length (a "garbage" file).
inline std::string garbage(std::size_t n, unsigned seed = 7) {
  std::mt19937 gen(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(gen() & 0xFF);
  return s;
}

inline std::string sharedData(const std::string& rel) {
  return std::string(TRAVEX_SHARED_DATA) + rel;
}

#define TRAVEX_REQUIRE_FILE(path)                                                        \
  do {                                                                                   \
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "test data missing: " << (path); \
  } while (0)

}  // namespace travex::perception::test
