#include "ArrayFile.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace travex::learning::detail {

namespace {

constexpr char kMagic[8] = {'T', 'R', 'V', 'X', 'A', 'R', 'R', '1'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::size_t elementSize(std::uint8_t type) { return type == 2 ? 8 : 4; }

}  // namespace

void ArrayWriter::header(const std::string& name, std::uint8_t type, std::uint64_t rows,
                         std::uint64_t cols) {
  put(body_, static_cast<std::uint32_t>(name.size()));
  body_ += name;
  put(body_, type);
  put(body_, rows);
  put(body_, cols);
  ++count_;
}

void ArrayWriter::add(const std::string& name, const float* data, std::uint64_t rows,
                      std::uint64_t cols) {
  header(name, 1, rows, cols);
  body_.append(reinterpret_cast<const char*>(data), rows * cols * sizeof(float));
}
void ArrayWriter::add(const std::string& name, const double* data, std::uint64_t rows,
                      std::uint64_t cols) {
  header(name, 2, rows, cols);
  body_.append(reinterpret_cast<const char*>(data), rows * cols * sizeof(double));
}
void ArrayWriter::add(const std::string& name, const int* data, std::uint64_t rows,
                      std::uint64_t cols) {
  static_assert(sizeof(int) == 4, "int must be 32-bit");
  header(name, 3, rows, cols);
  body_.append(reinterpret_cast<const char*>(data), rows * cols * sizeof(int));
}

void ArrayWriter::write(const std::filesystem::path& file) const {
  std::string out(kMagic, sizeof(kMagic));
  put(out, kVersion);
  put(out, count_);
  out += body_;
  put(out, fnv1a(out.data(), out.size()));
  writeTextAtomically(file, out);
}

ArrayReader::ArrayReader(const std::filesystem::path& file) : file_(file.string()) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InvalidInput(file_ + ": cannot read the cost model array file");
  data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  const std::size_t min_size = sizeof(kMagic) + 8 + 8;
  if (data_.size() < min_size || std::memcmp(data_.data(), kMagic, sizeof(kMagic)) != 0)
    throw InvalidInput(file_ + ": not a travex cost model array file (or truncated)");
  std::uint64_t stored = 0;
  std::memcpy(&stored, data_.data() + data_.size() - 8, 8);
  if (fnv1a(data_.data(), data_.size() - 8) != stored)
    throw InvalidInput(file_ + ": checksum mismatch (the file is truncated or corrupt)");
  std::size_t pos = sizeof(kMagic);
  const std::size_t end = data_.size() - 8;
  auto take = [&](void* dst, std::size_t n) {
    if (pos + n > end) throw InvalidInput(file_ + ": truncated array table");
    std::memcpy(dst, data_.data() + pos, n);
    pos += n;
  };
  std::uint32_t version = 0, count = 0;
  take(&version, 4);
  if (version != kVersion)
    throw InvalidInput(file_ + ": array file version " + std::to_string(version) +
                       ", this travex reads version " + std::to_string(kVersion));
  take(&count, 4);
  for (std::uint32_t a = 0; a < count; ++a) {
    std::uint32_t len = 0;
    take(&len, 4);
    if (len > 1024) throw InvalidInput(file_ + ": corrupt array name");
    std::string name(len, '\0');
    take(name.data(), len);
    Entry e{};
    take(&e.type, 1);
    take(&e.rows, 8);
    take(&e.cols, 8);
    if (e.type < 1 || e.type > 3)
      throw InvalidInput(file_ + ": corrupt array type for '" + name + "'");
    const std::size_t bytes = e.rows * e.cols * elementSize(e.type);
    if (e.rows != 0 && (e.cols > end || bytes / e.rows / elementSize(e.type) != e.cols))
      throw InvalidInput(file_ + ": corrupt array size for '" + name + "'");
    e.offset = pos;
    if (pos + bytes > end) throw InvalidInput(file_ + ": array '" + name + "' is truncated");
    pos += bytes;
    entries_[name] = e;
  }
}

const ArrayReader::Entry& ArrayReader::find(const std::string& name, std::uint8_t type,
                                            std::uint64_t rows, std::uint64_t cols) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) throw InvalidInput(file_ + ": array '" + name + "' is missing");
  const Entry& e = it->second;
  if (e.type != type || e.rows != rows || e.cols != cols)
    throw InvalidInput(file_ + ": array '" + name + "' has shape " + std::to_string(e.rows) + "x" +
                       std::to_string(e.cols) + ", expected " + std::to_string(rows) + "x" +
                       std::to_string(cols));
  return e;
}

std::vector<float> ArrayReader::f32(const std::string& name, std::uint64_t rows,
                                    std::uint64_t cols) const {
  const Entry& e = find(name, 1, rows, cols);
  std::vector<float> v(rows * cols);
  if (!v.empty()) std::memcpy(v.data(), data_.data() + e.offset, v.size() * sizeof(float));
  return v;
}
std::vector<double> ArrayReader::f64(const std::string& name, std::uint64_t rows,
                                     std::uint64_t cols) const {
  const Entry& e = find(name, 2, rows, cols);
  std::vector<double> v(rows * cols);
  if (!v.empty()) std::memcpy(v.data(), data_.data() + e.offset, v.size() * sizeof(double));
  return v;
}
std::vector<int> ArrayReader::i32(const std::string& name, std::uint64_t rows,
                                  std::uint64_t cols) const {
  const Entry& e = find(name, 3, rows, cols);
  std::vector<int> v(rows * cols);
  if (!v.empty()) std::memcpy(v.data(), data_.data() + e.offset, v.size() * sizeof(int));
  return v;
}

}  // namespace travex::learning::detail
