#include "travex/robot/World.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Yaml.hpp"
#include "travex/mapping/Render.hpp"
#include "travex/planning/Footprint.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// YAML helpers: every failure names the file and the key path.

struct YamlCtx {
  std::string file;  // e.g. "worlds/tiny/world.yaml"
  [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(file + ": " + what); }
};

std::string joinKey(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

/// A map key as text; a list or map used as a key is bad input (yaml-cpp's own conversion error
/// would surface as an internal failure).
std::string keyName(const YamlCtx& ctx, const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar())
    ctx.fail("a key" + (where.empty() ? std::string() : " under '" + where + "'") +
             " is a list or map, not a name");
  return key.Scalar();
}

void checkKeys(const YamlCtx& ctx, const YAML::Node& map, const std::string& where,
               const std::set<std::string>& allowed) {
  for (const auto& kv : map) {
    const std::string k = keyName(ctx, kv.first, where);
    if (!allowed.count(k))
      ctx.fail("unknown key '" + joinKey(where, k) +
               "' (world-format.md allows only its own keys; put anything else under extra:)");
  }
}

YAML::Node requireKey(const YamlCtx& ctx, const YAML::Node& map, const std::string& where,
                      const std::string& key) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) ctx.fail("missing required key '" + joinKey(where, key) + "'");
  return n;
}

void requireMap(const YamlCtx& ctx, const YAML::Node& n, const std::string& where) {
  if (!n.IsMap()) ctx.fail("'" + where + "' must be a map");
}

double asNumber(const YamlCtx& ctx, const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) ctx.fail("'" + where + "' must be a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) ctx.fail("'" + where + "' must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    ctx.fail("'" + where + "' = '" + n.Scalar() + "' is not a number");
  }
}

int asInt(const YamlCtx& ctx, const YAML::Node& n, const std::string& where) {
  const double v = asNumber(ctx, n, where);
  if (std::abs(v - std::round(v)) > 1e-9 || std::abs(v) > 1e9)
    ctx.fail("'" + where + "' must be an integer");
  return static_cast<int>(std::lround(v));
}

std::string asString(const YamlCtx& ctx, const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) ctx.fail("'" + where + "' must be a string");
  return n.Scalar();
}

Position2 asPoint(const YamlCtx& ctx, const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence() || n.size() != 2) ctx.fail("'" + where + "' must be a list [x, y]");
  return Position2(asNumber(ctx, n[0], where + "[0]"), asNumber(ctx, n[1], where + "[1]"));
}

double numberOr(const YamlCtx& ctx, const YAML::Node& map, const std::string& where,
                const std::string& key, double fallback) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return asNumber(ctx, n, joinKey(where, key));
}

// ---------------------------------------------------------------------------------------------
// PNG header: the colour type and bit depth decide what an image is, before OpenCV expands
// paletted images to BGR and hides the difference.

struct PngHeader {
  int width = 0, height = 0, bit_depth = 0, color_type = 0;
};

PngHeader readPngHeader(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InvalidInput(file.string() + ": cannot open image");
  std::array<unsigned char, 33> b{};
  in.read(reinterpret_cast<char*>(b.data()), b.size());
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() < 33 || !std::equal(sig, sig + 8, b.begin()) ||
      std::string(reinterpret_cast<const char*>(&b[12]), 4) != "IHDR")
    throw InvalidInput(file.string() + ": not a PNG file");
  auto be32 = [&](int o) {
    return static_cast<int>((static_cast<std::uint32_t>(b[o]) << 24) | (b[o + 1] << 16) |
                            (b[o + 2] << 8) | b[o + 3]);
  };
  return PngHeader{be32(16), be32(20), b[24], b[25]};
}

std::string pngKind(const PngHeader& h) {
  std::string kind;
  switch (h.color_type) {
    case 0:
      kind = "grayscale";
      break;
    case 2:
      kind = "RGB";
      break;
    case 3:
      kind = "paletted";
      break;
    case 4:
      kind = "grayscale+alpha";
      break;
    case 6:
      kind = "RGBA";
      break;
    default:
      kind = "colour type " + std::to_string(h.color_type);
  }
  return std::to_string(h.bit_depth) + "-bit " + kind;
}

