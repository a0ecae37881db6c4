#include "travex/perception/BagReader.hpp"

#include <console_bridge/console.h>
#include <geometry_msgs/Transform.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float32.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <regex>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::perception {

// ---- Camera model --------------------------------------------------------------------------

namespace {

enum class Distortion { kNone, kBrownConrady, kModifiedBrownConrady, kInverseBrownConrady };

Distortion distortionOf(const RealSenseIntrinsics& k) {
  if (k.pinhole()) return Distortion::kNone;
  std::string m = k.model;
  std::transform(m.begin(), m.end(), m.begin(), [](unsigned char c) { return std::tolower(c); });
  if (m == "brown conrady" || m == "plumb_bob") return Distortion::kBrownConrady;
  if (m == "modified brown conrady") return Distortion::kModifiedBrownConrady;
  if (m == "inverse brown conrady") return Distortion::kInverseBrownConrady;
  throw InvalidInput("distortion model \"" + k.model +
                     "\" with non-zero coefficients is not supported");
}

/// The Brown–Conrady polynomial on normalised coordinates (librealsense's rsutil.h forms).
Eigen::Vector2d polynomial(Distortion d, const std::array<double, 5>& c, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double f = 1 + c[0] * r2 + c[1] * r2 * r2 + c[4] * r2 * r2 * r2;
  if (d == Distortion::kModifiedBrownConrady) {
    const double xf = x * f, yf = y * f;  // tangential terms on the radially scaled point
    return {xf + 2 * c[2] * xf * yf + c[3] * (r2 + 2 * xf * xf),
            yf + 2 * c[3] * xf * yf + c[2] * (r2 + 2 * yf * yf)};
  }
  return {x * f + 2 * c[2] * x * y + c[3] * (r2 + 2 * x * x),
          y * f + 2 * c[3] * x * y + c[2] * (r2 + 2 * y * y)};
}

/// Solves polynomial(q) = target for q by fixed-point iteration (mild lens distortion).
Eigen::Vector2d invertPolynomial(Distortion d, const std::array<double, 5>& c,
                                 const Eigen::Vector2d& target) {
  Eigen::Vector2d q = target;
  for (int i = 0; i < 20; ++i) q += target - polynomial(d, c, q);
  return q;
}

/// Normalised undistorted → distorted image coordinates under model d.
Eigen::Vector2d distort(Distortion d, const std::array<double, 5>& c, const Eigen::Vector2d& n) {
  switch (d) {
    case Distortion::kNone:
      return n;
    case Distortion::kInverseBrownConrady:  // the coefficients map distorted → undistorted
      return invertPolynomial(Distortion::kBrownConrady, c, n);
    default:
      return polynomial(d, c, n);
  }
}

/// Normalised distorted → undistorted image coordinates under model d.
Eigen::Vector2d undistort(Distortion d, const std::array<double, 5>& c, const Eigen::Vector2d& n) {
  switch (d) {
    case Distortion::kNone:
      return n;
    case Distortion::kInverseBrownConrady:
      return polynomial(Distortion::kBrownConrady, c, n);
    default:
      return invertPolynomial(d, c, n);
  }
}

}  // namespace

bool RealSenseIntrinsics::pinhole() const {
  return std::all_of(coeffs.begin(), coeffs.end(), [](double c) { return c == 0.0; });
}

std::optional<Eigen::Vector2d> RealSenseIntrinsics::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0.0)) return std::nullopt;
  Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  const Distortion d = distortionOf(*this);
  if (d != Distortion::kNone) n = distort(d, coeffs, n);
  return Eigen::Vector2d(fx * n.x() + cx, fy * n.y() + cy);
}

Eigen::Vector3d RealSenseIntrinsics::deproject(double u, double v, double z) const {
  Eigen::Vector2d n((u - cx) / fx, (v - cy) / fy);
  const Distortion d = distortionOf(*this);
  if (d != Distortion::kNone) n = undistort(d, coeffs, n);
  return Eigen::Vector3d(n.x() * z, n.y() * z, z);
}

// ---- Frame range ---------------------------------------------------------------------------

