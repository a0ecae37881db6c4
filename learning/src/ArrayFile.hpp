#pragma once
// Checksummed binary array files of the saved cost model (private to the learning module).
//
// Layout: "TRVXARR1", uint32 version, uint32 array count; per array: uint32 name length, name,
// uint8 type (1 = f32, 2 = f64, 3 = i32), uint64 rows, uint64 cols, little-endian data
// (column-major); trailer: uint64 FNV-1a of every preceding byte.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace travex::learning::detail {

class ArrayWriter {
 public:
  void add(const std::string& name, const float* data, std::uint64_t rows, std::uint64_t cols);
  void add(const std::string& name, const double* data, std::uint64_t rows, std::uint64_t cols);
  void add(const std::string& name, const int* data, std::uint64_t rows, std::uint64_t cols);
  /// Writes the file atomically. @throws InvalidInput.
  void write(const std::filesystem::path& file) const;

 private:
  void header(const std::string& name, std::uint8_t type, std::uint64_t rows, std::uint64_t cols);
  std::string body_;
  std::uint32_t count_ = 0;
};

class ArrayReader {
 public:
  /// Reads and verifies a file. @throws InvalidInput naming it when it is missing, truncated,
  /// corrupt (checksum) or of another version.
  explicit ArrayReader(const std::filesystem::path& file);
  /// An array of the given type and shape. @throws InvalidInput when missing or of another shape.
  [[nodiscard]] std::vector<float> f32(const std::string& name, std::uint64_t rows,
                                       std::uint64_t cols) const;
  [[nodiscard]] std::vector<double> f64(const std::string& name, std::uint64_t rows,
                                        std::uint64_t cols) const;
  [[nodiscard]] std::vector<int> i32(const std::string& name, std::uint64_t rows,
                                     std::uint64_t cols) const;

 private:
  struct Entry {
    std::uint8_t type;
    std::uint64_t rows, cols;
    std::size_t offset;
  };
  const Entry& find(const std::string& name, std::uint8_t type, std::uint64_t rows,
                    std::uint64_t cols) const;
  std::string file_;
  std::string data_;
  std::map<std::string, Entry> entries_;
};

}  // namespace travex::learning::detail
