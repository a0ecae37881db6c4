// Leica PTX (Cyclone ASCII export), read by hand and streamed: one scan header at a time, points
// parsed straight from a block buffer, so a 10⁸-point file needs one chunk of memory.
//
// Each scan: columns, rows, the scanner position (3 values), the scanner axes (3 lines of 3), a
// 4×4 registration matrix, then columns·rows lines `x y z [intensity [r g b]]` in scanner
// coordinates. The matrix acts on ROW vectors with its translation in the last row,
// p' = [x y z 1]·M, and need not be rigid. The position and axes lines repeat what the matrix
// says, so only the matrix is applied (once); the scan's sensor origin is M's translation, the
// scanner position in the registered frame. "0 0 0" marks a no-return cell: dropped, counted.

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>

#include "Readers.hpp"
#include "travex/core/Error.hpp"

namespace travex::perception::detail {
namespace {

/// Buffered line reader over a FILE*; lines are views valid until the next call.
class LineReader {
 public:
  explicit LineReader(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "rb")) {
    buffer_.resize(kBlock);
  }
  ~LineReader() {
    if (file_) std::fclose(file_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  [[nodiscard]] bool ok() const { return file_ != nullptr; }
  [[nodiscard]] std::size_t lineNumber() const { return line_; }

  /// The next line without its end-of-line characters, or false at the end of the file.
  bool next(std::string_view& line) {
    for (;;) {
      const char* begin = buffer_.data() + pos_;
      const char* nl = static_cast<const char*>(std::memchr(begin, '\n', end_ - pos_));
      if (nl) {
        std::size_t len = static_cast<std::size_t>(nl - begin);
        pos_ += len + 1;
        if (len > 0 && begin[len - 1] == '\r') --len;
        line = std::string_view(begin, len);
        ++line_;
        return true;
      }
      if (eof_) {
        if (pos_ >= end_) return false;
        std::size_t len = end_ - pos_;
        pos_ = end_;
        if (len > 0 && begin[len - 1] == '\r') --len;
        line = std::string_view(begin, len);
        ++line_;
        return true;
      }
      refill();
    }
  }

 private:
  static constexpr std::size_t kBlock = std::size_t{1} << 20;

  void refill() {
    // Move the unfinished tail to the front, grow when one line fills the whole buffer.
    const std::size_t tail = end_ - pos_;
    std::memmove(buffer_.data(), buffer_.data() + pos_, tail);
    pos_ = 0;
    end_ = tail;
    if (end_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
    end_ += got;
    if (got == 0) eof_ = true;
  }

  std::FILE* file_;
  std::string buffer_;
  std::size_t pos_ = 0, end_ = 0, line_ = 0;
  bool eof_ = false;
};

/// Splits a line into up to `max` numbers. @return how many were read, or -1 on a non-number.
int parseNumbers(std::string_view line, double* out, int max) {
  const char* p = line.data();
  const char* end = p + line.size();
  int n = 0;
  for (;;) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == ',')) ++p;
    if (p == end) return n;
    if (n == max) return max + 1;  // more values than expected
    if (*p == '+') ++p;            // from_chars rejects a leading '+'
    const auto res = std::from_chars(p, end, out[n]);
    if (res.ec == std::errc::result_out_of_range) {
      out[n] = std::strtod(std::string(p, end).c_str(), nullptr);  // ±inf or a denormal
    } else if (res.ec != std::errc()) {
      return -1;
    }
    p = res.ptr;
    if (p < end && !(*p == ' ' || *p == '\t' || *p == ',')) return -1;  // "1.2abc"
    ++n;
  }
}

bool blank(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

class PtxSource final : public CloudSource {
 public:
  explicit PtxSource(std::filesystem::path path) : path_(std::move(path)), in_(path_) {
    if (!in_.ok()) throw InvalidInput(path_.string() + ": cannot open: " + std::strerror(errno));
  }

  std::optional<ColoredCloud> next(std::size_t max_points) override {
    for (;;) {
      while (remaining_ == 0)
        if (!readHeader()) return std::nullopt;
      ColoredCloud chunk = readPoints(max_points);
      if (!chunk.empty()) return chunk;  // a chunk of only no-return cells: read on
    }
  }

 private:
  ColoredCloud readPoints(std::size_t max_points) {
    ColoredCloud chunk;
    chunk.frame = "file";
    chunk.scan_index = scan_ - 1;
    chunk.T_frame_sensor = T_frame_scanner_;
    chunk.sensor_origin = T_frame_scanner_.translation();
    const std::size_t want = std::min<std::size_t>(max_points, remaining_);
    chunk.points.reserve(want);
    if (values_ == 7) chunk.colors.reserve(want);
    if (values_ >= 4) chunk.intensities.reserve(want);
    while (chunk.points.size() < want && remaining_ > 0) {
      std::string_view line;
      if (!in_.next(line)) {
        std::ostringstream msg;
        msg << path_.string() << ": scan " << scan_ << " ends after " << (total_ - remaining_)
            << " of " << total_ << " points (truncated file)";
        throw InvalidInput(msg.str());
      }
      if (blank(line)) continue;
      double v[7];
      const int n = parseNumbers(line, v, 7);
      if (values_ == 0) {
        if (n != 3 && n != 4 && n != 7) fail("a point 'x y z [intensity [r g b]]'", line);
        values_ = n;
        if (values_ == 7) chunk.colors.reserve(want);
        if (values_ >= 4) chunk.intensities.reserve(want);
      } else if (n != values_) {
        fail("a point of " + std::to_string(values_) + " values as the scan's first", line);
      }
      --remaining_;
      ++records_read_;
      if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) {
        ++rejected_.no_return;
        continue;
      }
      const Eigen::Vector3d p(v[0], v[1], v[2]);
      chunk.points.push_back(identity_ ? p : Eigen::Vector3d(T_frame_scanner_ * p));
      if (values_ >= 4) chunk.intensities.push_back(static_cast<float>(v[3]));
      if (values_ == 7) chunk.colors.push_back(Rgb8{channel(v[4]), channel(v[5]), channel(v[6])});
    }
    return chunk;
  }

  static std::uint8_t channel(double c) {
    if (!(c >= 0.0)) return 0;
    return static_cast<std::uint8_t>(std::lround(std::min(c, 255.0)));
  }

  [[noreturn]] void fail(const std::string& expected, std::string_view got) const {
    std::ostringstream msg;
    std::string shown(got.substr(0, 60));
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    msg << path_.string() << ":" << in_.lineNumber() << ": expected " << expected << " in scan "
        << scan_ << ", got '" << shown << "'";
    throw InvalidInput(msg.str());
  }

  /// The next non-blank line with exactly `count` numbers; false at a clean end of file (only
  /// allowed when `eof_ok`).
  bool headerLine(double* out, int count, const char* what, bool eof_ok) {
    std::string_view line;
    do {
      if (!in_.next(line)) {
        if (eof_ok) return false;
        std::ostringstream msg;
        msg << path_.string() << ": header of scan " << scan_ << " ends before its " << what
            << " (truncated file)";
        throw InvalidInput(msg.str());
      }
    } while (blank(line));
    if (parseNumbers(line, out, count) != count)
      fail(std::string(what) + " (" + std::to_string(count) + " numbers)", line);
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(out[i])) fail(std::string(what) + " (finite numbers)", line);
    return true;
  }

