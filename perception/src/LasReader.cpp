#include "travex/perception/LasReader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "travex/core/Error.hpp"

namespace travex::perception {

namespace {

constexpr std::size_t kHeaderMin = 227;  // LAS 1.0–1.2 public header block

/// Byte layout of a point format: minimum record length and field offsets (−1: absent).
struct Layout {
  std::size_t min_length;
  int gps;  ///< GPS time (double)
  int rgb;  ///< red, green, blue (uint16 each)
};

const Layout* layoutOf(int format) {
  // ASPRS LAS 1.4 R15, Tables 7–17. Formats 0–5: 20-byte core (X, Y, Z, intensity, flags,
  // classification, scan angle rank, user data, point source); 6–10: 30-byte core with GPS time.
  static const Layout kLayouts[] = {
      {20, -1, -1},  // 0
      {28, 20, -1},  // 1
      {26, -1, 20},  // 2
      {34, 20, 28},  // 3
      {57, 20, -1},  // 4: 1 + wave packet
      {63, 20, 28},  // 5: 3 + wave packet
      {30, 22, -1},  // 6
      {36, 22, 30},  // 7
      {38, 22, 30},  // 8: 7 + NIR
      {59, 22, -1},  // 9: 6 + wave packet
      {67, 22, 30},  // 10: 8 + wave packet
  };
  if (format < 0 || format > 10) return nullptr;
  return &kLayouts[format];
}

template <typename T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;  // LAS is little-endian, as is every platform travex builds on
}

std::string trimmed(const unsigned char* p, std::size_t n) {
  std::string s(reinterpret_cast<const char*>(p), n);
  s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string lazMessage(const std::filesystem::path& path, const std::string& why) {
  return path.string() + ": " + why +
         " needs LASzip, which Debian 12 does not package; decompress it to .las elsewhere "
         "(e.g. `pdal translate in.laz out.las` or `laszip -i in.laz -o out.las`)";
}

}  // namespace

bool LasHeader::hasColor() const { return layoutOf(point_format)->rgb >= 0; }
bool LasHeader::hasGpsTime() const { return layoutOf(point_format)->gps >= 0; }

LasHeader readLasHeader(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr)
    throw InvalidInput(path.string() + ": cannot open LAS file: " + std::strerror(errno));
  unsigned char h[375] = {};
  const std::size_t got = std::fread(h, 1, sizeof h, f);
  std::fseek(f, 0, SEEK_END);
  const long end = std::ftell(f);
  std::fclose(f);
  const std::uint64_t size = end < 0 ? 0 : static_cast<std::uint64_t>(end);
  if (got < 4 || std::memcmp(h, "LASF", 4) != 0)
    throw InvalidInput(path.string() + ": not a LAS file (no LASF signature)");
  if (got < kHeaderMin)
    throw InvalidInput(path.string() + ": LAS file is truncated (" + std::to_string(size) +
                       " bytes, shorter than the 227-byte header)");

  LasHeader hd;
  hd.version_major = h[24];
  hd.version_minor = h[25];
  hd.system_identifier = trimmed(h + 26, 32);
  hd.generating_software = trimmed(h + 58, 32);
  hd.header_size = load<std::uint16_t>(h + 94);
  hd.point_offset = load<std::uint32_t>(h + 96);
  const int format_id = h[104];
  hd.record_length = load<std::uint16_t>(h + 105);
  hd.point_count = load<std::uint32_t>(h + 107);
  for (int a = 0; a < 3; ++a) {
    hd.scale[a] = load<double>(h + 131 + 8 * a);
    hd.offset[a] = load<double>(h + 155 + 8 * a);
    hd.max[a] = load<double>(h + 179 + 16 * a);
    hd.min[a] = load<double>(h + 187 + 16 * a);
  }
  if (hd.version_major != 1 || hd.version_minor > 4)
    throw InvalidInput(path.string() + ": LAS version " + std::to_string(hd.version_major) + "." +
                       std::to_string(hd.version_minor) + " is not supported (1.0–1.4)");
  hd.compressed = (format_id & 0xC0) != 0;
  hd.point_format = format_id & 0x3F;
  if (hd.compressed)
    throw InvalidInput(lazMessage(
        path, "is LAZ-compressed (point format id " + std::to_string(format_id) + "); reading it"));
  const Layout* layout = layoutOf(hd.point_format);
  if (layout == nullptr)
    throw InvalidInput(path.string() + ": LAS point format " + std::to_string(hd.point_format) +
                       " is not supported (0–10)");
  if (hd.record_length < layout->min_length)
    throw InvalidInput(path.string() + ": LAS point records are " +
                       std::to_string(hd.record_length) + " bytes, point format " +
                       std::to_string(hd.point_format) + " needs at least " +
                       std::to_string(layout->min_length));
  if (hd.header_size < kHeaderMin)
    throw InvalidInput(path.string() + ": LAS header size " + std::to_string(hd.header_size) +
                       " is below 227 bytes");
  if (hd.version_minor >= 4 && hd.header_size >= 375) {
    if (got < 375)
      throw InvalidInput(path.string() + ": LAS 1.4 file is truncated inside its header");
    const auto count64 = load<std::uint64_t>(h + 247);
    if (count64 != 0 || hd.point_count == 0) hd.point_count = count64;
  }
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(hd.scale[a]) || hd.scale[a] == 0.0 || !std::isfinite(hd.offset[a]))
      throw InvalidInput(path.string() + ": LAS scale/offset of axis " + "xyz"[a] +
                         " is zero or not finite");
  if (hd.point_offset < hd.header_size)
    throw InvalidInput(path.string() + ": LAS offset to point data (" +
                       std::to_string(hd.point_offset) + ") lies inside the header");
  const std::uint64_t need = hd.point_offset + hd.point_count * hd.record_length;
  if (hd.record_length != 0 && hd.point_count > (size / hd.record_length) + 1)
    throw InvalidInput(path.string() + ": LAS file is truncated: the header promises " +
                       std::to_string(hd.point_count) + " points of " +
                       std::to_string(hd.record_length) + " bytes, the file has " +
                       std::to_string(size) + " bytes");
  if (need > size)
    throw InvalidInput(path.string() +
                       ": LAS file is truncated: " + std::to_string(hd.point_count) +
                       " points of " + std::to_string(hd.record_length) + " bytes from byte " +
                       std::to_string(hd.point_offset) + " need " + std::to_string(need) +
                       " bytes, the file has " + std::to_string(size));
  return hd;
}

