#include "travex/perception/E57Reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "E57Xml.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/Crc32c.hpp"

namespace travex::perception {

namespace {

using e57::XmlNode;

constexpr std::uint64_t kPageSize = 1024;  // physical page: 1020 data bytes + 4 CRC bytes
constexpr std::uint64_t kPageData = 1020;
constexpr std::size_t kCachePages = 64;         // pages read and verified per disk read
constexpr std::size_t kMaxPacketBytes = 65536;  // packetLogicalLengthMinus1 is 16 bits

std::uint64_t logicalOf(std::uint64_t physical) {
  return (physical / kPageSize) * kPageData + physical % kPageSize;
}

std::string hex32(std::uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

template <typename T>
T loadLe(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;  // E57 is little-endian, as is every platform travex builds on
}

/// The file descriptor of an E57 file, shared by the file and its scan streams.
class FileHandle {
 public:
  explicit FileHandle(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InvalidInput(path + ": cannot open E57 file: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw InvalidInput(path + ": not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileHandle() { ::close(fd_); }
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;

  void readExact(std::uint64_t offset, unsigned char* dst, std::size_t n) const {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, dst + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0)
        throw InvalidInput(path_ + ": read error at byte " + std::to_string(offset + done));
      done += static_cast<std::size_t>(r);
    }
  }
  [[nodiscard]] std::uint64_t size() const { return size_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// Reads logical bytes through a cache of CRC-checked pages. One per reader (not thread-safe).
class PagedReader {
 public:
  explicit PagedReader(std::shared_ptr<const FileHandle> file)
      : file_(std::move(file)), cache_(kCachePages * kPageSize) {}

  /// Copies `n` logical bytes starting at physical offset `physical` into `dst`, skipping the
  /// checksum bytes at each page end. @return the physical offset just after the last byte.
  std::uint64_t read(std::uint64_t physical, void* dst, std::size_t n) {
    auto* out = static_cast<unsigned char*>(dst);
    while (n > 0) {
      const std::uint64_t page = physical / kPageSize;
      const std::uint64_t in_page = physical % kPageSize;
      if (in_page >= kPageData)
        throw InvalidInput(file_->path() + ": E57 offset " + std::to_string(physical) +
                           " points into a page checksum: the file is corrupt");
      const unsigned char* p = page_(page);
      const std::size_t take =
          static_cast<std::size_t>(std::min<std::uint64_t>(kPageData - in_page, n));
      std::memcpy(out, p + in_page, take);
      out += take;
      n -= take;
      physical += take;
      if (physical % kPageSize == kPageData) physical += kPageSize - kPageData;
    }
    return physical;
  }

 private:
  const unsigned char* page_(std::uint64_t page) {
    if (page >= first_ && page < first_ + count_)
      return cache_.data() + (page - first_) * kPageSize;
    const std::uint64_t pages = file_->size() / kPageSize;
    if (page >= pages)
      throw InvalidInput(file_->path() + ": E57 data refers to page " + std::to_string(page) +
                         " beyond the end of the file (" + std::to_string(pages) +
                         " pages): the file is truncated or corrupt");
    const std::size_t count =
        static_cast<std::size_t>(std::min<std::uint64_t>(kCachePages, pages - page));
    file_->readExact(page * kPageSize, cache_.data(), count * kPageSize);
    for (std::size_t i = 0; i < count; ++i) {
      const unsigned char* p = cache_.data() + i * kPageSize;
      const std::uint32_t stored = (std::uint32_t{p[1020]} << 24) | (std::uint32_t{p[1021]} << 16) |
                                   (std::uint32_t{p[1022]} << 8) | std::uint32_t{p[1023]};
      const std::uint32_t computed = crc32c(p, kPageData);
      if (stored != computed) {
        count_ = 0;
        throw InvalidInput(file_->path() + ": E57 page " + std::to_string(page + i) +
                           " fails its CRC-32C checksum (stored " + hex32(stored) + ", computed " +
                           hex32(computed) + "): the file is corrupt");
      }
    }
    first_ = page;
    count_ = count;
    return cache_.data();
  }

  std::shared_ptr<const FileHandle> file_;
  std::vector<unsigned char> cache_;
  std::uint64_t first_ = 0;
  std::size_t count_ = 0;
};

// ---- XML helpers ---------------------------------------------------------------------------

std::optional<std::int64_t> parseInt(const std::string& s) {
  const char* b = s.data();
  const char* e = b + s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(*b))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(e[-1]))) --e;
  if (b < e && *b == '+') ++b;
  std::int64_t v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

std::optional<double> parseDouble(const std::string& s) {
  const char* b = s.data();
  const char* e = b + s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(*b))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(e[-1]))) --e;
  if (b < e && *b == '+') ++b;
  double v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

bool isBlank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); });
}