void parseBagFrameRange(const std::string& text, BagReader::Options& options,
                        const std::string& flag) {
  auto number = [&](const std::string& s) -> std::size_t {
    std::size_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      throw InvalidConfig(flag + " '" + text +
                          "': expected a frame range A:B (frames A…B−1), A:, :B or A");
    return v;
  };
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    options.first_frame = number(text);
    options.end_frame = options.first_frame + 1;
    return;
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  options.first_frame = a.empty() ? 0 : number(a);
  options.end_frame.reset();
  if (!b.empty()) {
    options.end_frame = number(b);
    if (*options.end_frame <= options.first_frame)
      throw InvalidConfig(flag + " '" + text + "': the end frame must be after the first");
  }
}

// ---- Reader --------------------------------------------------------------------------------

namespace {

constexpr const char* kDepthFrame = "camera_depth_optical_frame";

RealSenseIntrinsics intrinsicsOf(const sensor_msgs::CameraInfo& ci) {
  RealSenseIntrinsics k;
  k.width = static_cast<int>(ci.width);
  k.height = static_cast<int>(ci.height);
  k.fx = ci.K[0];
  k.cx = ci.K[2];
  k.fy = ci.K[4];
  k.cy = ci.K[5];
  k.model = ci.distortion_model;
  for (std::size_t i = 0; i < 5 && i < ci.D.size(); ++i) k.coeffs[i] = ci.D[i];
  return k;
}

Pose3 poseOf(const geometry_msgs::Transform& t) {
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (!(q.norm() > 1e-9)) q = Eigen::Quaterniond::Identity();
  Pose3 T = Pose3::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

/// Channel layout of a colour encoding: bytes per pixel and the byte of R, G, B.
struct ColorLayout {
  int bpp = 0, r = 0, g = 0, b = 0;
};

std::optional<ColorLayout> colorLayout(const std::string& encoding) {
  if (encoding == "rgb8") return ColorLayout{3, 0, 1, 2};
  if (encoding == "bgr8") return ColorLayout{3, 2, 1, 0};
  if (encoding == "rgba8") return ColorLayout{4, 0, 1, 2};
  if (encoding == "bgra8") return ColorLayout{4, 2, 1, 0};
  if (encoding == "mono8" || encoding == "8UC1") return ColorLayout{1, 0, 0, 0};
  return std::nullopt;
}

template <typename T>
T loadLe(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double readScalar(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case sensor_msgs::PointField::INT8:
      return loadLe<std::int8_t>(p);
    case sensor_msgs::PointField::UINT8:
      return loadLe<std::uint8_t>(p);
    case sensor_msgs::PointField::INT16:
      return loadLe<std::int16_t>(p);
    case sensor_msgs::PointField::UINT16:
      return loadLe<std::uint16_t>(p);
    case sensor_msgs::PointField::INT32:
      return loadLe<std::int32_t>(p);
    case sensor_msgs::PointField::UINT32:
      return loadLe<std::uint32_t>(p);
    case sensor_msgs::PointField::FLOAT32:
      return loadLe<float>(p);
    case sensor_msgs::PointField::FLOAT64:
      return loadLe<double>(p);
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t sizeOf(std::uint8_t type) {
  static const std::size_t kSize[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return type >= 1 && type <= 8 ? kSize[type] : 0;
}

}  // namespace

struct BagReader::Impl {
  std::filesystem::path path;
  Options options;
  rosbag::Bag bag;
  BagInfo info;
  std::vector<rosbag::MessageInstance> frames;  ///< depth images or PointCloud2, bag order
  std::vector<rosbag::MessageInstance> colors;  ///< colour images, bag order
  std::vector<double> color_times;              ///< [s] bag receipt times of `colors`
  std::optional<ColorLayout> color_layout;
  std::vector<Eigen::Vector3d> rays;  ///< depth pixel rays at z = 1 (row-major)
  std::size_t next = 0;               ///< next frame index to decode
  std::size_t end = 0;                ///< one past the last frame to decode
  std::size_t frames_read = 0;
  std::size_t no_depth = 0;       ///< depth pixels without a return (zero)
  std::size_t outside_color = 0;  ///< depth points the paired colour frame does not see
  RejectCounts invalid;           ///< invalid pixels an organized frame keeps as NaN, by reason

  struct CachedColor {
    std::size_t index;
    double stamp;
    boost::shared_ptr<sensor_msgs::Image> image;
  };
  std::vector<CachedColor> color_cache;  ///< at most a few decoded colour frames

  // The decoded frame being delivered: coloured (or colourless) points, then the uncoloured.
  ColoredCloud current, uncolored;
  std::size_t current_pos = 0, uncolored_pos = 0;
  RejectCounts* rejected = nullptr;
  std::size_t* records = nullptr;

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(path.string() + ": " + what);
  }

  template <typename T>
  boost::shared_ptr<T> first(const std::string& topic) {
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view)
      if (auto msg = m.instantiate<T>()) return msg;
    return nullptr;
  }

  void open() {
    {
      std::ifstream in(path, std::ios::binary);
      if (!in) fail("cannot open ROS bag");
      char magic[13] = {};
      in.read(magic, 13);
      if (std::string(magic, 9) != "#ROSBAG V") fail("not a ROS bag (no #ROSBAG magic line)");
      if (std::string(magic, 13) != "#ROSBAG V2.0\n")
        fail("ROS bag version " + std::string(magic + 9, 3) + " is not supported (only 2.0)");
    }
    // rosbag and ROS's header parser print their errors through console_bridge before they
    // throw ("Error: Received an invalid TCPROS header ... at line 103 in header.cpp"). The
    // exception text reaches the user in our one line, so the library's own log is turned off;
    // travex logs nothing through console_bridge.
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    try {
      bag.open(path.string(), rosbag::bagmode::Read);
    } catch (const std::exception& e) {
      fail(std::string("cannot read ROS bag (truncated or corrupt?): ") + e.what());
    }
    std::map<std::string, std::string> types;
    std::map<std::string, std::size_t> counts;
    {
      rosbag::View all(bag);
      for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
      for (const auto& [topic, type] : types)
        counts[topic] = rosbag::View(bag, rosbag::TopicQuery(topic)).size();
    }
    static const std::regex kDepth(R"(^/device_(\d+)/sensor_(\d+)/Depth_(\d+)/image/data$)");
    std::string depth_topic, cloud_topic;
    if (!options.topic.empty()) {
      const auto it = types.find(options.topic);
      if (it == types.end()) fail("has no topic " + options.topic);
      if (it->second == "sensor_msgs/PointCloud2")
        cloud_topic = options.topic;
      else if (it->second == "sensor_msgs/Image" && std::regex_match(options.topic, kDepth))
        depth_topic = options.topic;
      else
        fail("topic " + options.topic + " (" + it->second +
             ") is neither sensor_msgs/PointCloud2 nor a RealSense depth stream");
    } else {
      for (const auto& [topic, type] : types)
        if (type == "sensor_msgs/Image" && std::regex_match(topic, kDepth)) {
          depth_topic = topic;
          break;
        }
      if (depth_topic.empty()) {
        std::size_t best = 0;
        for (const auto& [topic, type] : types)
          if (type == "sensor_msgs/PointCloud2" && (cloud_topic.empty() || counts[topic] > best)) {
            cloud_topic = topic;
            best = counts[topic];
          }
      }
    }
    if (depth_topic.empty() && cloud_topic.empty())
      fail(
          "has no depth: neither a RealSense depth stream (/device_*/sensor_*/Depth_*/image/data)"
          " nor a sensor_msgs/PointCloud2 topic among its " +
          std::to_string(types.size()) + " topics");
    if (!depth_topic.empty())
      openRealSense(depth_topic, types);
    else
      openPointCloud2(cloud_topic);

    info.frames = frames.size();
    end = std::min(frames.size(), options.end_frame.value_or(frames.size()));
    next = options.first_frame;
    if (options.first_frame >= frames.size() && !frames.empty())
      throw InvalidConfig(path.string() + ": frame range starts at frame " +
                          std::to_string(options.first_frame) + ", the bag has " +
                          std::to_string(frames.size()) + " frames (0…" +
                          std::to_string(frames.size() - 1) + ")");
  }

  void openRealSense(const std::string& depth_topic,
                     const std::map<std::string, std::string>& types) {
    std::smatch m;
    std::regex_match(depth_topic, m,
                     std::regex(R"(^/device_(\d+)/sensor_(\d+)/(Depth_\d+)/image/data$)"));
    const std::string device = "/device_" + m[1].str();
    const std::string sensor = device + "/sensor_" + m[2].str();
    const std::string stream = sensor + "/" + m[3].str();
    info.kind = BagInfo::Kind::RealSense;
    info.topic = depth_topic;
    const auto depth_info = first<sensor_msgs::CameraInfo>(stream + "/info/camera_info");
    if (!depth_info) fail("RealSense depth stream " + stream + " has no info/camera_info");
    info.depth = intrinsicsOf(*depth_info);
    if (info.depth.width <= 0 || info.depth.height <= 0 || !(info.depth.fx > 0) ||
        !(info.depth.fy > 0))
      fail("depth camera_info of " + stream + " has no usable intrinsics");
    try {
      (void)distortionOf(info.depth);
    } catch (const InvalidInput& e) {
      fail(std::string("depth camera: ") + e.what());
    }
    if (const auto unit = first<std_msgs::Float32>(sensor + "/option/Depth Units/value")) {
      if (!(unit->data > 0.0f) || !std::isfinite(unit->data))
        fail("depth units " + formatNumber(unit->data) + " is not a positive length");
      // The unit is recorded as a float (0.001f = 0.0010000000475): take the shortest decimal
      // that round-trips to it, the value it was set from, so 3 m is 3.000 m, not 3.00000014.
      char text[32];
      const auto end = std::to_chars(text, text + sizeof text, unit->data).ptr;
      std::from_chars(text, end, info.depth_unit);
      info.depth_unit_recorded = true;
    }
    Pose3 T_depth_ref = Pose3::Identity();
    if (const auto tf = first<geometry_msgs::Transform>(stream + "/tf/0"))
      T_depth_ref = poseOf(*tf);

    // The first colour stream of the same device, with its intrinsics and extrinsics.
    static const std::regex kColor(R"(^/device_\d+/sensor_\d+/Color_\d+/image/data$)");
    for (const auto& [topic, type] : types) {
      if (type != "sensor_msgs/Image" || topic.rfind(device + "/", 0) != 0 ||
          !std::regex_match(topic, kColor))
        continue;
      const std::string cstream = topic.substr(0, topic.size() - std::string("/image/data").size());
      const auto cinfo = first<sensor_msgs::CameraInfo>(cstream + "/info/camera_info");
      const auto ctf = first<geometry_msgs::Transform>(cstream + "/tf/0");
      if (!cinfo || !ctf) continue;  // cannot be aligned: not used (documented)
      info.color = intrinsicsOf(*cinfo);
      if (info.color.width <= 0 || !(info.color.fx > 0) || !(info.color.fy > 0)) continue;
      try {
        (void)distortionOf(info.color);
      } catch (const InvalidInput& e) {
        fail(std::string("colour camera: ") + e.what());
      }
      info.color_topic = topic;
      info.T_color_depth = poseOf(*ctf) * T_depth_ref.inverse();
      break;
    }
    rosbag::View depth_view(bag, rosbag::TopicQuery(depth_topic));
    for (const rosbag::MessageInstance& mi : depth_view) frames.push_back(mi);
    if (!info.color_topic.empty()) {
      rosbag::View color_view(bag, rosbag::TopicQuery(info.color_topic));
      for (const rosbag::MessageInstance& mi : color_view) {
        colors.push_back(mi);
        color_times.push_back(mi.getTime().toSec());
      }
      info.color_frames = colors.size();
    }
    rays.resize(static_cast<std::size_t>(info.depth.width) * info.depth.height);
    for (int v = 0; v < info.depth.height; ++v)
      for (int u = 0; u < info.depth.width; ++u)
        rays[static_cast<std::size_t>(v) * info.depth.width + u] = info.depth.deproject(u, v, 1.0);
  }

  void openPointCloud2(const std::string& topic) {
    info.kind = BagInfo::Kind::PointCloud2;
    info.topic = topic;
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& mi : view) frames.push_back(mi);
  }

  /// A decoded colour frame (shared with the cache).
  struct ColorFrame {
    double stamp = 0.0;
    boost::shared_ptr<sensor_msgs::Image> image;
  };

  /// The decoded colour frame nearest in time to a depth frame, within max_color_offset.
  std::optional<ColorFrame> colorFor(double bag_time, double stamp) {
    if (colors.empty()) return std::nullopt;
    const auto at = static_cast<std::ptrdiff_t>(
        std::lower_bound(color_times.begin(), color_times.end(), bag_time) - color_times.begin());
    std::optional<ColorFrame> best;
    // Receipt order follows capture order up to a frame or two: check the neighbours by stamp.
    for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(at - 3, 0);
         i < std::min<std::ptrdiff_t>(at + 3, static_cast<std::ptrdiff_t>(colors.size())); ++i) {
      ColorFrame c = decodedColor(static_cast<std::size_t>(i));
      if (c.image && (!best || std::abs(c.stamp - stamp) < std::abs(best->stamp - stamp)))
        best = std::move(c);
    }
    if (best && std::abs(best->stamp - stamp) <= options.max_color_offset) return best;
    return std::nullopt;
  }

