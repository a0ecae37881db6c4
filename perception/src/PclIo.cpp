// PCD and PLY through PCL. One of the two translation units that include PCL (with
// PclFilters.cpp): PCL headers are slow to compile, so nothing else sees them.
//
// Files are decoded by PCL into a PCLPointCloud2 (PCL loads files whole), then converted to
// ColoredCloud in chunks by reading the fields by name, so any field layout works: x/y/z of any
// numeric type (FLOAT64 kept in double), colour from a packed `rgb`/`rgba` field (FLOAT32 bits
// or UINT32, 0x00RRGGBB / 0xAARRGGBB) or separate r/g/b (red/green/blue) fields, `intensity`.
// A cloud without colour stays colourless. The PCD VIEWPOINT is parsed from the header text in
// double (PCL keeps it in float, which loses centimetres at georeferenced offsets).

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "Readers.hpp"
#include "travex/core/Error.hpp"

namespace travex::perception::detail {
namespace {

/// PCL reports errors on stderr itself; travex reports one line of its own instead.
void silencePcl() {
  static std::once_flag once;
  std::call_once(once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

double readScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8:
      return *p;
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t typeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

/// A field's offset and type, or absent.
struct Field {
  bool present = false;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

/// Converts a decoded PCLPointCloud2 to ColoredCloud chunks.
class Cloud2Source final : public CloudSource {
 public:
  Cloud2Source(const std::filesystem::path& path, pcl::PCLPointCloud2&& blob,
               const Eigen::Affine3d& T_frame_sensor)
      : path_(path), blob_(std::move(blob)), T_frame_sensor_(T_frame_sensor) {
    identity_ = T_frame_sensor.matrix().isIdentity(0.0);
    x_ = field("x");
    y_ = field("y");
    z_ = field("z");
    if (!x_.present || !y_.present || !z_.present)
      throw InvalidInput(path_.string() + ": has no x/y/z fields (fields: " + fieldNames() + ")");
    packed_ = field("rgb");
    if (!packed_.present) packed_ = field("rgba");
    if (packed_.present && packed_.datatype != pcl::PCLPointField::FLOAT32 &&
        packed_.datatype != pcl::PCLPointField::UINT32 &&
        packed_.datatype != pcl::PCLPointField::INT32)
      throw InvalidInput(path_.string() + ": packed colour field must be 4-byte F, U or I");
    if (!packed_.present) {
      r_ = field("r").present ? field("r") : field("red");
      g_ = field("g").present ? field("g") : field("green");
      b_ = field("b").present ? field("b") : field("blue");
      if (!(r_.present && g_.present && b_.present)) r_ = g_ = b_ = Field{};
    }
    intensity_ = field("intensity");
    const std::size_t expected = static_cast<std::size_t>(blob_.row_step) * blob_.height;
    if (blob_.data.size() < expected ||
        static_cast<std::size_t>(blob_.point_step) * blob_.width > blob_.row_step)
      throw InvalidInput(path_.string() + ": data is shorter than its header says (truncated)");
    organized_ = blob_.width > 1 && blob_.height > 1;
    total_ = static_cast<std::size_t>(blob_.width) * blob_.height;
  }

  std::optional<ColoredCloud> next(std::size_t max_points) override {
    if (cursor_ >= total_) return std::nullopt;
    std::size_t begin = cursor_, count = 0;
    ColoredCloud chunk;
    chunk.frame = "file";
    chunk.T_frame_sensor = T_frame_sensor_;
    chunk.sensor_origin = T_frame_sensor_.translation();
    if (organized_) {
      const std::size_t rows = std::max<std::size_t>(1, max_points / blob_.width);
      const std::size_t row0 = cursor_ / blob_.width;
      const std::size_t n_rows = std::min<std::size_t>(rows, blob_.height - row0);
      count = n_rows * blob_.width;
      chunk.width = static_cast<int>(blob_.width);
      chunk.height = static_cast<int>(n_rows);
    } else {
      count = std::min(max_points, total_ - cursor_);
    }
    const bool color = packed_.present || r_.present;
    chunk.points.resize(count);
    if (color) chunk.colors.resize(count);
    if (intensity_.present) chunk.intensities.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint8_t* p = pointData(begin + k);
      Eigen::Vector3d v(readScalar(p + x_.offset, x_.datatype),
                        readScalar(p + y_.offset, y_.datatype),
                        readScalar(p + z_.offset, z_.datatype));
      chunk.points[k] = identity_ ? v : Eigen::Vector3d(T_frame_sensor_ * v);
      if (packed_.present) {
        std::uint32_t bits;
        std::memcpy(&bits, p + packed_.offset, 4);
        chunk.colors[k] = Rgb8{static_cast<std::uint8_t>((bits >> 16) & 0xFF),
                               static_cast<std::uint8_t>((bits >> 8) & 0xFF),
                               static_cast<std::uint8_t>(bits & 0xFF)};
      } else if (r_.present) {
        chunk.colors[k] = Rgb8{channel(readScalar(p + r_.offset, r_.datatype), r_.datatype),
                               channel(readScalar(p + g_.offset, g_.datatype), g_.datatype),
                               channel(readScalar(p + b_.offset, b_.datatype), b_.datatype)};
      }
      if (intensity_.present)
        chunk.intensities[k] =
            static_cast<float>(readScalar(p + intensity_.offset, intensity_.datatype));
    }
    cursor_ += count;
    records_read_ += count;
    return chunk;
  }

  std::optional<std::size_t> recordsTotal() const override { return total_; }

 private:
  /// An 8-bit channel; float channels in [0, 1] are scaled to 0–255.
  static std::uint8_t channel(double v, std::uint8_t datatype) {
    if (datatype == pcl::PCLPointField::FLOAT32 || datatype == pcl::PCLPointField::FLOAT64)
      v = v <= 1.0 ? v * 255.0 : v;
    if (!(v >= 0.0)) return 0;
    return static_cast<std::uint8_t>(std::lround(std::min(v, 255.0)));
  }

  const std::uint8_t* pointData(std::size_t i) const {
    const std::size_t row = i / blob_.width, col = i % blob_.width;
    return blob_.data.data() + row * blob_.row_step + col * blob_.point_step;
  }

  Field field(const std::string& name) const {
    for (const auto& f : blob_.fields)
      if (f.name == name) {
        const std::size_t size = typeSize(f.datatype);
        if (size == 0 || f.offset + size > blob_.point_step)
          throw InvalidInput(path_.string() + ": field '" + name +
                             "' has an invalid type or offset");
        return Field{true, f.offset, f.datatype};
      }
    return Field{};
  }

  std::string fieldNames() const {
    std::string out;
    for (const auto& f : blob_.fields) out += (out.empty() ? "" : " ") + f.name;
    return out.empty() ? "none" : out;
  }

  std::filesystem::path path_;
  pcl::PCLPointCloud2 blob_;
  Eigen::Affine3d T_frame_sensor_;
  bool identity_ = true, organized_ = false;
  Field x_, y_, z_, packed_, r_, g_, b_, intensity_;
  std::size_t total_ = 0, cursor_ = 0;
};

/// Reads the next `lines` non-empty lines of an ASCII point file (PCD data, PLY elements) and
/// checks that every value is a number as strtod reads it ("nan", "inf" and hexadecimal floats
/// are): PCL's parsers store 0 (PCD) or NaN (PLY) for one that is not, silently.
/// @param line_no the number of the last line read, advanced; @throws InvalidInput naming it.
void checkAsciiValues(std::istream& in, long long lines, const std::filesystem::path& path,
                      int& line_no) {
  std::string line;
  for (long long read = 0; read < lines && std::getline(in, line);) {
    ++line_no;
    std::istringstream ss(line);
    bool any = false;
    for (std::string v; ss >> v;) {
      any = true;
      char* end = nullptr;
      (void)std::strtod(v.c_str(), &end);
      if (end == v.c_str() + v.size()) continue;
      std::string shown = v.substr(0, 20);
      for (char& c : shown)
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
      throw InvalidInput(path.string() + ":" + std::to_string(line_no) + ": '" + shown +
                         "' is not a number");
    }
    read += any;
  }
}

/// What travex checks in a PCD header before PCL sees the file: PCL 1.13's PCDReader crashes on
/// some garbage instead of failing, so the header is validated here first (PCL's own rules: one
/// SIZE/TYPE/COUNT per field, WIDTH·HEIGHT = POINTS, a known DATA kind, enough bytes for binary
/// data). Also parses VIEWPOINT (tx ty tz qw qx qy qz) in double.
struct PcdHeader {
  Eigen::Affine3d viewpoint = Eigen::Affine3d::Identity();
};

PcdHeader checkPcdHeader(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path.string() + ": cannot open");
  const auto bad = [&](const std::string& why) {
    return InvalidInput(path.string() + ": not a PCD file (" + why + ")");
  };
  PcdHeader header;
  std::vector<std::string> fields;
  std::vector<long long> sizes, counts;
  std::vector<char> types;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::string line;
  std::size_t header_bytes = 0;
  int line_no = 0;
  for (int n = 0; data.empty(); ++n) {
    ++line_no;
    if (n > 1000 || header_bytes > (1u << 20) || !std::getline(in, line)) throw bad("no DATA line");
    header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char c : line)
      if ((c < 32 && c != '\t') || c > 126) throw bad("binary bytes in the header");
    std::istringstream ss(line);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    std::vector<std::string> values;
    for (std::string v; ss >> v;) values.push_back(v);
    const auto number = [&](const std::string& v) {
      try {
        std::size_t used = 0;
        const long long x = std::stoll(v, &used);
        if (used != v.size() || x < 0) throw std::invalid_argument(v);
        return x;
      } catch (const std::exception&) {
        throw bad(key + " value '" + v + "' is not a count");
      }
    };
    if (key == "VERSION") {
    } else if (key == "FIELDS") {
      fields = values;
    } else if (key == "SIZE") {
      for (const auto& v : values) sizes.push_back(number(v));
    } else if (key == "TYPE") {
      for (const auto& v : values) {
        if (v.size() != 1 || (v[0] != 'F' && v[0] != 'U' && v[0] != 'I'))
          throw bad("TYPE '" + v + "' is not F, U or I");
        types.push_back(v[0]);
      }
    } else if (key == "COUNT") {
      for (const auto& v : values) counts.push_back(number(v));
    } else if (key == "WIDTH" && values.size() == 1) {
      width = number(values[0]);
    } else if (key == "HEIGHT" && values.size() == 1) {
      height = number(values[0]);
    } else if (key == "POINTS" && values.size() == 1) {
      points = number(values[0]);
    } else if (key == "VIEWPOINT") {
      double v[7];
      if (values.size() != 7) throw bad("VIEWPOINT must hold 7 numbers");
      for (int i = 0; i < 7; ++i) {
        try {
          v[i] = std::stod(values[static_cast<std::size_t>(i)]);
        } catch (const std::exception&) {
          throw bad("VIEWPOINT must hold 7 numbers");
        }
        if (!std::isfinite(v[i])) throw bad("VIEWPOINT must hold finite numbers");
      }
      const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (std::abs(q.norm() - 1.0) > 1e-3)
        throw bad("VIEWPOINT quaternion is not a unit quaternion");
      header.viewpoint.linear() = q.normalized().toRotationMatrix();
      header.viewpoint.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if (key == "DATA" && values.size() == 1) {
      data = values[0];
      if (data != "ascii" && data != "binary" && data != "binary_compressed")
        throw bad("DATA '" + data + "' is not ascii, binary or binary_compressed");
    } else {
      throw bad("unexpected header line '" + line.substr(0, 40) + "'");
    }
  }
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    throw bad("FIELDS, SIZE, TYPE and COUNT do not match");
  if (width < 0) throw bad("no WIDTH");
  if (points >= 0 && points != width * height) throw bad("POINTS differs from WIDTH x HEIGHT");
  long long point_bytes = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const long long s = sizes[i];
    if (s != 1 && s != 2 && s != 4 && s != 8) throw bad("SIZE must be 1, 2, 4 or 8");
    if (types[i] == 'F' && s != 4 && s != 8) throw bad("a F field must have SIZE 4 or 8");
    if (counts[i] < 1 || counts[i] > (1 << 20)) throw bad("COUNT out of range");
    point_bytes += s * counts[i];
  }
  const long long n = width * height;
  if (n > (1LL << 40) / std::max(1LL, point_bytes)) throw bad("absurd point count");
  std::error_code ec;
  const auto file_size = static_cast<long long>(std::filesystem::file_size(path, ec));
  const long long body = file_size - static_cast<long long>(header_bytes);
  if (data == "binary" && body < n * point_bytes)
    throw InvalidInput(path.string() + ": binary data ends early (truncated file)");
  if (data == "binary_compressed" && n > 0) {
    std::uint32_t sizes_le[2] = {0, 0};
    if (body < 8 || !in.read(reinterpret_cast<char*>(sizes_le), 8))
      throw InvalidInput(path.string() + ": compressed data ends early (truncated file)");
    if (static_cast<long long>(sizes_le[1]) != n * point_bytes)
      throw InvalidInput(path.string() + ": compressed data size differs from the header");
    if (body < 8 + static_cast<long long>(sizes_le[0]))
      throw InvalidInput(path.string() + ": compressed data ends early (truncated file)");
  }
  if (data == "ascii") {
    // PCL parses each ASCII value with a stream and stores 0 for one that is not a number, so a
    // corrupt value became a point at z = 0. Every value of the POINTS lines PCL reads (the
    // first width x height non-empty ones; what follows, a footer or padding, it ignores) must
    // be a number ("nan" and "inf" are, as PCL writes them); the count per line is left to
    // PCL, which refuses a short line.
    checkAsciiValues(in, n, path, line_no);
  }
  return header;
}

/// PCL's PLY parser is robust to garbage once the file is a PLY; check the magic first. In an
/// ASCII PLY, every value of the elements the header declares must be a number: PCL's parser
/// reads "abc" as NaN, which reached the map as a point rejected under `nan`, exit 0.
void checkPlyMagic(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path.string() + ": cannot open");
  std::string magic, format;
  std::getline(in, magic);
  if (!magic.empty() && magic.back() == '\r') magic.pop_back();
  std::getline(in, format);
  if (!format.empty() && format.back() == '\r') format.pop_back();
  if (magic != "ply" || format.rfind("format ", 0) != 0)
    throw InvalidInput(path.string() + ": not a PLY file (no 'ply' / 'format' header)");
  if (format.rfind("format ascii", 0) != 0) return;
  // The header's element counts: in ASCII one instance per non-empty line, in order.
  std::vector<long long> elements;
  std::string line;
  int line_no = 2;
  bool ended = false;
  while (!ended && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "end_header") {
      ended = true;
    } else if (key == "element") {
      std::string name;
      long long n = -1;
      ss >> name >> n;
      if (n < 0) return;  // left to PCL, which refuses a malformed header
      elements.push_back(n);
    }
  }
  if (!ended) return;
  long long total = 0;
  for (const long long count : elements) total += count;
  checkAsciiValues(in, total, path, line_no);
}