LasReader::LasReader(const std::filesystem::path& path) : LasReader(path, Options{}) {}

LasReader::LasReader(const std::filesystem::path& path, Options options)
    : path_(path), header_(readLasHeader(path)), options_(options) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr)
    throw InvalidInput(path.string() + ": cannot open LAS file: " + std::strerror(errno));
  if (!header_.hasColor() || options_.color_depth != LasColorDepth::Auto) {
    depth_ = header_.hasColor() ? options_.color_depth : LasColorDepth::Bits8;
    return;
  }
  // Probe the colour fields: every record of a small file, else evenly spaced blocks.
  const int rgb = layoutOf(header_.point_format)->rgb;
  const std::uint64_t n = header_.point_count;
  const std::uint64_t probe = std::max<std::size_t>(options_.color_probe_records, 1);
  constexpr std::uint64_t kBlocks = 256;
  const std::uint64_t blocks = n <= probe ? 1 : std::min(kBlocks, probe);
  const std::uint64_t per_block = n <= probe ? n : probe / blocks;
  std::uint16_t max_value = 0;
  for (std::uint64_t b = 0; b < blocks && max_value <= 255; ++b) {
    const std::uint64_t first =
        n <= probe ? 0 : b * (n - per_block) / std::max<std::uint64_t>(blocks - 1, 1);
    for (std::uint64_t done = 0; done < per_block && max_value <= 255;) {
      const std::size_t count =
          static_cast<std::size_t>(std::min<std::uint64_t>(per_block - done, 65536));
      readRecords(first + done, count);
      for (std::size_t i = 0; i < count; ++i) {
        const unsigned char* p = buffer_.data() + i * header_.record_length + rgb;
        max_value = std::max({max_value, load<std::uint16_t>(p), load<std::uint16_t>(p + 2),
                              load<std::uint16_t>(p + 4)});
      }
      done += count;
    }
  }
  depth_ = max_value > 255 ? LasColorDepth::Bits16 : LasColorDepth::Bits8;
}

LasReader::~LasReader() {
  if (file_ != nullptr) std::fclose(file_);
}

std::optional<std::size_t> LasReader::recordsTotal() const {
  return static_cast<std::size_t>(header_.point_count);
}

void LasReader::readRecords(std::uint64_t first, std::size_t count) {
  const std::size_t bytes = count * header_.record_length;
  if (buffer_.size() < bytes) buffer_.resize(bytes);
  const std::uint64_t at = header_.point_offset + first * header_.record_length;
  if (fseeko(file_, static_cast<off_t>(at), SEEK_SET) != 0 ||
      std::fread(buffer_.data(), 1, bytes, file_) != bytes)
    throw InvalidInput(path_.string() + ": LAS file is truncated or unreadable at point record " +
                       std::to_string(first));
}

std::optional<ColoredCloud> LasReader::next(std::size_t max_points) {
  const std::uint64_t left = header_.point_count - records_read_;
  if (left == 0) return std::nullopt;
  const std::size_t n =
      static_cast<std::size_t>(std::min<std::uint64_t>(left, std::max<std::size_t>(max_points, 1)));
  readRecords(records_read_, n);
  records_read_ += n;

  const Layout& layout = *layoutOf(header_.point_format);
  ColoredCloud c;
  c.frame = "file";
  c.points.resize(n);
  c.intensities.resize(n);
  if (layout.rgb >= 0) c.colors.resize(n);
  const std::size_t stride = header_.record_length;
  const Eigen::Vector3d s = header_.scale, o = header_.offset;
  const unsigned char* p = buffer_.data();
  for (std::size_t i = 0; i < n; ++i, p += stride) {
    c.points[i] = Eigen::Vector3d(load<std::int32_t>(p) * s.x() + o.x(),
                                  load<std::int32_t>(p + 4) * s.y() + o.y(),
                                  load<std::int32_t>(p + 8) * s.z() + o.z());
    c.intensities[i] = static_cast<float>(load<std::uint16_t>(p + 12) / 65535.0);
    if (layout.rgb < 0) continue;
    std::uint8_t rgb8[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint16_t v = load<std::uint16_t>(p + layout.rgb + 2 * k);
      if (depth_ == LasColorDepth::Bits16) {
        rgb8[k] = static_cast<std::uint8_t>((v + 128u) / 257u);  // round(v·255/65535)
      } else if (v > 255) {
        rgb8[k] = 255;
        ++clamped_;
      } else {
        rgb8[k] = static_cast<std::uint8_t>(v);
      }
    }
    c.colors[i] = Rgb8{rgb8[0], rgb8[1], rgb8[2]};
  }
  return c;
}

std::unique_ptr<CloudSource> openLas(const std::filesystem::path& path) {
  return std::make_unique<LasReader>(path);
}

std::unique_ptr<CloudSource> openLaz(const std::filesystem::path& path) {
  throw InvalidInput(lazMessage(path, "is LAZ (LASzip-compressed LAS); reading it"));
}

}  // namespace travex::perception
