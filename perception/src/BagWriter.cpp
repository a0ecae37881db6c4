#include "travex/perception/BagWriter.hpp"

#include <geometry_msgs/Transform.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float32.h>
#include <std_msgs/String.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstring>

#include "travex/core/Error.hpp"

namespace travex::perception {

namespace {

ros::Time rosTime(Seconds t) {
  if (!(t >= 0.0)) t = 0.0;
  return ros::Time(t);
}

/// rosbag refuses receipt times before ros::TIME_MIN (1 ns).
ros::Time receiptTime(Seconds t) { return std::max(rosTime(t), ros::TIME_MIN); }

std_msgs::Header header(Seconds stamp, const std::string& frame_id) {
  std_msgs::Header h;
  h.stamp = rosTime(stamp);
  h.frame_id = frame_id;
  return h;
}

}  // namespace

struct BagWriter::Impl {
  std::filesystem::path path;
  rosbag::Bag bag;
  bool open = false;

  template <typename T>
  void write(const std::string& topic, Seconds time, const T& msg) {
    if (!open) throw InvalidInput(path.string() + ": ROS bag is closed");
    try {
      bag.write(topic, receiptTime(time), msg);
    } catch (const std::exception& e) {
      throw InvalidInput(path.string() + ": cannot write ROS bag topic " + topic + ": " + e.what());
    }
  }
};

BagWriter::BagWriter(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path.string(), rosbag::bagmode::Write);
    impl_->bag.setCompression(rosbag::compression::LZ4);
  } catch (const std::exception& e) {
    throw InvalidInput(path.string() + ": cannot create ROS bag: " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports errors to explicit callers
  }
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw InvalidInput(impl_->path.string() + ": cannot finish ROS bag: " + e.what());
  }
}

void BagWriter::writeImage(const std::string& topic, Seconds time, const BagImage& image) {
  sensor_msgs::Image m;
  m.header = header(image.stamp, image.frame_id);
  m.height = static_cast<std::uint32_t>(image.height);
  m.width = static_cast<std::uint32_t>(image.width);
  m.encoding = image.encoding;
  m.is_bigendian = image.big_endian ? 1 : 0;
  m.step = static_cast<std::uint32_t>(image.step);
  m.data = image.data;
  impl_->write(topic, time, m);
}

void BagWriter::writeCameraInfo(const std::string& topic, Seconds time,
                                const RealSenseIntrinsics& k, const std::string& frame_id) {
  sensor_msgs::CameraInfo m;
  m.header = header(time, frame_id);
  m.width = static_cast<std::uint32_t>(k.width);
  m.height = static_cast<std::uint32_t>(k.height);
  m.distortion_model = k.model;
  m.D.assign(k.coeffs.begin(), k.coeffs.end());
  m.K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  m.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  m.P = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  impl_->write(topic, time, m);
}

void BagWriter::writeTransform(const std::string& topic, Seconds time, const Pose3& T) {
  geometry_msgs::Transform m;
  const Eigen::Quaterniond q(T.linear());
  m.translation.x = T.translation().x();
  m.translation.y = T.translation().y();
  m.translation.z = T.translation().z();
  m.rotation.w = q.w();
  m.rotation.x = q.x();
  m.rotation.y = q.y();
  m.rotation.z = q.z();
  impl_->write(topic, time, m);
}

void BagWriter::writeFloat32(const std::string& topic, Seconds time, float value) {
  std_msgs::Float32 m;
  m.data = value;
  impl_->write(topic, time, m);
}

void BagWriter::writeString(const std::string& topic, Seconds time, const std::string& value) {
  std_msgs::String m;
  m.data = value;
  impl_->write(topic, time, m);
}

void BagWriter::writePointCloud2(const std::string& topic, Seconds time, const BagPointCloud2& c) {
  sensor_msgs::PointCloud2 m;
  m.header = header(c.stamp, c.frame_id);
  m.height = c.height;
  m.width = c.width;
  for (const BagPointField& f : c.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    m.fields.push_back(pf);
  }
  m.is_bigendian = c.big_endian ? 1 : 0;
  m.point_step = c.point_step;
  m.row_step = c.row_step;
  m.data = c.data;
  m.is_dense = c.dense ? 1 : 0;
  impl_->write(topic, time, m);
}

void BagWriter::writeCloud(const std::string& topic, Seconds time, const ColoredCloud& cloud) {
  BagPointCloud2 m;
  m.stamp = cloud.stamp;
  m.frame_id = cloud.frame;
  const bool organized = cloud.organized();
  m.height = organized ? static_cast<std::uint32_t>(cloud.height) : 1;
  m.width = organized ? static_cast<std::uint32_t>(cloud.width)
                      : static_cast<std::uint32_t>(cloud.size());
  std::uint32_t at = 0;
  for (const char* n : {"x", "y", "z"}) {
    m.fields.push_back({n, at, BagPointField::kFloat32, 1});
    at += 4;
  }
  const std::uint32_t rgb_at = at;
  if (cloud.hasColor()) {
    m.fields.push_back({"rgb", at, BagPointField::kFloat32, 1});
    at += 4;
  }
  const std::uint32_t intensity_at = at;
  if (!cloud.intensities.empty()) {
    m.fields.push_back({"intensity", at, BagPointField::kFloat32, 1});
    at += 4;
  }
  m.point_step = at;
  m.row_step = at * m.width;
  m.data.resize(static_cast<std::size_t>(m.row_step) * m.height);
  bool dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* p = m.data.data() + i * at;
    for (int a = 0; a < 3; ++a) {
      const float v = static_cast<float>(cloud.points[i][a]);
      dense = dense && std::isfinite(v);
      std::memcpy(p + 4 * a, &v, 4);
    }
    if (cloud.hasColor()) {
      const Rgb8& c = cloud.colors[i];
      const std::uint32_t packed = (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b;
      std::memcpy(p + rgb_at, &packed, 4);
    }
    if (!cloud.intensities.empty()) std::memcpy(p + intensity_at, &cloud.intensities[i], 4);
  }
  m.dense = dense;
  writePointCloud2(topic, time, m);
}

}  // namespace travex::perception