std::string pclFailure(const std::filesystem::path& path, const char* format) {
  return path.string() + ": not a readable " + format + " file (corrupt or truncated)";
}

}  // namespace

std::unique_ptr<CloudSource> openPcd(const std::filesystem::path& path) {
  silencePcl();
  const Eigen::Affine3d viewpoint = checkPcdHeader(path).viewpoint;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  try {
    pcl::PCDReader reader;
    if (reader.read(path.string(), blob, origin, orientation, version) < 0)
      throw InvalidInput(pclFailure(path, "PCD"));
  } catch (const InvalidInput&) {
    throw;
  } catch (const std::exception&) {
    throw InvalidInput(pclFailure(path, "PCD"));
  }
  return std::make_unique<Cloud2Source>(path, std::move(blob), viewpoint);
}

std::unique_ptr<CloudSource> openPly(const std::filesystem::path& path) {
  silencePcl();
  checkPlyMagic(path);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  try {
    pcl::PLYReader reader;
    if (reader.read(path.string(), blob, origin, orientation, version) < 0)
      throw InvalidInput(pclFailure(path, "PLY"));
  } catch (const InvalidInput&) {
    throw;
  } catch (const std::exception&) {
    throw InvalidInput(pclFailure(path, "PLY"));
  }
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  if (origin.head<3>().allFinite() && orientation.coeffs().allFinite() &&
      orientation.norm() > 0.5) {
    pose.linear() = orientation.cast<double>().normalized().toRotationMatrix();
    pose.translation() = origin.head<3>().cast<double>();
  }
  return std::make_unique<Cloud2Source>(path, std::move(blob), pose);
}

}  // namespace travex::perception::detail