/// Context for error messages: the file and the element being read.
struct XmlContext {
  const std::string& file;
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(file + ": E57 XML: " + what);
  }
};

double attributeDouble(const XmlContext& ctx, const XmlNode& n, const char* key, double dflt) {
  const auto a = n.attribute(key);
  if (!a) return dflt;
  const auto v = parseDouble(*a);
  if (!v) ctx.fail("<" + n.name + "> attribute " + key + "=\"" + *a + "\" is not a number");
  return *v;
}

std::int64_t attributeInt(const XmlContext& ctx, const XmlNode& n, const char* key,
                          std::int64_t dflt) {
  const auto a = n.attribute(key);
  if (!a) return dflt;
  const auto v = parseInt(*a);
  if (!v) ctx.fail("<" + n.name + "> attribute " + key + "=\"" + *a + "\" is not an integer");
  return *v;
}

/// The numeric value of an Integer, ScaledInteger or Float element (empty text = 0, E57's default).
double numberOf(const XmlContext& ctx, const XmlNode& n) {
  if (n.type == "Float") {
    if (isBlank(n.text)) return 0.0;
    const auto v = parseDouble(n.text);
    if (!v) ctx.fail("<" + n.name + "> value \"" + n.text + "\" is not a number");
    return *v;
  }
  if (n.type == "Integer" || n.type == "ScaledInteger") {
    std::int64_t raw = 0;
    if (!isBlank(n.text)) {
      const auto v = parseInt(n.text);
      if (!v) ctx.fail("<" + n.name + "> value \"" + n.text + "\" is not an integer");
      raw = *v;
    }
    if (n.type == "Integer") return static_cast<double>(raw);
    return static_cast<double>(raw) * attributeDouble(ctx, n, "scale", 1.0) +
           attributeDouble(ctx, n, "offset", 0.0);
  }
  ctx.fail("<" + n.name + "> has type \"" + n.type + "\", expected a number");
}

std::optional<double> childNumber(const XmlContext& ctx, const XmlNode* parent, const char* name) {
  if (parent == nullptr) return std::nullopt;
  const XmlNode* c = parent->child(name);
  if (c == nullptr) return std::nullopt;
  return numberOf(ctx, *c);
}

// ---- Point prototype -----------------------------------------------------------------------

enum class Role {
  kOther,
  kCartesianX,
  kCartesianY,
  kCartesianZ,
  kCartesianInvalid,
  kRange,
  kAzimuth,
  kElevation,
  kSphericalInvalid,
  kRed,
  kGreen,
  kBlue,
  kColorInvalid,
  kIntensity,
  kIntensityInvalid,
  kRow,
  kColumn,
};

Role roleOf(const std::string& name) {
  static const std::pair<const char*, Role> kRoles[] = {
      {"cartesianX", Role::kCartesianX},
      {"cartesianY", Role::kCartesianY},
      {"cartesianZ", Role::kCartesianZ},
      {"cartesianInvalidState", Role::kCartesianInvalid},
      {"sphericalRange", Role::kRange},
      {"sphericalAzimuth", Role::kAzimuth},
      {"sphericalElevation", Role::kElevation},
      {"sphericalInvalidState", Role::kSphericalInvalid},
      {"colorRed", Role::kRed},
      {"colorGreen", Role::kGreen},
      {"colorBlue", Role::kBlue},
      {"isColorInvalid", Role::kColorInvalid},
      {"intensity", Role::kIntensity},
      {"isIntensityInvalid", Role::kIntensityInvalid},
      {"rowIndex", Role::kRow},
      {"columnIndex", Role::kColumn},
  };
  for (const auto& [n, r] : kRoles)
    if (name == n) return r;
  return Role::kOther;
}

/// How one bytestream is packed (ASTM E2807 §9: bit-packed integers LSB first, IEEE floats).
struct FieldCodec {
  enum class Kind { kInteger, kScaledInteger, kFloat32, kFloat64 };
  Kind kind = Kind::kFloat64;
  unsigned bits = 64;        ///< bits per record: ceil(log2(max − min + 1)), 32 or 64
  std::int64_t minimum = 0;  ///< integers: the stored value is raw + minimum
  std::int64_t maximum = 0;
  bool has_range = false;  ///< minimum/maximum given in the file (floats may omit them)
  double float_min = 0, float_max = 0;
  double scale = 1.0, offset = 0.0;  ///< ScaledInteger: value = (raw + minimum)·scale + offset
  std::string name;
  Role role = Role::kOther;