  ColorFrame decodedColor(std::size_t index) {
    for (const auto& c : color_cache)
      if (c.index == index) return {c.stamp, c.image};
    if (color_cache.size() >= 8) color_cache.erase(color_cache.begin());
    CachedColor c{index, 0.0, colors[index].instantiate<sensor_msgs::Image>()};
    if (c.image) {
      const auto layout = colorLayout(c.image->encoding);
      const std::size_t need = static_cast<std::size_t>(c.image->height) * c.image->step;
      if (!layout)
        fail("colour frame " + std::to_string(index) + " has unsupported encoding " +
             c.image->encoding + " (rgb8, bgr8, rgba8, bgra8, mono8)");
      if (static_cast<int>(c.image->width) != info.color.width ||
          static_cast<int>(c.image->height) != info.color.height ||
          c.image->step < c.image->width * static_cast<std::uint32_t>(layout->bpp) ||
          c.image->data.size() < need)
        fail("colour frame " + std::to_string(index) + " (" + std::to_string(c.image->width) + "×" +
             std::to_string(c.image->height) + ") does not match its camera_info or is short");
      color_layout = layout;
      info.color_encoding = c.image->encoding;
      c.stamp = c.image->header.stamp.toSec();
    }
    color_cache.push_back(c);
    return {c.stamp, c.image};
  }

