#include "travex/robot/TerrainRules.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "travex/core/Error.hpp"
#include "travex/core/Yaml.hpp"
#include "travex/mapping/ColorQuantizer.hpp"

namespace travex::robot {

namespace {

/// Every failure names the rules file and the key path.
struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(file + ": " + what); }

  /// A map key as text; a list or map used as a key is bad input, not a yaml-cpp conversion
  /// error.
  [[nodiscard]] std::string keyName(const YAML::Node& key, const std::string& where) const {
    if (!key.IsScalar())
      fail("a key" + (where.empty() ? std::string() : " under '" + where + "'") +
           " is a list or map, not a name");
    return key.Scalar();
  }

  void keys(const YAML::Node& map, const std::string& where,
            const std::set<std::string>& allowed) const {
    for (const auto& kv : map) {
      const std::string k = keyName(kv.first, where);
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail("unknown key '" + (where.empty() ? k : where + "." + k) + "' (allowed: " + list + ")");
      }
    }
  }
  YAML::Node require(const YAML::Node& map, const std::string& where,
                     const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull())
      fail("missing required key '" + (where.empty() ? key : where + "." + key) + "'");
    return n;
  }
  void map(const YAML::Node& n, const std::string& where) const {
    if (!n.IsMap()) fail("'" + where + "' must be a map");
  }
  double number(const YAML::Node& n, const std::string& where) const {
    if (!n.IsScalar()) fail("'" + where + "' must be a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail("'" + where + "' must be a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail("'" + where + "' = '" + n.Scalar() + "' is not a number");
    }
  }
  int integer(const YAML::Node& n, const std::string& where) const {
    const double v = number(n, where);
    if (std::abs(v - std::round(v)) > 1e-9 || std::abs(v) > 1e9)
      fail("'" + where + "' must be an integer");
    return static_cast<int>(std::lround(v));
  }
  std::string string(const YAML::Node& n, const std::string& where) const {
    if (!n.IsScalar()) fail("'" + where + "' must be a string");
    // Names end up in one-line messages, figure titles and world.yaml: no newline or tab.
    for (const char c : n.Scalar())
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        fail("'" + where + "' holds a control character (a newline or tab)");
    return n.Scalar();
  }
  double numberOr(const YAML::Node& map, const std::string& where, const std::string& key,
                  double fallback) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) return fallback;
    return number(n, where + "." + key);
  }
};

std::vector<Gait> parseGaits(const Ctx& ctx, const YAML::Node& gaits) {
  if (!gaits.IsSequence() || gaits.size() == 0) ctx.fail("'gaits' must be a non-empty list");
  std::vector<Gait> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < gaits.size(); ++i) {
    const std::string w = "gaits[" + std::to_string(i) + "]";
    const YAML::Node g = gaits[i];
    ctx.map(g, w);
    ctx.keys(g, w, {"name", "max_speed", "cycle", "step_height", "turn_rate"});
    Gait gait;
    gait.name = ctx.string(ctx.require(g, w, "name"), w + ".name");
    if (!names.insert(gait.name).second)
      ctx.fail(w + ": gait '" + gait.name + "' is declared twice");
    gait.max_speed = ctx.number(ctx.require(g, w, "max_speed"), w + ".max_speed");
    if (g["cycle"] && !g["cycle"].IsNull()) gait.cycle = ctx.number(g["cycle"], w + ".cycle");
    if (g["step_height"] && !g["step_height"].IsNull())
      gait.step_height = ctx.number(g["step_height"], w + ".step_height");
    gait.turn_rate = ctx.numberOr(g, w, "turn_rate", 0.5);
    out.push_back(gait);
  }
  return out;
}

SensorSpec parseSensor(const Ctx& ctx, const YAML::Node& n) {
  const std::string w = "robot.sensor";
  ctx.map(n, w);
  SensorSpec s;
  const std::string type = ctx.string(ctx.require(n, w, "type"), w + ".type");
  if (type == "pinhole")
    s.type = SensorType::Pinhole;
  else if (type == "ring")
    s.type = SensorType::Ring;
  else
    ctx.fail("'robot.sensor.type' = '" + type + "' is not one of pinhole|ring");
  if (s.type == SensorType::Ring)
    ctx.keys(n, w, {"type", "range", "rate_hz", "mount_height", "depth_noise"});
  else
    ctx.keys(n, w,
             {"type", "range", "rate_hz", "mount_height", "depth_noise", "hfov_deg", "vfov_deg",
              "width", "height", "pitch_deg"});
  s.range = ctx.number(ctx.require(n, w, "range"), w + ".range");
  s.rate_hz = ctx.number(ctx.require(n, w, "rate_hz"), w + ".rate_hz");
  s.mount_height = ctx.number(ctx.require(n, w, "mount_height"), w + ".mount_height");
  if (s.type == SensorType::Pinhole) {
    s.hfov_deg = ctx.number(ctx.require(n, w, "hfov_deg"), w + ".hfov_deg");
    s.vfov_deg = ctx.number(ctx.require(n, w, "vfov_deg"), w + ".vfov_deg");
    s.width = ctx.integer(ctx.require(n, w, "width"), w + ".width");
    s.height = ctx.integer(ctx.require(n, w, "height"), w + ".height");
    s.pitch_deg = ctx.number(ctx.require(n, w, "pitch_deg"), w + ".pitch_deg");
  }
  const YAML::Node dn = n["depth_noise"];
  if (dn.IsDefined() && !dn.IsNull()) {
    const std::string wd = w + ".depth_noise";
    ctx.map(dn, wd);
    ctx.keys(dn, wd, {"a", "b", "c"});
    DepthNoise d;
    d.a = ctx.number(ctx.require(dn, wd, "a"), wd + ".a");
    d.b = ctx.number(ctx.require(dn, wd, "b"), wd + ".b");
    d.c = ctx.number(ctx.require(dn, wd, "c"), wd + ".c");
    s.depth_noise = d;
  }
  return s;
}