  /// The smallest and largest value the field can hold, if known.
  [[nodiscard]] std::optional<std::pair<double, double>> range() const {
    if (!has_range) return std::nullopt;
    switch (kind) {
      case Kind::kInteger:
        return std::make_pair(static_cast<double>(minimum), static_cast<double>(maximum));
      case Kind::kScaledInteger:
        return std::make_pair(static_cast<double>(minimum) * scale + offset,
                              static_cast<double>(maximum) * scale + offset);
      default:
        return std::make_pair(float_min, float_max);
    }
  }
};

void collectLeaves(const XmlContext& ctx, const XmlNode& node, const std::string& prefix,
                   std::vector<FieldCodec>& out) {
  for (const XmlNode& c : node.children) {
    const std::string name = prefix.empty() ? c.name : prefix + "/" + c.name;
    if (c.type == "Structure") {
      collectLeaves(ctx, c, name, out);
      continue;
    }
    FieldCodec f;
    f.name = name;
    f.role = prefix.empty() ? roleOf(c.name) : Role::kOther;
    if (c.type == "Integer" || c.type == "ScaledInteger") {
      f.kind = c.type == "Integer" ? FieldCodec::Kind::kInteger : FieldCodec::Kind::kScaledInteger;
      f.has_range = c.attribute("minimum") || c.attribute("maximum");
      f.minimum = attributeInt(ctx, c, "minimum", std::numeric_limits<std::int64_t>::min());
      f.maximum = attributeInt(ctx, c, "maximum", std::numeric_limits<std::int64_t>::max());
      if (f.maximum < f.minimum) ctx.fail("prototype field " + name + " has maximum < minimum");
      const std::uint64_t span =
          static_cast<std::uint64_t>(f.maximum) - static_cast<std::uint64_t>(f.minimum);
      f.bits = span == 0 ? 0u : 64u - static_cast<unsigned>(__builtin_clzll(span));
      if (f.kind == FieldCodec::Kind::kScaledInteger) {
        f.scale = attributeDouble(ctx, c, "scale", 1.0);
        f.offset = attributeDouble(ctx, c, "offset", 0.0);
      }
    } else if (c.type == "Float") {
      const std::string precision = c.attribute("precision").value_or("double");
      if (precision == "single") {
        f.kind = FieldCodec::Kind::kFloat32;
        f.bits = 32;
      } else if (precision == "double") {
        f.kind = FieldCodec::Kind::kFloat64;
        f.bits = 64;
      } else {
        ctx.fail("prototype field " + name + " has unknown precision \"" + precision + "\"");
      }
      f.has_range = c.attribute("minimum") && c.attribute("maximum");
      f.float_min = attributeDouble(ctx, c, "minimum", 0.0);
      f.float_max = attributeDouble(ctx, c, "maximum", 0.0);
    } else {
      ctx.fail("prototype field " + name + " has type \"" + c.type +
               "\": only Integer, ScaledInteger, Float and Structure are supported in points");
    }
    out.push_back(std::move(f));
  }
}

struct Limits {
  double minimum = 0, maximum = 0;
  [[nodiscard]] bool usable() const {
    return maximum > minimum && std::isfinite(maximum - minimum);
  }
};

struct ScanCodec {
  E57ScanInfo info;
  std::uint64_t section_offset = 0;  ///< physical offset of the CompressedVector section
  std::vector<FieldCodec> fields;
  std::array<Limits, 3> color_limits{};
  std::optional<Limits> intensity_limits;
};

/// Limits from e.g. colorLimits/colorRedMinimum…, else the field's own range, else `fallback`.
Limits limitsFor(const XmlContext& ctx, const XmlNode* limits_node, const char* min_name,
                 const char* max_name, const FieldCodec& field, Limits fallback) {
  const auto lo = childNumber(ctx, limits_node, min_name);
  const auto hi = childNumber(ctx, limits_node, max_name);
  if (lo && hi && Limits{*lo, *hi}.usable()) return {*lo, *hi};
  if (const auto r = field.range(); r && Limits{r->first, r->second}.usable())
    return {r->first, r->second};
  return fallback;
}

