#pragma once
// Helpers for perception tests: a temporary folder removed at the end, and writers for small
// hand-made files (so bad and exotic inputs are tested with exact known content).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace travex::perception::test {

namespace fs = std::filesystem;

/// A fresh folder under the system temp dir, removed with its content on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("travex-perception-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] fs::path file(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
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