std::array<int, 3> parseRgb(const Ctx& ctx, const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence() || n.size() != 3) ctx.fail("'" + where + "' must be a list [r, g, b]");
  std::array<int, 3> c{};
  for (std::size_t k = 0; k < 3; ++k) {
    c[k] = ctx.integer(n[k], where + "[" + std::to_string(k) + "]");
    if (c[k] < 0 || c[k] > 255) ctx.fail("'" + where + "' values must lie in 0..255");
  }
  return c;
}

}  // namespace

bool TerrainCondition::matches(const Rgb8* color, const float* descriptor) const {
  if (descriptor_bin) {
    if (!descriptor) return false;
    const float share = descriptor[*descriptor_bin];
    if (!(std::isfinite(share) && share >= min_share)) return false;
  }
  if (rgb_min || rgb_max) {
    if (!color) return false;
    const std::array<int, 3> lo = rgb_min ? *rgb_min : std::array<int, 3>{0, 0, 0};
    const std::array<int, 3> hi = rgb_max ? *rgb_max : std::array<int, 3>{255, 255, 255};
    const int c[3] = {color->r, color->g, color->b};
    for (int k = 0; k < 3; ++k)
      if (c[k] < lo[static_cast<std::size_t>(k)] || c[k] > hi[static_cast<std::size_t>(k)])
        return false;
  }
  return true;
}

TerrainRules TerrainRules::load(const std::filesystem::path& file) {
  const Ctx ctx{file.string()};
  if (!std::filesystem::exists(file)) ctx.fail("terrain rules file not found");
  if (std::filesystem::is_directory(file)) ctx.fail("is a folder, not a terrain rules file");
  YAML::Node y;
  try {
    y = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    ctx.fail(std::string("malformed YAML: ") + e.what());
  } catch (const std::exception& e) {  // a stream failure (a device, an unreadable file)
    ctx.fail(std::string("cannot be read: ") + e.what());
  }
  return parse(y, file.string());
}