ScanCodec parseScan(const XmlContext& ctx, const XmlNode& scan, std::size_t index) {
  const std::string which = "data3D[" + std::to_string(index) + "]";
  ScanCodec codec;
  E57ScanInfo& info = codec.info;
  if (const XmlNode* n = scan.child("name")) info.name = n->text;
  if (const XmlNode* n = scan.child("guid")) info.guid = n->text;

  if (const XmlNode* pose = scan.child("pose")) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (const XmlNode* r = pose->child("rotation")) {
      q = Eigen::Quaterniond(
          childNumber(ctx, r, "w").value_or(0.0), childNumber(ctx, r, "x").value_or(0.0),
          childNumber(ctx, r, "y").value_or(0.0), childNumber(ctx, r, "z").value_or(0.0));
      if (!(q.norm() > 1e-9)) ctx.fail(which + "/pose/rotation is not a unit quaternion");
      q.normalize();
    }
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    if (const XmlNode* tr = pose->child("translation"))
      t = Eigen::Vector3d(childNumber(ctx, tr, "x").value_or(0.0),
                          childNumber(ctx, tr, "y").value_or(0.0),
                          childNumber(ctx, tr, "z").value_or(0.0));
    info.T_file_scan = Pose3::Identity();
    info.T_file_scan.linear() = q.toRotationMatrix();
    info.T_file_scan.translation() = t;
  }
  if (const XmlNode* a = scan.child("acquisitionStart"))
    if (const auto t = childNumber(ctx, a, "dateTimeValue")) info.acquisition_start = *t;

  const XmlNode* points = scan.child("points");
  if (points == nullptr || points->type != "CompressedVector")
    ctx.fail(which + " has no <points> CompressedVector");
  const auto offset = points->attribute("fileOffset");
  const auto count = points->attribute("recordCount");
  const auto off = offset ? parseInt(*offset) : std::nullopt;
  const auto cnt = count ? parseInt(*count) : std::nullopt;
  if (!off || *off < 0) ctx.fail(which + "/points has no valid fileOffset");
  if (!cnt || *cnt < 0) ctx.fail(which + "/points has no valid recordCount");
  codec.section_offset = static_cast<std::uint64_t>(*off);
  info.record_count = static_cast<std::uint64_t>(*cnt);

  const XmlNode* proto = points->child("prototype");
  if (proto == nullptr) ctx.fail(which + "/points has no prototype");
  collectLeaves(ctx, *proto, "", codec.fields);
  for (const auto& f : codec.fields) info.fields.push_back(f.name);

  auto find = [&](Role r) -> const FieldCodec* {
    for (const auto& f : codec.fields)
      if (f.role == r) return &f;
    return nullptr;
  };
  const bool cartesian =
      find(Role::kCartesianX) && find(Role::kCartesianY) && find(Role::kCartesianZ);
  const bool spherical = find(Role::kRange) && find(Role::kAzimuth) && find(Role::kElevation);
  if (!cartesian && !spherical)
    ctx.fail(which + " has neither cartesianX/Y/Z nor sphericalRange/Azimuth/Elevation");
  info.spherical = !cartesian;
  info.has_invalid_state = cartesian ? find(Role::kCartesianInvalid) != nullptr
                                     : find(Role::kSphericalInvalid) != nullptr;
  info.has_color = find(Role::kRed) && find(Role::kGreen) && find(Role::kBlue);
  info.has_intensity = find(Role::kIntensity) != nullptr;
  info.has_grid_index = find(Role::kRow) && find(Role::kColumn);

  if (info.has_color) {
    const XmlNode* cl = scan.child("colorLimits");
    const auto fallback = [](const FieldCodec& f) {
      return f.kind == FieldCodec::Kind::kFloat32 || f.kind == FieldCodec::Kind::kFloat64
                 ? Limits{0.0, 1.0}
                 : Limits{0.0, 255.0};
    };
    const FieldCodec& r = *find(Role::kRed);
    const FieldCodec& g = *find(Role::kGreen);
    const FieldCodec& b = *find(Role::kBlue);
    codec.color_limits[0] =
        limitsFor(ctx, cl, "colorRedMinimum", "colorRedMaximum", r, fallback(r));
    codec.color_limits[1] =
        limitsFor(ctx, cl, "colorGreenMinimum", "colorGreenMaximum", g, fallback(g));
    codec.color_limits[2] =
        limitsFor(ctx, cl, "colorBlueMinimum", "colorBlueMaximum", b, fallback(b));
  }
  if (info.has_intensity) {
    const Limits l = limitsFor(ctx, scan.child("intensityLimits"), "intensityMinimum",
                               "intensityMaximum", *find(Role::kIntensity), Limits{});
    if (l.usable()) codec.intensity_limits = l;
  }
  return codec;
}

}  // namespace

// ---- E57File -------------------------------------------------------------------------------

struct E57File::Impl {
  std::string path;
  std::shared_ptr<const FileHandle> file;
  std::vector<ScanCodec> codecs;
  std::vector<E57ScanInfo> scans;
  std::size_t images = 0;
};

void E57Records::clear() {
  xyz.clear();
  invalid.clear();
  colors.clear();
  color_invalid.clear();
  intensities.clear();
  rows.clear();
  columns.clear();
}