  void decodeRealSense(std::size_t index) {
    const auto img = frames[index].instantiate<sensor_msgs::Image>();
    if (!img) fail("depth frame " + std::to_string(index) + " is not a sensor_msgs/Image");
    const int w = info.depth.width, h = info.depth.height;
    if (img->encoding != "mono16" && img->encoding != "16UC1")
      fail("depth frame " + std::to_string(index) + " has encoding " + img->encoding +
           ", expected mono16 or 16UC1");
    if (static_cast<int>(img->width) != w || static_cast<int>(img->height) != h ||
        img->step < 2u * img->width ||
        img->data.size() < static_cast<std::size_t>(img->step) * img->height)
      fail("depth frame " + std::to_string(index) + " (" + std::to_string(img->width) + "×" +
           std::to_string(img->height) + ") does not match its camera_info (" + std::to_string(w) +
           "×" + std::to_string(h) + ") or is short");
    const double stamp = img->header.stamp.toSec();
    const std::optional<ColorFrame> color = colorFor(frames[index].getTime().toSec(), stamp);
    current = ColoredCloud{};
    uncolored = ColoredCloud{};
    for (ColoredCloud* c : {&current, &uncolored}) {
      c->frame = kDepthFrame;
      c->stamp = stamp;
      c->scan_index = static_cast<int>(index);
    }
    // Organized (the default): every pixel in place, NaN where there is no depth or, with a
    // colour frame, no colour. keep_uncolored with a colour frame: unorganized, coloured points
    // then colourless ones, zero-depth pixels dropped as no returns.
    const bool organized = !(options.keep_uncolored && color);
    const std::size_t n = static_cast<std::size_t>(w) * h;
    const Eigen::Vector3d nan_point =
        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (organized) {
      current.width = w;
      current.height = h;
      current.points.assign(n, nan_point);
      if (color) current.colors.assign(n, Rgb8{});
    } else {
      current.reserve(n, true);
    }
    const double unit = info.depth_unit;
    const bool swap = img->is_bigendian != 0;
    const Eigen::Isometry3d& T = info.T_color_depth;
    const RealSenseIntrinsics& kc = info.color;
    const Distortion color_distortion = color ? distortionOf(kc) : Distortion::kNone;
    for (int v = 0; v < h; ++v) {
      const std::uint8_t* row = img->data.data() + static_cast<std::size_t>(v) * img->step;
      for (int u = 0; u < w; ++u) {
        const std::size_t k = static_cast<std::size_t>(v) * w + u;
        std::uint16_t raw = loadLe<std::uint16_t>(row + 2 * u);
        if (swap) raw = static_cast<std::uint16_t>((raw >> 8) | (raw << 8));
        if (raw == 0) {
          ++no_depth;
          ++(organized ? invalid.no_return : rejected->no_return);
          continue;
        }
        const Eigen::Vector3d p = rays[k] * (raw * unit);
        if (!color) {
          current.points[k] = p;
          continue;
        }
        const Eigen::Vector3d q = T * p;
        long cu = -1, cv = -1;
        if (q.z() > 0.0) {
          Eigen::Vector2d nq(q.x() / q.z(), q.y() / q.z());
          if (color_distortion != Distortion::kNone) nq = distort(color_distortion, kc.coeffs, nq);
          cu = std::lround(kc.fx * nq.x() + kc.cx);
          cv = std::lround(kc.fy * nq.y() + kc.cy);
        }
        if (cu < 0 || cv < 0 || cu >= kc.width || cv >= kc.height) {
          ++outside_color;
          if (organized)
            ++invalid.no_color;
          else
            uncolored.points.push_back(p);
          continue;
        }
        const std::uint8_t* c = color->image->data.data() +
                                static_cast<std::size_t>(cv) * color->image->step +
                                static_cast<std::size_t>(cu) * color_layout->bpp;
        const Rgb8 rgb{c[color_layout->r], c[color_layout->g], c[color_layout->b]};
        if (organized) {
          current.points[k] = p;
          current.colors[k] = rgb;
        } else {
          current.points.push_back(p);
          current.colors.push_back(rgb);
        }
      }
    }
    *records += static_cast<std::size_t>(w) * h;
  }