TerrainRules TerrainRules::parse(const YAML::Node& y, const std::string& source) {
  const Ctx ctx{source};
  if (!y.IsMap()) ctx.fail("the file must hold a YAML map (gaits, robot, terrains, default)");
  if (const auto k = firstRepeatedKey(y)) ctx.fail(repeatedKeyMessage(*k));
  ctx.keys(
      y, "",
      {"gaits", "robot", "terrains", "default", "name", "speed_noise", "profile", "parameters"});
  for (const char* k : {"gaits", "robot", "terrains", "default"}) (void)ctx.require(y, "", k);
  TerrainRules r;
  r.source = source;
  r.gaits = parseGaits(ctx, y["gaits"]);

  const YAML::Node robot = y["robot"];
  ctx.map(robot, "robot");
  ctx.keys(robot, "robot", {"footprint_radius", "sensor"});
  r.robot.footprint_radius =
      ctx.number(ctx.require(robot, "robot", "footprint_radius"), "robot.footprint_radius");
  r.robot.sensor = parseSensor(ctx, ctx.require(robot, "robot", "sensor"));

  const YAML::Node terrains = y["terrains"];
  if (!terrains.IsSequence() || terrains.size() == 0)
    ctx.fail("'terrains' must be a non-empty list of rules");
  for (std::size_t i = 0; i < terrains.size(); ++i) {
    const std::string w = "terrains[" + std::to_string(i) + "]";
    const YAML::Node t = terrains[i];
    ctx.map(t, w);
    ctx.keys(t, w, {"id", "name", "speed", "when"});
    TerrainRule rule;
    TerrainType& tt = rule.terrain;
    tt.id = ctx.integer(ctx.require(t, w, "id"), w + ".id");
    tt.name = ctx.string(ctx.require(t, w, "name"), w + ".name");
    const std::string label = w + " (" + tt.name + ")";
    if (tt.id < 0 || tt.id > 255)
      ctx.fail(label + ": id " + std::to_string(tt.id) +
               " is outside 0..255 (terrain.png is 8-bit)");
    for (std::size_t j = 0; j < r.rules.size(); ++j)
      if (r.rules[j].terrain.id == tt.id)
        ctx.fail(label + ": id " + std::to_string(tt.id) + " is already used by terrains[" +
                 std::to_string(j) + "] (" + r.rules[j].terrain.name + "); ids must be unique");
    if (tt.name.empty()) ctx.fail(w + ".name: a terrain needs a name");
    for (std::size_t j = 0; j < r.rules.size(); ++j)
      if (r.rules[j].terrain.name == tt.name)
        ctx.fail(label + ": the name is already used by terrains[" + std::to_string(j) +
                 "]; names must be unique (the world's reports key terrains by name)");
    const YAML::Node sp = ctx.require(t, w, "speed");
    ctx.map(sp, w + ".speed");
    tt.speed.assign(r.gaits.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& kv : sp) {
      const std::string gname = ctx.keyName(kv.first, w + ".speed");
      std::size_t g = 0;
      while (g < r.gaits.size() && r.gaits[g].name != gname) ++g;
      if (g == r.gaits.size()) {
        std::string names;
        for (const auto& gait : r.gaits) names += (names.empty() ? "" : ", ") + gait.name;
        ctx.fail(label + ": speed for gait '" + gname + "', which 'gaits' does not declare (" +
                 names + ")");
      }
      tt.speed[g] = ctx.number(kv.second, w + ".speed." + gname);
      if (!(tt.speed[g] >= 0.0 && tt.speed[g] <= 1.0))
        ctx.fail(label + ": speed for gait '" + gname + "' must be a fraction in [0, 1]");
    }
    for (std::size_t g = 0; g < r.gaits.size(); ++g)
      if (std::isnan(tt.speed[g]))
        ctx.fail(label + ": no speed for gait '" + r.gaits[g].name +
                 "' (every terrain needs a speed for every gait)");
    if (const YAML::Node wn = t["when"]; wn.IsDefined() && !wn.IsNull()) {
      const std::string ww = w + ".when";
      ctx.map(wn, ww);
      ctx.keys(wn, ww, {"descriptor_bin", "min_share", "rgb_min", "rgb_max"});
      TerrainCondition c;
      if (wn["descriptor_bin"]) {
        c.descriptor_bin = ctx.integer(wn["descriptor_bin"], ww + ".descriptor_bin");
        if (*c.descriptor_bin < 0 || *c.descriptor_bin >= mapping::kDescriptorBins)
          ctx.fail(label + ": descriptor_bin " + std::to_string(*c.descriptor_bin) +
                   " is outside 0.." + std::to_string(mapping::kDescriptorBins - 1));
      }
      if (wn["min_share"]) {
        if (!c.descriptor_bin) ctx.fail(label + ": min_share needs descriptor_bin");
        c.min_share = ctx.number(wn["min_share"], ww + ".min_share");
        if (!(c.min_share >= 0.0 && c.min_share <= 1.0))
          ctx.fail(label + ": min_share must lie in [0, 1]");
      }
      if (wn["rgb_min"]) c.rgb_min = parseRgb(ctx, wn["rgb_min"], ww + ".rgb_min");
      if (wn["rgb_max"]) c.rgb_max = parseRgb(ctx, wn["rgb_max"], ww + ".rgb_max");
      if (c.rgb_min && c.rgb_max)
        for (std::size_t k = 0; k < 3; ++k)
          if ((*c.rgb_min)[k] > (*c.rgb_max)[k])
            ctx.fail(label + ": rgb_min exceeds rgb_max in channel " + "rgb"[k]);
      if (!c.descriptor_bin && !c.rgb_min && !c.rgb_max)
        ctx.fail(label + ": 'when' needs descriptor_bin or rgb_min/rgb_max");
      rule.when = c;
    }
    r.rules.push_back(rule);
  }

  r.default_id = ctx.integer(y["default"], "default");
  bool found = false;
  for (const auto& rule : r.rules) found = found || rule.terrain.id == r.default_id;
  if (!found) ctx.fail("'default' = " + std::to_string(r.default_id) + " is the id of no terrain");
  if (const YAML::Node n = y["name"]; n.IsDefined() && !n.IsNull()) r.name = ctx.string(n, "name");
  if (const YAML::Node n = y["profile"]; n.IsDefined() && !n.IsNull())
    r.profile = ctx.string(n, "profile");
  if (r.profile && *r.profile != "small" && *r.profile != "large" && *r.profile != "real")
    ctx.fail("'profile' = '" + *r.profile + "' is not one of small|large|real");
  r.speed_noise = ctx.numberOr(y, "", "speed_noise", 0.0);
  if (const YAML::Node p = y["parameters"]; p.IsDefined() && !p.IsNull()) {
    ctx.map(p, "parameters");
    r.parameters = p;
  }
  return r;
}

std::size_t TerrainRules::classify(const Rgb8* color, const float* descriptor) const {
  for (std::size_t i = 0; i < rules.size(); ++i)
    if (rules[i].when && rules[i].when->matches(color, descriptor)) return i;
  return defaultIndex();
}

std::size_t TerrainRules::defaultIndex() const {
  for (std::size_t i = 0; i < rules.size(); ++i)
    if (rules[i].terrain.id == default_id) return i;
  return 0;  // unreachable after parse(): default names a rule
}

}  // namespace travex::robot