E57File::E57File(const std::string& path) : impl_(std::make_shared<Impl>()) {
  impl_->path = path;
  auto file = std::make_shared<const FileHandle>(path);
  impl_->file = file;
  const std::uint64_t size = file->size();
  if (size < kPageSize) {
    unsigned char sig[8] = {};
    if (size >= 8) file->readExact(0, sig, 8);
    if (size < 8 || std::memcmp(sig, "ASTM-E57", 8) != 0)
      throw InvalidInput(path + ": not an E57 file (no ASTM-E57 signature)");
    throw InvalidInput(path + ": E57 file is truncated (" + std::to_string(size) +
                       " bytes, less than one 1024-byte page)");
  }
  PagedReader reader(file);
  unsigned char h[48];
  {
    // Check the signature before the page checksum so that a non-E57 file says so.
    unsigned char raw[8];
    file->readExact(0, raw, 8);
    if (std::memcmp(raw, "ASTM-E57", 8) != 0)
      throw InvalidInput(path + ": not an E57 file (no ASTM-E57 signature)");
  }
  reader.read(0, h, sizeof h);
  const auto major = loadLe<std::uint32_t>(h + 8);
  const auto physical_length = loadLe<std::uint64_t>(h + 16);
  const auto xml_offset = loadLe<std::uint64_t>(h + 24);
  const auto xml_length = loadLe<std::uint64_t>(h + 32);
  const auto page_size = loadLe<std::uint64_t>(h + 40);
  if (major != 1)
    throw InvalidInput(path + ": E57 major version " + std::to_string(major) +
                       " is not supported (only 1)");
  if (page_size != kPageSize)
    throw InvalidInput(path + ": E57 page size " + std::to_string(page_size) +
                       " is not supported (only 1024)");
  if (physical_length != size)
    throw InvalidInput(path + ": E57 file is " +
                       std::string(size < physical_length ? "truncated" : "corrupt") +
                       ": header says " + std::to_string(physical_length) + " bytes, file has " +
                       std::to_string(size));
  if (size % kPageSize != 0)
    throw InvalidInput(path + ": E57 file length " + std::to_string(size) +
                       " is not a whole number of 1024-byte pages");
  if (xml_offset >= size || xml_length > logicalOf(size) - logicalOf(xml_offset))
    throw InvalidInput(path + ": E57 header places the XML section outside the file");

  std::vector<char> xml(static_cast<std::size_t>(xml_length));
  reader.read(xml_offset, xml.data(), xml.size());
  const XmlNode root = e57::parseXml(xml.data(), xml.size(), path);
  const XmlContext ctx{path};
  if (root.name != "e57Root") ctx.fail("root element is <" + root.name + ">, not <e57Root>");
  if (const XmlNode* data3d = root.child("data3D")) {
    for (const XmlNode& scan : data3d->children) {
      impl_->codecs.push_back(parseScan(ctx, scan, impl_->codecs.size()));
      impl_->scans.push_back(impl_->codecs.back().info);
    }
  }
  if (const XmlNode* images = root.child("images2D")) impl_->images = images->children.size();
}

E57File::~E57File() = default;
E57File::E57File(E57File&&) noexcept = default;
E57File& E57File::operator=(E57File&&) noexcept = default;

const std::string& E57File::path() const { return impl_->path; }
const std::vector<E57ScanInfo>& E57File::scans() const { return impl_->scans; }
std::size_t E57File::imageCount() const { return impl_->images; }
std::uint64_t E57File::recordCount() const {
  std::uint64_t n = 0;
  for (const auto& s : impl_->scans) n += s.record_count;
  return n;
}

// ---- E57ScanStream -------------------------------------------------------------------------

namespace {

/// One field's bits, concatenated over the data packets read so far (8 zero bytes of padding
/// after `end` let the decoder load 64-bit words without bounds checks).
struct BitBuffer {
  std::vector<unsigned char> bytes = std::vector<unsigned char>(8, 0);
  std::size_t end = 0;    ///< valid bytes
  std::uint64_t bit = 0;  ///< bits consumed

  [[nodiscard]] std::uint64_t availableBits() const { return std::uint64_t{end} * 8 - bit; }
  void append(const unsigned char* p, std::size_t n) {
    const std::size_t consumed = static_cast<std::size_t>(bit / 8);
    if (consumed > 0 && consumed >= end / 2) {  // drop consumed bytes before growing
      std::memmove(bytes.data(), bytes.data() + consumed, end - consumed);
      end -= consumed;
      bit -= std::uint64_t{consumed} * 8;
    }
    if (bytes.size() < end + n + 8) bytes.resize(end + n + 8);
    std::memcpy(bytes.data() + end, p, n);
    end += n;
    std::memset(bytes.data() + end, 0, 8);
  }
};

}  // namespace