  /// Reads the next scan header; false at the end of the file.
  bool readHeader() {
    double cols = 0, rows = 0, v[4];
    ++scan_;
    if (!headerLine(&cols, 1, "column count", true)) {
      --scan_;
      return false;
    }
    headerLine(&rows, 1, "row count", false);
    const auto count_ok = [](double c) { return c >= 0 && c == std::floor(c) && c <= 1e12; };
    if (!count_ok(cols) || !count_ok(rows)) {
      std::ostringstream msg;
      msg << path_.string() << ": scan " << scan_ << " has an invalid size " << cols << " x "
          << rows;
      throw InvalidInput(msg.str());
    }
    headerLine(v, 3, "scanner position", false);
    for (int i = 0; i < 3; ++i) headerLine(v, 3, "scanner axis", false);
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      headerLine(v, 4, "registration matrix row", false);
      for (int c = 0; c < 4; ++c) m(r, c) = v[c];
    }
    // Row-vector convention: p' = [p 1]·M, i.e. column-vector matrix Mᵀ.
    const Eigen::Matrix4d a = m.transpose();
    const bool affine = std::abs(a(3, 0)) < 1e-9 && std::abs(a(3, 1)) < 1e-9 &&
                        std::abs(a(3, 2)) < 1e-9 && std::abs(a(3, 3) - 1.0) < 1e-9;
    if (!affine || std::abs(a.topLeftCorner<3, 3>().determinant()) < 1e-12) {
      std::ostringstream msg;
      msg << path_.string() << ": scan " << scan_
          << " has a registration matrix that is not an invertible affine transform";
      throw InvalidInput(msg.str());
    }
    T_frame_scanner_.matrix() = a;
    identity_ = a.isIdentity(0.0);
    total_ = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
    remaining_ = total_;
    values_ = 0;
    return true;
  }

  std::filesystem::path path_;
  LineReader in_;
  int scan_ = 0;               // 1-based number of the current scan
  std::size_t total_ = 0;      // points of the current scan
  std::size_t remaining_ = 0;  // points of the current scan not read yet
  int values_ = 0;             // values per point line in the current scan (3, 4 or 7)
  bool identity_ = true;
  Eigen::Affine3d T_frame_scanner_ = Eigen::Affine3d::Identity();
};

}  // namespace

std::unique_ptr<CloudSource> openPtx(const std::filesystem::path& path) {
  return std::make_unique<PtxSource>(path);
}

}  // namespace travex::perception::detail