  void decodePointCloud2(std::size_t index) {
    const auto pc = frames[index].instantiate<sensor_msgs::PointCloud2>();
    if (!pc) fail("message " + std::to_string(index) + " is not a sensor_msgs/PointCloud2");
    const std::string where = "PointCloud2 message " + std::to_string(index) + " on " + info.topic;
    if (pc->is_bigendian) fail(where + " is big-endian (not supported)");
    struct Field {
      std::uint32_t offset = 0;
      std::uint8_t type = 0;
      bool present = false;
    };
    std::map<std::string, Field> fields;
    for (const auto& f : pc->fields) {
      const std::size_t size = sizeOf(f.datatype);
      if (size == 0)
        fail(where + ": field " + f.name + " has unknown datatype " + std::to_string(f.datatype));
      if (f.offset + size * std::max<std::uint32_t>(f.count, 1) > pc->point_step)
        fail(where + ": field " + f.name + " lies outside the point step");
      fields[f.name] = Field{f.offset, f.datatype, true};
    }
    const Field x = fields["x"], y = fields["y"], z = fields["z"];
    for (const auto& [name, f] : {std::pair<const char*, Field>{"x", x}, {"y", y}, {"z", z}}) {
      if (!f.present) fail(where + " has no field " + name);
      if (f.type != sensor_msgs::PointField::FLOAT32 && f.type != sensor_msgs::PointField::FLOAT64)
        fail(where + ": field " + name + " is not FLOAT32 or FLOAT64");
    }
    Field packed = fields.count("rgb")    ? fields["rgb"]
                   : fields.count("rgba") ? fields["rgba"]
                                          : Field{};
    if (packed.present && packed.type != sensor_msgs::PointField::FLOAT32 &&
        packed.type != sensor_msgs::PointField::UINT32 &&
        packed.type != sensor_msgs::PointField::INT32)
      packed.present = false;
    const Field r = fields["r"], g = fields["g"], b = fields["b"];
    const bool separate = !packed.present && r.present && g.present && b.present &&
                          r.type == sensor_msgs::PointField::UINT8 &&
                          g.type == sensor_msgs::PointField::UINT8 &&
                          b.type == sensor_msgs::PointField::UINT8;
    const Field intensity = fields["intensity"];
    const std::size_t W = pc->width, H = pc->height;
    if (static_cast<std::size_t>(pc->point_step) * W > pc->row_step ||
        pc->data.size() < static_cast<std::size_t>(pc->row_step) * H)
      fail(where + ": data (" + std::to_string(pc->data.size()) + " bytes) is shorter than " +
           std::to_string(H) + " rows of " + std::to_string(pc->row_step) + " bytes");
    current = ColoredCloud{};
    uncolored = ColoredCloud{};
    current.frame = pc->header.frame_id;
    current.stamp = pc->header.stamp.toSec();
    current.scan_index = static_cast<int>(index);
    if (H > 1) {
      current.width = static_cast<int>(W);
      current.height = static_cast<int>(H);
    }
    const std::size_t n = W * H;
    current.points.resize(n);
    if (packed.present || separate) current.colors.resize(n);
    if (intensity.present) current.intensities.resize(n);
    for (std::size_t row = 0, k = 0; row < H; ++row) {
      const std::uint8_t* p = pc->data.data() + row * pc->row_step;
      for (std::size_t col = 0; col < W; ++col, ++k, p += pc->point_step) {
        current.points[k] =
            Eigen::Vector3d(readScalar(p + x.offset, x.type), readScalar(p + y.offset, y.type),
                            readScalar(p + z.offset, z.type));
        if (packed.present) {
          const auto v = loadLe<std::uint32_t>(p + packed.offset);
          current.colors[k] = Rgb8{static_cast<std::uint8_t>(v >> 16),
                                   static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
        } else if (separate) {
          current.colors[k] = Rgb8{p[r.offset], p[g.offset], p[b.offset]};
        }
        if (intensity.present)
          current.intensities[k] =
              static_cast<float>(readScalar(p + intensity.offset, intensity.type));
      }
    }
    *records += n;
  }

  /// Takes up to max_points from `from` starting at `pos` (whole rows when organized).
  static ColoredCloud slice(const ColoredCloud& from, std::size_t& pos, std::size_t max_points) {
    std::size_t count = std::min(max_points, from.size() - pos);
    ColoredCloud out;
    out.frame = from.frame;
    out.stamp = from.stamp;
    out.scan_index = from.scan_index;
    out.sensor_origin = from.sensor_origin;
    out.T_frame_sensor = from.T_frame_sensor;
    if (from.organized()) {
      const std::size_t w = static_cast<std::size_t>(from.width);
      const std::size_t rows = std::max<std::size_t>(1, max_points / w);
      count = std::min(rows * w, from.size() - pos);
      out.width = from.width;
      out.height = static_cast<int>(count / w);
    }
    out.points.assign(from.points.begin() + pos, from.points.begin() + pos + count);
    if (from.hasColor())
      out.colors.assign(from.colors.begin() + pos, from.colors.begin() + pos + count);
    if (!from.intensities.empty())
      out.intensities.assign(from.intensities.begin() + pos,
                             from.intensities.begin() + pos + count);
    pos += count;
    return out;
  }

  std::optional<ColoredCloud> nextChunk(std::size_t max_points) {
    max_points = std::max<std::size_t>(max_points, 1);
    while (true) {
      if (current_pos < current.size()) return slice(current, current_pos, max_points);
      if (uncolored_pos < uncolored.size()) return slice(uncolored, uncolored_pos, max_points);
      if (next >= end) return std::nullopt;
      const std::size_t index = next++;
      current_pos = uncolored_pos = 0;
      try {
        if (info.kind == BagInfo::Kind::RealSense)
          decodeRealSense(index);
        else
          decodePointCloud2(index);
      } catch (const InvalidInput&) {
        throw;
      } catch (const std::exception& e) {
        fail("frame " + std::to_string(index) +
             " cannot be read (truncated or corrupt?): " + e.what());
      }
      ++frames_read;
    }
  }
};

BagReader::BagReader(const std::filesystem::path& path) : BagReader(path, Options{}) {}

BagReader::BagReader(const std::filesystem::path& path, Options options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = options;
  impl_->rejected = &rejected_;
  impl_->records = &records_read_;
  try {
    impl_->open();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    impl_->fail(std::string("cannot read ROS bag: ") + e.what());
  }
}

BagReader::~BagReader() = default;

std::optional<ColoredCloud> BagReader::next(std::size_t max_points) {
  return impl_->nextChunk(max_points);
}

std::optional<std::size_t> BagReader::recordsTotal() const {
  if (impl_->info.kind != BagInfo::Kind::RealSense) return std::nullopt;
  const std::size_t frames =
      impl_->end > impl_->options.first_frame ? impl_->end - impl_->options.first_frame : 0;
  return frames * static_cast<std::size_t>(impl_->info.depth.width) * impl_->info.depth.height;
}

const BagInfo& BagReader::info() const { return impl_->info; }
std::size_t BagReader::framesRead() const { return impl_->frames_read; }
std::size_t BagReader::pixelsWithoutDepth() const { return impl_->no_depth; }
std::size_t BagReader::pixelsOutsideColor() const { return impl_->outside_color; }
RejectCounts BagReader::invalidDelivered() const { return impl_->invalid; }

std::unique_ptr<CloudSource> openBag(const std::filesystem::path& path) {
  return std::make_unique<BagReader>(path);
}

}  // namespace travex::perception