struct E57ScanStream::State {
  std::shared_ptr<const E57File::Impl> file;
  const ScanCodec* codec = nullptr;
  PagedReader reader;
  std::uint64_t remaining = 0;
  std::uint64_t cursor = 0;       ///< physical offset of the next packet
  std::uint64_t section_end = 0;  ///< logical offset just past the section
  std::vector<BitBuffer> streams;
  std::vector<unsigned char> packet;
  std::vector<std::vector<double>> columns;

  State(std::shared_ptr<const E57File::Impl> f, const ScanCodec& c)
      : file(std::move(f)),
        codec(&c),
        reader(file->file),
        remaining(c.info.record_count),
        streams(c.fields.size()),
        packet(kMaxPacketBytes),
        columns(c.fields.size()) {
    if (remaining == 0) return;  // a zero-point scan needs no section (ZeroPoints.e57)
    unsigned char h[32];
    reader.read(c.section_offset, h, sizeof h);
    if (h[0] != 1)
      fail("binary section at byte " + std::to_string(c.section_offset) +
           " is not a CompressedVector section (id " + std::to_string(h[0]) + ")");
    const auto length = loadLe<std::uint64_t>(h + 8);
    cursor = loadLe<std::uint64_t>(h + 16);
    section_end = logicalOf(c.section_offset) + length;
    if (cursor >= file->file->size() || logicalOf(cursor) >= section_end)
      fail("CompressedVector section at byte " + std::to_string(c.section_offset) +
           " has its data outside the section");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(file->path + ": E57 scan \"" + codec->info.name + "\": " + what);
  }

  /// Appends the next data packet's bytestreams. @return false at the end of the section.
  bool readPacket() {
    while (logicalOf(cursor) < section_end) {
      unsigned char h[4];
      reader.read(cursor, h, 4);
      const std::size_t length = std::size_t{loadLe<std::uint16_t>(h + 2)} + 1;
      if (logicalOf(cursor) + length > section_end)
        fail("packet at byte " + std::to_string(cursor) + " runs past the end of its section");
      const std::uint64_t packet_start = cursor;
      cursor = reader.read(cursor, packet.data(), length);
      if (packet[0] == 0 || packet[0] == 2) continue;  // index or empty packet
      if (packet[0] != 1)
        fail("packet at byte " + std::to_string(packet_start) + " has unknown type " +
             std::to_string(packet[0]));
      const std::size_t n = loadLe<std::uint16_t>(packet.data() + 4);
      if (n != streams.size())
        fail("data packet has " + std::to_string(n) + " bytestreams, the prototype " +
             std::to_string(streams.size()));
      std::size_t at = 6 + 2 * n;
      if (at > length) fail("data packet header is longer than the packet");
      for (std::size_t s = 0; s < n; ++s) {
        const std::size_t len = loadLe<std::uint16_t>(packet.data() + 6 + 2 * s);
        if (at + len > length) fail("data packet bytestreams overrun the packet");
        streams[s].append(packet.data() + at, len);
        at += len;
      }
      return true;
    }
    return false;
  }

  /// Decodes `k` values of field `s` into columns[s].
  void decode(std::size_t s, std::size_t k) {
    const FieldCodec& f = codec->fields[s];
    BitBuffer& b = streams[s];
    std::vector<double>& out = columns[s];
    out.resize(k);
    const unsigned char* base = b.bytes.data();
    switch (f.kind) {
      case FieldCodec::Kind::kFloat64: {
        const unsigned char* p = base + b.bit / 8;
        for (std::size_t i = 0; i < k; ++i) out[i] = loadLe<double>(p + 8 * i);
        b.bit += 64 * k;
        return;
      }
      case FieldCodec::Kind::kFloat32: {
        const unsigned char* p = base + b.bit / 8;
        for (std::size_t i = 0; i < k; ++i) out[i] = loadLe<float>(p + 4 * i);
        b.bit += 32 * k;
        return;
      }
      default:
        break;
    }
    const unsigned bits = f.bits;
    const auto min = static_cast<std::uint64_t>(f.minimum);
    const bool scaled = f.kind == FieldCodec::Kind::kScaledInteger;
    auto store = [&](std::size_t i, std::uint64_t raw) {
      const auto v = static_cast<std::int64_t>(raw + min);  // two's-complement wrap is intended
      out[i] = scaled ? static_cast<double>(v) * f.scale + f.offset : static_cast<double>(v);
    };
    if (bits == 0) {
      for (std::size_t i = 0; i < k; ++i) store(i, 0);
      return;
    }
    const std::uint64_t mask = bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
    std::uint64_t bit = b.bit;
    if (bits <= 56) {
      for (std::size_t i = 0; i < k; ++i, bit += bits)
        store(i, (loadLe<std::uint64_t>(base + bit / 8) >> (bit % 8)) & mask);
    } else {
      for (std::size_t i = 0; i < k; ++i, bit += bits) {
        const unsigned sh = static_cast<unsigned>(bit % 8);
        std::uint64_t v = loadLe<std::uint64_t>(base + bit / 8) >> sh;
        if (sh + bits > 64) v |= std::uint64_t{base[bit / 8 + 8]} << (64 - sh);
        store(i, v & mask);
      }
    }
    b.bit = bit;
  }

