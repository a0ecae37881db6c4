#pragma once
// Writes ROS 1 bags (rosbag v2, LZ4 chunks) through Debian's rosbag_storage: sensor_msgs/Image,
// CameraInfo, PointCloud2, geometry_msgs/Transform and std_msgs scalars, with no ROS type in
// this header. Exports clouds for ROS tools, and lets tests build bags with exactly known content
// (a RealSense-layout recording of an analytic scene, PointCloud2 layouts no sample has).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception {

/// A sensor_msgs/Image.
struct BagImage {
  Seconds stamp = 0.0;  ///< [s] header stamp
  std::string frame_id;
  std::string encoding;  ///< "mono16", "16UC1", "rgb8", "bgr8", "rgba8", "bgra8", "mono8"…
  int width = 0, height = 0;
  std::size_t step = 0;  ///< [bytes] per row
  bool big_endian = false;
  std::vector<std::uint8_t> data;
};

/// A sensor_msgs/PointField (datatype codes of sensor_msgs: INT8 = 1 … FLOAT64 = 8).
struct BagPointField {
  enum Type : std::uint8_t {
    kInt8 = 1,
    kUint8,
    kInt16,
    kUint16,
    kInt32,
    kUint32,
    kFloat32,
    kFloat64
  };
  std::string name;
  std::uint32_t offset = 0;  ///< [bytes] in a point
  std::uint8_t datatype = kFloat32;
  std::uint32_t count = 1;
};

/// A sensor_msgs/PointCloud2.
struct BagPointCloud2 {
  Seconds stamp = 0.0;
  std::string frame_id;
  std::uint32_t height = 1, width = 0;
  std::vector<BagPointField> fields;
  bool big_endian = false;
  std::uint32_t point_step = 0;  ///< [bytes]
  std::uint32_t row_step = 0;    ///< [bytes]
  bool dense = false;
  std::vector<std::uint8_t> data;
};

/// Writes one bag; closed (and its index written) by close() or the destructor.
/// @throws InvalidInput naming the file when it cannot be created or written.
class BagWriter {
 public:
  explicit BagWriter(const std::filesystem::path& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// `time` [s] is the bag's receipt time of the message (its ordering key).
  void writeImage(const std::string& topic, Seconds time, const BagImage& image);
  void writeCameraInfo(const std::string& topic, Seconds time, const RealSenseIntrinsics& k,
                       const std::string& frame_id = "");
  /// geometry_msgs/Transform: translation and rotation of T.
  void writeTransform(const std::string& topic, Seconds time, const Pose3& T);
  void writeFloat32(const std::string& topic, Seconds time, float value);
  void writeString(const std::string& topic, Seconds time, const std::string& value);
  void writePointCloud2(const std::string& topic, Seconds time, const BagPointCloud2& cloud);
  /// A cloud as PointCloud2: FLOAT32 x, y, z, then packed FLOAT32 `rgb` when coloured and
  /// `intensity` when present; organized when the cloud is.
  void writeCloud(const std::string& topic, Seconds time, const ColoredCloud& cloud);
  void close();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace travex::perception