// A PNG's chunks are checked before OpenCV decodes it. On a truncated or corrupt file libpng
// prints its own "libpng error: ..." on stderr before OpenCV returns an empty image, so one bad
// file gave two lines. Walking the chunks (4-byte length, type, data, CRC-32 of type and data;
// PNG specification, section 5.3; zlib's crc32) finds those faults first and names them.
/// The file's bytes, once its chunks are whole; OpenCV then decodes these bytes.
std::vector<unsigned char> readCheckedPng(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InvalidInput(file.string() + ": cannot open image");
  std::vector<unsigned char> d((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  auto be32 = [&](std::size_t o) {
    return (static_cast<std::uint32_t>(d[o]) << 24) | (static_cast<std::uint32_t>(d[o + 1]) << 16) |
           (static_cast<std::uint32_t>(d[o + 2]) << 8) | d[o + 3];
  };
  std::size_t at = 8;  // after the signature, which readPngHeader checked
  while (true) {
    if (at + 12 > d.size())
      throw InvalidInput(file.string() + ": truncated PNG (" + std::to_string(d.size()) +
                         " bytes, no IEND chunk)");
    const std::uint32_t len = be32(at);
    const std::string type(reinterpret_cast<const char*>(&d[at + 4]), 4);
    if (len > d.size() - at - 12)
      throw InvalidInput(file.string() + ": truncated PNG (chunk " + type + " at byte " +
                         std::to_string(at) + " runs past the end of the file)");
    if (::crc32(0L, &d[at + 4], static_cast<uInt>(len + 4)) != be32(at + 8 + len))
      throw InvalidInput(file.string() + ": corrupt PNG (CRC mismatch in chunk " + type +
                         " at byte " + std::to_string(at) + ")");
    if (type == "IEND") return d;
    at += 12 + len;
  }
}

/// Collects what is written to the process's stderr (fd 2) while alive. libpng reports a data
/// stream shorter than the header's size ("libpng error: Not enough image data") on stderr itself
/// before OpenCV returns an empty image, which put two lines out for one bad file; the text goes
/// into the one InvalidInput line instead.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    saved_ = file_ ? ::dup(2) : -1;
    if (saved_ >= 0) ::dup2(::fileno(file_), 2);
  }
  ~StderrCapture() { restore(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  /// Restores fd 2 and returns the captured text, its lines joined by "; ".
  std::string finish() {
    restore();
    std::string text;
    if (file_) {
      std::rewind(file_);
      for (int c; (c = std::fgetc(file_)) != EOF && text.size() < 500;)
        text += c == '\n' ? ';' : static_cast<char>(c);
      std::fclose(file_);
      file_ = nullptr;
    }
    while (!text.empty() && (text.back() == ';' || text.back() == ' ')) text.pop_back();
    return text;
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

/// World::digest(): CRC-32 (zlib) over the bytes load() reads (world.yaml, then the three
/// images), each preceded by its size so that bytes moved from one file to the next change it.
class FilesDigest {
 public:
  void add(const unsigned char* data, std::size_t n) {
    unsigned char le[8];
    for (int i = 0; i < 8; ++i)
      le[i] = static_cast<unsigned char>(static_cast<std::uint64_t>(n) >> (8 * i));
    crc_ = ::crc32(crc_, le, 8);
    crc_ = ::crc32(crc_, data, static_cast<uInt>(n));
  }
  [[nodiscard]] std::string text() const {
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08lx", static_cast<unsigned long>(crc_ & 0xffffffffUL));
    return std::string("crc32:") + hex;
  }

 private:
  uLong crc_ = ::crc32(0L, Z_NULL, 0);
};

/// Reads and decodes a PNG whose header was checked, adding its bytes to `digest`.
cv::Mat readImage(const fs::path& file, const PngHeader& h, FilesDigest& digest) {
  const std::vector<unsigned char> bytes = readCheckedPng(file);
  digest.add(bytes.data(), bytes.size());
  const std::string size = std::to_string(h.width) + " x " + std::to_string(h.height);
  cv::Mat m;
  std::string said;
  {
    StderrCapture capture;
    try {
      m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      // Beyond CV_IO_MAX_IMAGE_PIXELS (2^30 by default) OpenCV throws instead of decoding.
      capture.finish();
      throw InvalidInput(file.string() + ": cannot decode image of " + size + " pixels (" + e.err +
                         ")");
    }
    said = capture.finish();
  }
  if (m.empty())
    throw InvalidInput(file.string() + ": cannot decode image of " + size + " pixels" +
                       (said.empty() ? std::string() : " (" + said + ")"));
  return m;
}

/// A name as a YAML scalar that reads back as the same string anywhere, flow maps included:
/// plain when it is a simple identifier that YAML would not read as a boolean or null, else
/// double-quoted with escapes (a terrain named "turf: green, wet" made an unloadable world.yaml).
std::string yamlName(const std::string& s) {
  static const std::set<std::string> kReserved = {"true", "false", "yes", "no", "on",
                                                  "off",  "null",  "y",   "n"};
  std::string lower;
  for (const char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  bool plain = !s.empty() && !kReserved.count(lower) &&
               (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_');
  for (const char c : s)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                      c == '.' || c == '/');
  if (plain) return s;
  std::string q = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      q += buf;
    } else {
      q += c;  // UTF-8 bytes pass through
    }
  }
  return q + "\"";
}

std::string flowYaml(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// ---------------------------------------------------------------------------------------------
// Parsing of world.yaml into a WorldSpec (key presence and types; values are checked by
// validateSpec so that in-memory worlds get the same checks).

SensorSpec parseSensor(const YamlCtx& ctx, const YAML::Node& n) {
  const std::string w = "robot.sensor";
  requireMap(ctx, n, w);
  SensorSpec s;
  const std::string type = asString(ctx, requireKey(ctx, n, w, "type"), w + ".type");
  if (type == "pinhole") {
    s.type = SensorType::Pinhole;
  } else if (type == "ring") {
    s.type = SensorType::Ring;
  } else {
    ctx.fail("'robot.sensor.type' = '" + type + "' is not one of pinhole|ring");
  }
  const std::set<std::string> common = {"type", "range", "rate_hz", "mount_height", "depth_noise"};
  if (s.type == SensorType::Ring) {
    std::vector<std::string> bad;
    for (const auto& kv : n)
      if (const std::string k = keyName(ctx, kv.first, w); !common.count(k)) bad.push_back(k);
    if (!bad.empty()) {
      std::string list;
      for (const auto& k : bad) list += (list.empty() ? "" : ", ") + k;
      ctx.fail("ring sensor has pinhole-only keys [" + list +
               "] (a ring takes only type, range, rate_hz, mount_height, depth_noise)");
    }
  } else {
    checkKeys(ctx, n, w,
              {"type", "range", "rate_hz", "mount_height", "depth_noise", "hfov_deg", "vfov_deg",
               "width", "height", "pitch_deg"});
  }
  s.range = asNumber(ctx, requireKey(ctx, n, w, "range"), w + ".range");
  s.rate_hz = asNumber(ctx, requireKey(ctx, n, w, "rate_hz"), w + ".rate_hz");
  s.mount_height = asNumber(ctx, requireKey(ctx, n, w, "mount_height"), w + ".mount_height");
  if (s.type == SensorType::Pinhole) {
    s.hfov_deg = asNumber(ctx, requireKey(ctx, n, w, "hfov_deg"), w + ".hfov_deg");
    s.vfov_deg = asNumber(ctx, requireKey(ctx, n, w, "vfov_deg"), w + ".vfov_deg");
    s.width = asInt(ctx, requireKey(ctx, n, w, "width"), w + ".width");
    s.height = asInt(ctx, requireKey(ctx, n, w, "height"), w + ".height");
    s.pitch_deg = asNumber(ctx, requireKey(ctx, n, w, "pitch_deg"), w + ".pitch_deg");
  }
  const YAML::Node dn = n["depth_noise"];
  if (dn.IsDefined() && !dn.IsNull()) {
    const std::string wd = w + ".depth_noise";
    requireMap(ctx, dn, wd);
    checkKeys(ctx, dn, wd, {"a", "b", "c"});
    DepthNoise d;
    d.a = asNumber(ctx, requireKey(ctx, dn, wd, "a"), wd + ".a");
    d.b = asNumber(ctx, requireKey(ctx, dn, wd, "b"), wd + ".b");
    d.c = asNumber(ctx, requireKey(ctx, dn, wd, "c"), wd + ".c");
    s.depth_noise = d;
  }
  return s;
}

WorldSpec parseSpec(const YamlCtx& ctx, const YAML::Node& y) {
  if (!y.IsMap()) ctx.fail("the file must hold a YAML map");
  if (const auto k = firstRepeatedKey(y)) ctx.fail(repeatedKeyMessage(*k));
  checkKeys(ctx, y, "",
            {"name", "resolution", "origin", "elevation_scale", "elevation_offset", "images",
             "gaits", "terrains", "speed_noise", "robot", "start", "bounds", "profile",
             "parameters", "tours", "extra"});
  for (const char* k : {"name", "resolution", "origin", "elevation_scale", "elevation_offset",
                        "gaits", "terrains", "robot"})
    requireKey(ctx, y, "", k);

  WorldSpec s;
  s.name = asString(ctx, y["name"], "name");
  s.resolution = asNumber(ctx, y["resolution"], "resolution");
  s.origin = asPoint(ctx, y["origin"], "origin");
  s.elevation_scale = asNumber(ctx, y["elevation_scale"], "elevation_scale");
  s.elevation_offset = asNumber(ctx, y["elevation_offset"], "elevation_offset");

  if (const YAML::Node im = y["images"]; im.IsDefined() && !im.IsNull()) {
    requireMap(ctx, im, "images");
    checkKeys(ctx, im, "images", {"color", "elevation", "terrain"});
    if (im["color"]) s.color_image = asString(ctx, im["color"], "images.color");
    if (im["elevation"]) s.elevation_image = asString(ctx, im["elevation"], "images.elevation");
    if (im["terrain"]) s.terrain_image = asString(ctx, im["terrain"], "images.terrain");
  }

  const YAML::Node gaits = y["gaits"];
  if (!gaits.IsSequence() || gaits.size() == 0) ctx.fail("'gaits' must be a non-empty list");
  for (std::size_t i = 0; i < gaits.size(); ++i) {
    const std::string w = "gaits[" + std::to_string(i) + "]";
    const YAML::Node g = gaits[i];
    requireMap(ctx, g, w);
    checkKeys(ctx, g, w, {"name", "max_speed", "cycle", "step_height", "turn_rate"});
    Gait gait;
    gait.name = asString(ctx, requireKey(ctx, g, w, "name"), w + ".name");
    gait.max_speed = asNumber(ctx, requireKey(ctx, g, w, "max_speed"), w + ".max_speed");
    if (g["cycle"] && !g["cycle"].IsNull()) gait.cycle = asNumber(ctx, g["cycle"], w + ".cycle");
    if (g["step_height"] && !g["step_height"].IsNull())
      gait.step_height = asNumber(ctx, g["step_height"], w + ".step_height");
    gait.turn_rate = numberOr(ctx, g, w, "turn_rate", 0.5);
    s.gaits.push_back(gait);
  }

  const YAML::Node terrains = y["terrains"];
  if (!terrains.IsSequence() || terrains.size() == 0)
    ctx.fail("'terrains' must be a non-empty list");
  for (std::size_t i = 0; i < terrains.size(); ++i) {
    const std::string w = "terrains[" + std::to_string(i) + "]";
    const YAML::Node t = terrains[i];
    requireMap(ctx, t, w);
    checkKeys(ctx, t, w, {"id", "name", "speed"});
    TerrainType tt;
    tt.id = asInt(ctx, requireKey(ctx, t, w, "id"), w + ".id");
    tt.name = asString(ctx, requireKey(ctx, t, w, "name"), w + ".name");
    const YAML::Node sp = requireKey(ctx, t, w, "speed");
    requireMap(ctx, sp, w + ".speed");
    tt.speed.assign(s.gaits.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& kv : sp) {
      const std::string gname = keyName(ctx, kv.first, w + ".speed");
      auto it = std::find_if(s.gaits.begin(), s.gaits.end(),
                             [&](const Gait& g) { return g.name == gname; });
      if (it == s.gaits.end())
        ctx.fail("terrain '" + tt.name + "' gives a speed for unknown gait '" + gname + "'");
      tt.speed[static_cast<std::size_t>(it - s.gaits.begin())] =
          asNumber(ctx, kv.second, w + ".speed." + gname);
    }
    for (std::size_t g = 0; g < s.gaits.size(); ++g)
      if (std::isnan(tt.speed[g]))
        ctx.fail("terrain '" + tt.name + "' (id " + std::to_string(tt.id) +
                 ") has no speed for gait '" + s.gaits[g].name +
                 "' (every terrain needs a speed for every gait)");
    s.terrains.push_back(tt);
  }

  s.speed_noise = numberOr(ctx, y, "", "speed_noise", 0.0);

  const YAML::Node robot = y["robot"];
  requireMap(ctx, robot, "robot");
  checkKeys(ctx, robot, "robot", {"footprint_radius", "sensor"});
  s.robot.footprint_radius =
      asNumber(ctx, requireKey(ctx, robot, "robot", "footprint_radius"), "robot.footprint_radius");
  s.robot.sensor = parseSensor(ctx, requireKey(ctx, robot, "robot", "sensor"));

  if (const YAML::Node st = y["start"]; st.IsDefined() && !st.IsNull()) {
    requireMap(ctx, st, "start");
    checkKeys(ctx, st, "start", {"x", "y", "yaw"});
    s.has_start = true;
    s.start.position = Position2(asNumber(ctx, requireKey(ctx, st, "start", "x"), "start.x"),
                                 asNumber(ctx, requireKey(ctx, st, "start", "y"), "start.y"));
    s.start.yaw = numberOr(ctx, st, "start", "yaw", 0.0);
  }
  if (const YAML::Node b = y["bounds"]; b.IsDefined() && !b.IsNull()) {
    if (!b.IsSequence() || b.size() != 4) ctx.fail("'bounds' must be [xmin, ymin, xmax, ymax]");
    s.has_bounds = true;
    s.bounds = Bounds{asNumber(ctx, b[0], "bounds[0]"), asNumber(ctx, b[1], "bounds[1]"),
                      asNumber(ctx, b[2], "bounds[2]"), asNumber(ctx, b[3], "bounds[3]")};
  }
  if (const YAML::Node p = y["profile"]; p.IsDefined() && !p.IsNull())
    s.profile = asString(ctx, p, "profile");
  if (const YAML::Node p = y["parameters"]; p.IsDefined() && !p.IsNull()) {
    requireMap(ctx, p, "parameters");
    s.parameters = p;
  }
  if (const YAML::Node t = y["tours"]; t.IsDefined() && !t.IsNull()) {
    requireMap(ctx, t, "tours");
    for (const auto& kv : t) {
      Tour tour;
      tour.name = keyName(ctx, kv.first, "tours");
      const std::string w = "tours." + tour.name;
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        ctx.fail("'" + w + "' must be a non-empty list of [x, y] points");
      for (std::size_t i = 0; i < kv.second.size(); ++i)
        tour.points.push_back(asPoint(ctx, kv.second[i], w + "[" + std::to_string(i) + "]"));
      s.tours.push_back(tour);
    }
  }
  if (const YAML::Node e = y["extra"]; e.IsDefined()) s.extra = e;
  return s;
}

/// Gait and tour names become parts of output file names (explore's
/// figures/cost_prediction_GAIT.png and model/cost_GAIT.tif, experiment's runs/.../tour-TOUR):
/// a '/' in one made sub-folders, and "../" wrote, and experiment's fresh-folder step removed,
/// outside --out.
void checkFileNamePart(const YamlCtx& ctx, const std::string& what, const std::string& name) {
  if (name.find_first_of(std::string("/\0", 2)) != std::string::npos)
    ctx.fail(what + " '" + name +
             "' holds a '/' or a NUL character (names become parts of output file names)");
}

/// Value checks shared by load() and create().
void validateSpec(const YamlCtx& ctx, const WorldSpec& s) {
  if (s.name.empty()) ctx.fail("'name' must not be empty");
  if (!(s.resolution > 0))
    ctx.fail("'resolution' must be > 0, got " + formatNumber(s.resolution, 12));
  if (!(s.elevation_scale > 0))
    ctx.fail("'elevation_scale' must be > 0, got " + formatNumber(s.elevation_scale, 12));
  if (s.gaits.empty()) ctx.fail("'gaits' must be a non-empty list");
  std::set<std::string> names;
  for (const Gait& g : s.gaits) {
    if (g.name.empty()) ctx.fail("a gait has an empty name");
    if (!names.insert(g.name).second) ctx.fail("gait '" + g.name + "' is declared twice");
    checkFileNamePart(ctx, "gait", g.name);
    if (!(g.max_speed > 0) || !std::isfinite(g.max_speed))
      ctx.fail("gait '" + g.name + "': max_speed must be > 0, got " +
               formatNumber(g.max_speed, 12));
    if (!(g.turn_rate > 0) || !std::isfinite(g.turn_rate))
      ctx.fail("gait '" + g.name + "': turn_rate must be > 0, got " +
               formatNumber(g.turn_rate, 12));
  }
  if (s.terrains.empty()) ctx.fail("'terrains' must be a non-empty list");
  std::set<int> ids;
  for (const TerrainType& t : s.terrains) {
    if (t.id < 0 || t.id > 255)
      ctx.fail("terrain '" + t.name + "': id " + std::to_string(t.id) + " is outside 0..255");
    if (!ids.insert(t.id).second)
      ctx.fail("terrain id " + std::to_string(t.id) + " is declared twice");
    if (t.speed.size() != s.gaits.size())
      ctx.fail("terrain '" + t.name + "' lacks a speed for every gait");
    for (std::size_t g = 0; g < t.speed.size(); ++g)
      if (!(t.speed[g] >= 0.0 && t.speed[g] <= 1.0))
        ctx.fail("terrain '" + t.name + "': speed for gait '" + s.gaits[g].name +
                 "' = " + formatNumber(t.speed[g], 12) + " is not a fraction in [0, 1]");
  }
  if (!(s.speed_noise >= 0.0 && s.speed_noise < 1.0 / 3.0))
    ctx.fail("'speed_noise' = " + formatNumber(s.speed_noise, 12) +
             " must be in [0, 1/3) (the clamped factor 1 - 3 sigma must stay positive)");
  if (!(s.robot.footprint_radius >= 0) || !std::isfinite(s.robot.footprint_radius))
    ctx.fail("'robot.footprint_radius' must be >= 0, got " +
             formatNumber(s.robot.footprint_radius, 12));
  const SensorSpec& se = s.robot.sensor;
  if (!(se.range > 0))
    ctx.fail("'robot.sensor.range' must be > 0, got " + formatNumber(se.range, 12));
  if (!(se.rate_hz > 0))
    ctx.fail("'robot.sensor.rate_hz' must be > 0, got " + formatNumber(se.rate_hz, 12));
  if (se.type == SensorType::Pinhole) {
    if (!(se.hfov_deg > 0 && se.hfov_deg < 180))
      ctx.fail("'robot.sensor.hfov_deg' must be in (0, 180), got " + formatNumber(se.hfov_deg, 12));
    if (!(se.vfov_deg > 0 && se.vfov_deg < 180))
      ctx.fail("'robot.sensor.vfov_deg' must be in (0, 180), got " + formatNumber(se.vfov_deg, 12));
    if (se.width < 1 || se.height < 1 || se.width > 8192 || se.height > 8192)
      ctx.fail("'robot.sensor.width' and 'height' must be in 1..8192");
    if (!(se.pitch_deg > -90 && se.pitch_deg < 90))
      ctx.fail("'robot.sensor.pitch_deg' must be in (-90, 90), got " +
               formatNumber(se.pitch_deg, 12));
  }
  if (se.depth_noise && (se.depth_noise->a < 0 || se.depth_noise->b < 0))
    ctx.fail("'robot.sensor.depth_noise' a and b must be >= 0");
  if (s.profile != "small" && s.profile != "large" && s.profile != "real")
    ctx.fail("'profile' = '" + s.profile + "' is not one of small|large|real");
  if (s.has_bounds && !(s.bounds.xmin < s.bounds.xmax && s.bounds.ymin < s.bounds.ymax))
    ctx.fail("'bounds' must satisfy xmin < xmax and ymin < ymax");
  std::set<std::string> tours;
  for (const Tour& t : s.tours) {
    if (!tours.insert(t.name).second) ctx.fail("tour '" + t.name + "' is declared twice");
    checkFileNamePart(ctx, "tour", t.name);
    if (t.points.empty()) ctx.fail("tour '" + t.name + "' has no points");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Layer geometricPassability(const Layer& elevation, double obstacle_roughness) {
  const int w = static_cast<int>(elevation.rows()), h = static_cast<int>(elevation.cols());
  Layer pass = Layer::Ones(w, h);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const double z = elevation(ix, iy);
      bool obstacle = false;
      for (int dy = -1; dy <= 1 && !obstacle; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= w || jy >= h) continue;
          const double zn = elevation(jx, jy);
          // Eq. 7–9: roughness = max step to the 8-neighbourhood; an obstacle when it *exceeds*
          // ρ (world-format.md). The elevations are float32 (≤ ½ ulp each): a step that equals ρ
          // in the file's units (e.g. 250 units of 0.001 m) must not exceed it by rounding.
          const double slack =
              2.0 * std::numeric_limits<float>::epsilon() * std::max(std::abs(zn), std::abs(z));
          if (std::abs(zn - z) > obstacle_roughness + slack) {
            obstacle = true;
            break;
          }
        }
      if (obstacle) pass(ix, iy) = 0.0f;
    }
  return pass;
}

World World::load(const fs::path& dir, std::optional<double> obstacle_roughness) {
  const fs::path yaml_file = dir / "world.yaml";
  YamlCtx ctx{yaml_file.string()};
  if (fs::is_regular_file(dir))
    throw InvalidInput(dir.string() + ": is a file; --world takes the world's folder");
  if (!fs::is_directory(dir)) throw InvalidInput(dir.string() + ": world folder does not exist");
  if (!fs::exists(yaml_file)) ctx.fail("missing (a world folder holds world.yaml)");
  if (fs::is_directory(yaml_file)) ctx.fail("is a folder, not the world's YAML file");
  // Read once: the text is parsed and is the first part of the world's digest.
  std::string text;
  {
    std::ifstream in(yaml_file, std::ios::binary);
    if (!in) ctx.fail("cannot be read");
    std::ostringstream all;
    all << in.rdbuf();
    if (in.bad()) ctx.fail("cannot be read");
    text = all.str();
  }
  FilesDigest digest;
  digest.add(reinterpret_cast<const unsigned char*>(text.data()), text.size());
  YAML::Node y;
  try {
    y = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ctx.fail(std::string("malformed YAML: ") + e.what());
  } catch (const std::exception& e) {  // a stream failure (a device, an unreadable file)
    ctx.fail(std::string("cannot be read: ") + e.what());
  }
  World w;
  w.spec_ = parseSpec(ctx, y);
  validateSpec(ctx, w.spec_);
  w.folder_ = dir;

  // Images: check the PNG type from the header, then decode with IMREAD_UNCHANGED.
  const fs::path color_file = dir / w.spec_.color_image;
  const fs::path elev_file = dir / w.spec_.elevation_image;
  const fs::path terr_file = dir / w.spec_.terrain_image;
  for (const fs::path& f : {color_file, elev_file, terr_file})
    if (!fs::exists(f)) throw InvalidInput(f.string() + ": image file is missing");
  const PngHeader hc = readPngHeader(color_file);
  const PngHeader he = readPngHeader(elev_file);
  const PngHeader ht = readPngHeader(terr_file);
  if (!(hc.bit_depth == 8 && (hc.color_type == 2 || hc.color_type == 6)))
    throw InvalidInput(color_file.string() + ": must be an 8-bit RGB or RGBA PNG, got " +
                       pngKind(hc));
  if (!(he.bit_depth == 16 && he.color_type == 0))
    throw InvalidInput(elev_file.string() + ": must be a 16-bit single-channel PNG, got " +
                       pngKind(he));
  if (!(ht.bit_depth == 8 && ht.color_type == 0))
    throw InvalidInput(terr_file.string() +
                       ": must be an 8-bit single-channel grayscale PNG of terrain ids, got " +
                       pngKind(ht));
  if (hc.width != he.width || hc.width != ht.width || hc.height != he.height ||
      hc.height != ht.height)
    throw InvalidInput(dir.string() + ": image sizes differ: " + w.spec_.color_image + " " +
                       std::to_string(hc.width) + "x" + std::to_string(hc.height) + ", " +
                       w.spec_.elevation_image + " " + std::to_string(he.width) + "x" +
                       std::to_string(he.height) + ", " + w.spec_.terrain_image + " " +
                       std::to_string(ht.width) + "x" + std::to_string(ht.height));
  const cv::Mat color = readImage(color_file, hc, digest);
  const cv::Mat elev = readImage(elev_file, he, digest);
  const cv::Mat terr = readImage(terr_file, ht, digest);
  if (elev.type() != CV_16UC1)
    throw InvalidInput(elev_file.string() + ": did not decode as 16-bit single-channel");
  if (terr.type() != CV_8UC1)
    throw InvalidInput(terr_file.string() + ": did not decode as 8-bit single-channel");
  if (color.type() != CV_8UC3 && color.type() != CV_8UC4)
    throw InvalidInput(color_file.string() + ": did not decode as 8-bit RGB(A)");

  const int W = color.cols, H = color.rows;
  w.color_.resize(static_cast<std::size_t>(W) * H);
  w.elevation_.resize(W, H);
  w.terrain_ids_.resize(W, H);
  const int nc = color.channels();
  for (int r = 0; r < H; ++r) {
    const int iy = H - 1 - r;  // image row 0 is the top (largest y)
    const auto* crow = color.ptr<std::uint8_t>(r);
    const auto* erow = elev.ptr<std::uint16_t>(r);
    const auto* trow = terr.ptr<std::uint8_t>(r);
    for (int ix = 0; ix < W; ++ix) {
      // OpenCV decodes to BGR(A); the file stores RGB(A).
      w.color_[static_cast<std::size_t>(iy) * W + ix] =
          Rgb8{crow[nc * ix + 2], crow[nc * ix + 1], crow[nc * ix + 0]};
      w.elevation_(ix, iy) =
          static_cast<float>(w.spec_.elevation_offset + erow[ix] * w.spec_.elevation_scale);
      w.terrain_ids_(ix, iy) = trow[ix];
    }
  }
  w.finish(ctx.file, obstacle_roughness);
  w.digest_ = digest.text();
  return w;
}

World World::create(WorldSpec spec, std::vector<Rgb8> color, Layer elevation, IntLayer terrain,
                    const std::string& source, std::optional<double> obstacle_roughness) {
  YamlCtx ctx{source};
  validateSpec(ctx, spec);
  const auto W = elevation.rows(), H = elevation.cols();
  if (terrain.rows() != W || terrain.cols() != H || color.size() != static_cast<std::size_t>(W * H))
    ctx.fail("image sizes differ (colour, elevation and terrain layers)");
  if (W == 0 || H == 0) ctx.fail("the world has no cells");
  for (Eigen::Index i = 0; i < elevation.size(); ++i)
    if (!std::isfinite(elevation(i))) ctx.fail("elevation must be finite everywhere");
  World w;
  w.spec_ = std::move(spec);
  w.color_ = std::move(color);
  w.elevation_ = std::move(elevation);
  w.terrain_ids_ = std::move(terrain);
  w.finish(source, obstacle_roughness);
  return w;
}

void World::finish(const std::string& source, std::optional<double> obstacle_roughness) {
  YamlCtx ctx{source};
  geometry_.resolution = spec_.resolution;
  geometry_.origin = spec_.origin;
  geometry_.width = static_cast<int>(elevation_.rows());
  geometry_.height = static_cast<int>(elevation_.cols());
  const fs::path terr_file = folder_.empty() ? fs::path(source) : folder_ / spec_.terrain_image;

  // Terrain ids → indices; an undeclared id is an error naming terrain.png and the pixel.
  std::array<int, 256> index_of{};
  index_of.fill(-1);
  for (std::size_t i = 0; i < spec_.terrains.size(); ++i)
    index_of[static_cast<std::size_t>(spec_.terrains[i].id)] = static_cast<int>(i);
  terrain_index_.resize(geometry_.width, geometry_.height);
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix) {
      const int id = terrain_ids_(ix, iy);
      const int idx = (id >= 0 && id < 256) ? index_of[static_cast<std::size_t>(id)] : -1;
      if (idx < 0)
        throw InvalidInput(terr_file.string() + ": value " + std::to_string(id) + " at column " +
                           std::to_string(ix) + ", row " +
                           std::to_string(geometry_.height - 1 - iy) +
                           " matches no terrain id in world.yaml");
      terrain_index_(ix, iy) = idx;
    }

  // ρ_obstacle: explicit > the world's parameters: > the Table 3 value of its profile.
  Parameters p(parseProfile(spec_.profile));
  p.applyYaml(spec_.parameters, source + " parameters");
  obstacle_roughness_ = obstacle_roughness ? *obstacle_roughness : p.get("obstacle_roughness");
  passability_ = geometricPassability(elevation_, obstacle_roughness_);
  valid_ = planning::validRobotPositions(passability_, geometry_, spec_.robot.footprint_radius);

  if (!spec_.has_bounds)
    spec_.bounds =
        Bounds{geometry_.origin.x(), geometry_.origin.y(), geometry_.origin.x() + geometry_.sizeX(),
               geometry_.origin.y() + geometry_.sizeY()};
  // A world whose bounds miss its images has nothing to explore or evaluate (world-format.md is
  // silent; an exploration ended at once with "no spatial goal left" and evaluate reported a
  // coverage of 0 with exit 0). Bounds that reach beyond the images are allowed: only the cells
  // inside both count.
  if (spec_.has_bounds) {
    const double x0 = geometry_.origin.x(), y0 = geometry_.origin.y();
    const double x1 = x0 + geometry_.sizeX(), y1 = y0 + geometry_.sizeY();
    const Bounds& b = spec_.bounds;
    if (!(b.xmax > x0 && b.xmin < x1 && b.ymax > y0 && b.ymin < y1))
      ctx.fail("'bounds' [" + formatNumber(b.xmin, 12) + ", " + formatNumber(b.ymin, 12) + ", " +
               formatNumber(b.xmax, 12) + ", " + formatNumber(b.ymax, 12) +
               "] lie outside the images, which cover x " + formatNumber(x0, 12) + " to " +
               formatNumber(x1, 12) + " and y " + formatNumber(y0, 12) + " to " +
               formatNumber(y1, 12) + " m");
  }
  if (!spec_.has_start) {
    // Default start: the valid robot position nearest the image centre (lowest index on ties).
    const Position2 centre =
        geometry_.origin + 0.5 * Position2(geometry_.sizeX(), geometry_.sizeY());
    double best = std::numeric_limits<double>::infinity();
    std::optional<CellIndex> best_cell;
    for (int iy = 0; iy < geometry_.height; ++iy)
      for (int ix = 0; ix < geometry_.width; ++ix) {
        if (valid_(ix, iy) < 0.5f) continue;
        const double d = (geometry_.center(ix, iy) - centre).squaredNorm();
        if (d < best) {
          best = d;
          best_cell = CellIndex(ix, iy);
        }
      }
    if (!best_cell)
      throw NoValidRobotPosition(ctx.file +
                                 ": the world has no valid robot position (footprint radius " +
                                 formatNumber(spec_.robot.footprint_radius, 12) + " m)");
    spec_.start = Pose2{geometry_.center(*best_cell), 0.0};
  }
  auto checkPoint = [&](const std::string& what, const Position2& q) {
    if (!geometry_.cellAt(q))
      ctx.fail(what + " (" + formatNumber(q.x(), 12) + ", " + formatNumber(q.y(), 12) +
               ") lies outside the images");
    if (!isValidRobotPosition(q))
      ctx.fail(what + " (" + formatNumber(q.x(), 12) + ", " + formatNumber(q.y(), 12) +
               ") is not a valid robot position: its footprint (radius " +
               formatNumber(spec_.robot.footprint_radius, 12) +
               " m) overlaps an obstacle or the image edge");
  };
  if (spec_.has_start) checkPoint("start", spec_.start.position);
  for (const Tour& t : spec_.tours)
    for (std::size_t i = 0; i < t.points.size(); ++i)
      checkPoint("tour " + t.name + " point " + std::to_string(i), t.points[i]);
}

const Tour& World::tour(const std::string& name) const {
  for (const Tour& t : spec_.tours)
    if (t.name == name) return t;
  std::string names;
  for (const Tour& t : spec_.tours) names += (names.empty() ? "" : ", ") + t.name;
  throw InvalidInput("world " + spec_.name + ": no tour named '" + name + "' (tours: " +
                     (names.empty() ? "none; a tour is a list of valid robot positions under "
                                      "tours: in world.yaml, world-format.md"
                                    : names) +
                     ")");
}

bool World::isValidRobotPosition(const Position2& p) const {
  const auto c = geometry_.cellAt(p);
  return c && valid_((*c).x(), (*c).y()) > 0.5f;
}

std::optional<double> World::elevationAt(const Position2& p) const {
  const auto c = geometry_.cellAt(p);
  if (!c) return std::nullopt;
  return elevation_((*c).x(), (*c).y());
}

MetersPerSecond World::speed(GaitId gait, int ix, int iy) const {
  if (!geometry_.contains(ix, iy)) return 0.0;
  const auto& g = spec_.gaits.at(static_cast<std::size_t>(gait));
  return g.max_speed * spec_.terrains[static_cast<std::size_t>(terrain_index_(ix, iy))]
                           .speed[static_cast<std::size_t>(gait)];
}

MetersPerSecond World::speedAt(GaitId gait, const Position2& p) const {
  const CellIndex c = geometry_.cellOf(p);
  return speed(gait, c.x(), c.y());
}

MetersPerSecond World::maxSpeed() const {
  double v = 0.0;
  for (const Gait& g : spec_.gaits) v = std::max(v, g.max_speed);
  return v;
}

std::optional<GaitId> World::gaitIndex(const std::string& name) const {
  for (std::size_t i = 0; i < spec_.gaits.size(); ++i)
    if (spec_.gaits[i].name == name) return static_cast<GaitId>(i);
  return std::nullopt;
}

std::vector<std::pair<std::string, double>> World::impliedParameters() const {
  return {{"cell_size", spec_.resolution},
          {"robot_radius", spec_.robot.footprint_radius},
          {"sensor_range", spec_.robot.sensor.range},
          {"v_max", maxSpeed()}};
}

Layer World::relativeTraversability() const {
  Layer t = geometry_.makeLayer(0.0f);
  const double vmax = maxSpeed();
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix) {
      if (passability_(ix, iy) < 0.5f) continue;
      double best = 0.0;
      for (std::size_t g = 0; g < spec_.gaits.size(); ++g)
        best = std::max(best, speed(static_cast<GaitId>(g), ix, iy));
      t(ix, iy) = static_cast<float>(best / vmax);
    }
  return t;
}

void World::save(const fs::path& dir) const {
  const int W = geometry_.width, H = geometry_.height;
  cv::Mat color(H, W, CV_8UC3), elev(H, W, CV_16UC1), terr(H, W, CV_8UC1);
  for (int r = 0; r < H; ++r) {
    const int iy = H - 1 - r;
    for (int ix = 0; ix < W; ++ix) {
      const Rgb8 c = color_[static_cast<std::size_t>(iy) * W + ix];
      color.at<cv::Vec3b>(r, ix) = cv::Vec3b(c.b, c.g, c.r);  // OpenCV writes BGR as RGB
      const double v =
          std::round((elevation_(ix, iy) - spec_.elevation_offset) / spec_.elevation_scale);
      if (v < 0 || v > 65535)
        throw InvalidInput((dir / spec_.elevation_image).string() + ": elevation " +
                           formatNumber(elevation_(ix, iy), 12) +
                           " m does not fit 16 bits with offset " +
                           formatNumber(spec_.elevation_offset, 12) + " and scale " +
                           formatNumber(spec_.elevation_scale, 12));
      elev.at<std::uint16_t>(r, ix) = static_cast<std::uint16_t>(v);
      terr.at<std::uint8_t>(r, ix) = static_cast<std::uint8_t>(terrain_ids_(ix, iy));
    }
  }
  mapping::writeImage(color, dir / spec_.color_image);
  mapping::writeImage(elev, dir / spec_.elevation_image);
  mapping::writeImage(terr, dir / spec_.terrain_image);

  std::ostringstream y;
  const SensorSpec& se = spec_.robot.sensor;
  y << "# travex world (shared/docs/world-format.md)\n";
  y << "name: " << yamlName(spec_.name) << "\n";
  y << "resolution: " << formatNumber(spec_.resolution, 12) << "\n";
  y << "origin: [" << formatNumber(spec_.origin.x(), 12) << ", "
    << formatNumber(spec_.origin.y(), 12) << "]\n";
  y << "elevation_scale: " << formatNumber(spec_.elevation_scale, 12) << "\n";
  y << "elevation_offset: " << formatNumber(spec_.elevation_offset, 12) << "\n";
  if (spec_.color_image != "color.png" || spec_.elevation_image != "elevation.png" ||
      spec_.terrain_image != "terrain.png")
    y << "images: {color: " << yamlName(spec_.color_image)
      << ", elevation: " << yamlName(spec_.elevation_image)
      << ", terrain: " << yamlName(spec_.terrain_image) << "}\n";
  y << "gaits:\n";
  for (const Gait& g : spec_.gaits) {
    y << "  - {name: " << yamlName(g.name) << ", max_speed: " << formatNumber(g.max_speed, 12);
    if (g.cycle) y << ", cycle: " << formatNumber(*g.cycle, 12);
    if (g.step_height) y << ", step_height: " << formatNumber(*g.step_height, 12);
    y << ", turn_rate: " << formatNumber(g.turn_rate, 12) << "}\n";
  }
  y << "terrains:\n";
  for (const TerrainType& t : spec_.terrains) {
    y << "  - {id: " << t.id << ", name: " << yamlName(t.name) << ", speed: {";
    for (std::size_t g = 0; g < t.speed.size(); ++g)
      y << (g ? ", " : "") << yamlName(spec_.gaits[g].name) << ": " << formatNumber(t.speed[g], 12);
    y << "}}\n";
  }
  y << "speed_noise: " << formatNumber(spec_.speed_noise, 12) << "\n";
  y << "robot:\n  footprint_radius: " << formatNumber(spec_.robot.footprint_radius, 12)
    << "\n  sensor:\n";
  y << "    type: " << (se.type == SensorType::Pinhole ? "pinhole" : "ring") << "\n";
  y << "    range: " << formatNumber(se.range, 12)
    << "\n    rate_hz: " << formatNumber(se.rate_hz, 12) << "\n";
  y << "    mount_height: " << formatNumber(se.mount_height, 12) << "\n";
  if (se.type == SensorType::Pinhole) {
    y << "    hfov_deg: " << formatNumber(se.hfov_deg, 12)
      << "\n    vfov_deg: " << formatNumber(se.vfov_deg, 12) << "\n";
    y << "    width: " << se.width << "\n    height: " << se.height << "\n";
    y << "    pitch_deg: " << formatNumber(se.pitch_deg, 12) << "\n";
  }
  if (se.depth_noise)
    y << "    depth_noise: {a: " << formatNumber(se.depth_noise->a, 12)
      << ", b: " << formatNumber(se.depth_noise->b, 12)
      << ", c: " << formatNumber(se.depth_noise->c, 12) << "}\n";
  if (spec_.has_start)
    y << "start: {x: " << formatNumber(spec_.start.position.x(), 12)
      << ", y: " << formatNumber(spec_.start.position.y(), 12)
      << ", yaw: " << formatNumber(spec_.start.yaw, 12) << "}\n";
  if (spec_.has_bounds)
    y << "bounds: [" << formatNumber(spec_.bounds.xmin, 12) << ", "
      << formatNumber(spec_.bounds.ymin, 12) << ", " << formatNumber(spec_.bounds.xmax, 12) << ", "
      << formatNumber(spec_.bounds.ymax, 12) << "]\n";
  y << "profile: " << spec_.profile << "\n";
  if (spec_.parameters && !spec_.parameters.IsNull())
    y << "parameters: " << flowYaml(spec_.parameters) << "\n";
  if (!spec_.tours.empty()) {
    y << "tours:\n";
    for (const Tour& t : spec_.tours) {
      y << "  " << yamlName(t.name) << ": [";
      for (std::size_t i = 0; i < t.points.size(); ++i)
        y << (i ? ", " : "") << "[" << formatNumber(t.points[i].x(), 12) << ", "
          << formatNumber(t.points[i].y(), 12) << "]";
      y << "]\n";
    }
  }
  if (spec_.extra && !spec_.extra.IsNull()) y << "extra: " << flowYaml(spec_.extra) << "\n";
  writeTextAtomically(dir / "world.yaml", y.str());
}

void World::writeColorPreview(const fs::path& file) const {
  const int W = geometry_.width, H = geometry_.height;
  cv::Mat img(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r)
    for (int ix = 0; ix < W; ++ix) {
      const Rgb8 c = color(ix, H - 1 - r);
      img.at<cv::Vec3b>(r, ix) = cv::Vec3b(c.b, c.g, c.r);
    }
  mapping::writeImage(img, file);
}

void World::writeTraversabilityPreview(const fs::path& file) const {
  const int W = geometry_.width, H = geometry_.height;
  const Layer t = relativeTraversability();
  // Upscale small worlds so the outline and tour points stay visible.
  const int s = std::max(1, 500 / std::max(W, H));
  cv::Mat img(H * s, W * s, CV_8UC3);
  for (int r = 0; r < H * s; ++r)
    for (int c = 0; c < W * s; ++c) {
      const auto v = static_cast<std::uint8_t>(std::lround(255.0 * t(c / s, H - 1 - r / s)));
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
    }
  auto toPx = [&](const Position2& p) {
    return cv::Point(
        static_cast<int>(std::lround((p.x() - geometry_.origin.x()) / geometry_.resolution * s)),
        static_cast<int>(
            std::lround(H * s - (p.y() - geometry_.origin.y()) / geometry_.resolution * s)));
  };
  const Bounds& b = spec_.bounds;
  cv::rectangle(img, toPx(Position2(b.xmin, b.ymax)), toPx(Position2(b.xmax, b.ymin)),
                cv::Scalar(0, 0, 255), std::max(1, s / 2));
  if (!spec_.tours.empty())
    for (const Position2& p : spec_.tours.front().points)
      cv::circle(img, toPx(p), std::max(3, 2 * s), cv::Scalar(255, 80, 0), cv::FILLED);
  mapping::writeImage(img, file);
}

}  // namespace travex::robot