  std::size_t read(std::size_t max_records, E57Records& out) {
    out.clear();
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(remaining, max_records));
    // Decode in batches of kBatch records: the per-field columns and bit buffers stay a few
    // packets large (cache-resident, no fresh pages) whatever the requested chunk size.
    constexpr std::size_t kBatch = 4096;
    out.xyz.reserve(k);
    out.invalid.reserve(k);
    for (std::size_t done = 0; done < k;) {
      const std::size_t b = std::min(kBatch, k - done);
      for (std::size_t s = 0; s < streams.size(); ++s) {
        const std::uint64_t need = std::uint64_t{codec->fields[s].bits} * b;
        while (streams[s].availableBits() < need)
          if (!readPacket())
            fail("point data ends after " + std::to_string(codec->info.record_count - remaining) +
                 " of " + std::to_string(codec->info.record_count) +
                 " records: the file is truncated or corrupt");
      }
      for (std::size_t s = 0; s < streams.size(); ++s) decode(s, b);
      remaining -= b;
      assemble(b, done, out);
      done += b;
    }
    return k;
  }

  /// Appends the k decoded records in `columns` to `out`, which holds o records already.
  void assemble(std::size_t k, std::size_t o, E57Records& out) const {
    const E57ScanInfo& info = codec->info;
    const std::vector<double>* col[17] = {};
    for (std::size_t s = 0; s < codec->fields.size(); ++s) {
      const auto r = static_cast<std::size_t>(codec->fields[s].role);
      if (col[r] == nullptr) col[r] = &columns[s];
    }
    auto c = [&](Role r) { return col[static_cast<std::size_t>(r)]; };
    out.xyz.resize(o + k);
    out.invalid.resize(o + k, 0);
    if (!info.spherical) {
      const auto &x = *c(Role::kCartesianX), &y = *c(Role::kCartesianY), &z = *c(Role::kCartesianZ);
      for (std::size_t i = 0; i < k; ++i) out.xyz[o + i] = Eigen::Vector3d(x[i], y[i], z[i]);
    } else {
      const auto &r = *c(Role::kRange), &az = *c(Role::kAzimuth), &el = *c(Role::kElevation);
      for (std::size_t i = 0; i < k; ++i) {
        const double ce = std::cos(el[i]);
        out.xyz[o + i] =
            r[i] * Eigen::Vector3d(ce * std::cos(az[i]), ce * std::sin(az[i]), std::sin(el[i]));
      }
    }
    const auto* state = c(info.spherical ? Role::kSphericalInvalid : Role::kCartesianInvalid);
    for (std::size_t i = 0; i < k; ++i) {
      if (state != nullptr && (*state)[i] != 0.0)
        out.invalid[o + i] = static_cast<std::uint8_t>(std::clamp((*state)[i], 1.0, 2.0));
      else if (!out.xyz[o + i].allFinite())
        out.invalid[o + i] = 3;
    }
    if (info.has_color) {
      out.colors.resize(o + k);
      const std::vector<double>* rgb[3] = {c(Role::kRed), c(Role::kGreen), c(Role::kBlue)};
      std::uint8_t* dst = &out.colors[o].r;
      static_assert(sizeof(Rgb8) == 3);
      for (int ch = 0; ch < 3; ++ch) {
        const Limits& l = codec->color_limits[ch];
        const double gain = 255.0 / (l.maximum - l.minimum);
        for (std::size_t i = 0; i < k; ++i) {
          const double v = std::round(((*rgb[ch])[i] - l.minimum) * gain);
          dst[3 * i + ch] =
              static_cast<std::uint8_t>(std::isfinite(v) ? std::clamp(v, 0.0, 255.0) : 0.0);
        }
      }
      if (const auto* ci = c(Role::kColorInvalid)) {
        out.color_invalid.resize(o + k);
        for (std::size_t i = 0; i < k; ++i) out.color_invalid[o + i] = (*ci)[i] != 0.0 ? 1 : 0;
      }
    }
    if (info.has_intensity) {
      const auto& in = *c(Role::kIntensity);
      out.intensities.resize(o + k);
      const auto& l = codec->intensity_limits;
      for (std::size_t i = 0; i < k; ++i)
        out.intensities[o + i] =
            static_cast<float>(l ? (in[i] - l->minimum) / (l->maximum - l->minimum) : in[i]);
      if (const auto* ii = c(Role::kIntensityInvalid))
        for (std::size_t i = 0; i < k; ++i)
          if ((*ii)[i] != 0.0) out.intensities[o + i] = std::numeric_limits<float>::quiet_NaN();
    }
    if (info.has_grid_index) {
      const auto &rows = *c(Role::kRow), &cols = *c(Role::kColumn);
      out.rows.resize(o + k);
      out.columns.resize(o + k);
      for (std::size_t i = 0; i < k; ++i) {
        out.rows[o + i] = static_cast<std::int64_t>(rows[i]);
        out.columns[o + i] = static_cast<std::int64_t>(cols[i]);
      }
    }
  }
};

E57ScanStream E57File::openScan(std::size_t index) const {
  if (index >= impl_->codecs.size())
    throw InvalidInput(impl_->path + ": E57 scan index " + std::to_string(index) +
                       " out of range (" + std::to_string(impl_->codecs.size()) + " scans)");
  return E57ScanStream(std::make_unique<E57ScanStream::State>(impl_, impl_->codecs[index]));
}

E57ScanStream::E57ScanStream(std::unique_ptr<State> state) : state_(std::move(state)) {}
E57ScanStream::~E57ScanStream() = default;
E57ScanStream::E57ScanStream(E57ScanStream&&) noexcept = default;
E57ScanStream& E57ScanStream::operator=(E57ScanStream&&) noexcept = default;

std::size_t E57ScanStream::read(std::size_t max_records, E57Records& out) {
  return state_->read(max_records, out);
}
std::uint64_t E57ScanStream::recordsRemaining() const { return state_->remaining; }
const E57ScanInfo& E57ScanStream::info() const { return state_->codec->info; }

// ---- E57Reader -----------------------------------------------------------------------------

E57Reader::E57Reader(const std::string& path) : file_(path) {}

std::unique_ptr<CloudSource> openE57(const std::filesystem::path& path) {
  return std::make_unique<E57Reader>(path.string());
}

std::optional<std::size_t> E57Reader::recordsTotal() const {
  return static_cast<std::size_t>(file_.recordCount());
}

std::optional<ColoredCloud> E57Reader::next(std::size_t max_points) {
  if (max_points == 0) max_points = 1;
  if (pending_) {
    std::optional<ColoredCloud> out = std::move(pending_);
    pending_.reset();
    return out;
  }
  // Records are decoded kSub at a time into records_ (small and reused, so it stays in cache)
  // and appended to the chunk until it is full or its scan ends: chunks never mix scans.
  constexpr std::size_t kSub = 4096;
  ColoredCloud main, colourless;
  bool started = false;
  while (main.size() < max_points && colourless.size() < max_points) {
    if (!stream_) {
      if (started || scan_ >= file_.scans().size()) break;
      stream_ = std::make_unique<E57ScanStream>(file_.openScan(scan_));
    }
    const std::size_t want = std::min(kSub, max_points - std::max(main.size(), colourless.size()));
    const std::size_t n = stream_->read(want, records_);
    if (n == 0) {
      stream_.reset();
      ++scan_;
      if (!main.empty() || !colourless.empty()) break;
      started = false;
      continue;
    }
    records_read_ += n;
    const E57ScanInfo& info = stream_->info();
    const Pose3& T = info.T_file_scan;
    if (!started) {
      started = true;
      for (ColoredCloud* c : {&main, &colourless}) {
        c->frame = "file";
        c->scan_index = static_cast<int>(scan_);
        c->T_frame_sensor = Eigen::Affine3d(T.matrix());
        c->sensor_origin = T.translation();
        c->stamp = info.acquisition_start.value_or(0.0);
      }
      const std::size_t expect = static_cast<std::size_t>(
          std::min<std::uint64_t>(max_points, stream_->recordsRemaining() + n));
      main.reserve(expect, !records_.colors.empty());
      if (!records_.intensities.empty()) main.intensities.reserve(expect);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (records_.invalid[i] != 0) {
        ++rejected_.nan;
        continue;
      }
      const bool no_colour =
          records_.colors.empty() || (!records_.color_invalid.empty() && records_.color_invalid[i]);
      ColoredCloud& dst = (no_colour && !records_.colors.empty()) ? colourless : main;
      dst.points.push_back(T * records_.xyz[i]);
      if (!no_colour) dst.colors.push_back(records_.colors[i]);
      if (!records_.intensities.empty()) dst.intensities.push_back(records_.intensities[i]);
    }
  }
  if (!main.empty()) {
    if (!colourless.empty()) pending_ = std::move(colourless);
    return main;
  }
  if (!colourless.empty()) return colourless;
  return std::nullopt;
}

}  // namespace travex::perception
