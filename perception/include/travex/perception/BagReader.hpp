#pragma once
// ROS 1 bag reader (rosbag v2 through Debian's rosbag_storage and roslz4): Intel RealSense
// recordings (librealsense's rosbag layout: depth and colour images, camera_info, extrinsics,
// depth units) turned into coloured clouds frame by frame, and sensor_msgs/PointCloud2 topics of
// ordinary bags. No ROS type appears in this header. Decisions: docs/decisions/formats.md.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex::perception {

/// A camera's pinhole intrinsics and lens distortion as sensor_msgs/CameraInfo gives them
/// (librealsense's models: "Brown Conrady", "Modified Brown Conrady", "Inverse Brown Conrady";
/// ROS's "plumb_bob" is Brown–Conrady). Pixel coordinates: (0, 0) is the centre of the top-left
/// pixel, u to the right, v down; optical frame: z forward, x right, y down.
struct RealSenseIntrinsics {
  int width = 0, height = 0;       ///< [px]
  double fx = 0, fy = 0;           ///< [px] focal lengths
  double cx = 0, cy = 0;           ///< [px] principal point
  std::string model;               ///< distortion model name as recorded
  std::array<double, 5> coeffs{};  ///< k1, k2, p1, p2, k3

  /// True when every coefficient is zero (the D435's recorded streams are).
  [[nodiscard]] bool pinhole() const;
  /// The pixel a point in this camera's optical frame projects to, or nullopt behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const;
  /// The point at depth z [m] (along the optical axis) seen at pixel (u, v).
  [[nodiscard]] Eigen::Vector3d deproject(double u, double v, double z) const;
};

/// What the reader found in a bag.
struct BagInfo {
  enum class Kind { RealSense, PointCloud2 };
  Kind kind = Kind::RealSense;
  std::string topic;        ///< the RealSense depth image topic, or the PointCloud2 topic
  std::string color_topic;  ///< the RealSense colour image topic; empty when none
  std::size_t frames = 0;   ///< depth images (RealSense) or messages (PointCloud2) in the bag
  std::size_t color_frames = 0;
  double depth_unit = 0.001;         ///< [m] per depth count (`…/option/Depth Units/value`)
  bool depth_unit_recorded = false;  ///< false: the D400 default 0.001 m is assumed
  RealSenseIntrinsics depth;         ///< depth camera (RealSense)
  RealSenseIntrinsics color;         ///< colour camera (RealSense, when color_topic is set)
  Pose3 T_color_depth = Pose3::Identity();  ///< extrinsics: p_color = T·p_depth
  std::string color_encoding;               ///< e.g. "rgb8"
};

/// Chunked point source over a ROS 1 bag, one frame after the other (scan_index = the frame's
/// index in the bag, stamp = its header stamp [s], sensor_origin = 0, identity T_frame_sensor).
///
/// RealSense bags: each depth image is deprojected with the depth intrinsics and depth unit
/// into the depth camera's optical frame (frame "camera_depth_optical_frame": z forward, x right,
/// y down); colour is aligned to depth by projecting every point into the colour camera through
/// the depth-to-colour extrinsics (nearest pixel) of the colour frame nearest in time (header
/// stamps) within Options::max_color_offset. A frame is delivered organized (width × height, in
/// whole rows), so consumers see a depth camera: pixels without depth (zero) and, when the frame
/// is coloured, points the colour camera does not see are NaN (the filters count them under
/// `nan`; invalidDelivered() gives their reasons, which `travex map` reports). With
/// keep_uncolored and a colour frame, the frame is unorganized instead: coloured points, then the
/// points outside the colour view in colourless chunks, zero-depth pixels dropped and counted in
/// rejected().no_return. Without a colour stream, or no colour frame close enough in time, the
/// frame is colourless.
///
/// PointCloud2 bags: x, y, z (FLOAT32 or FLOAT64), colour from `rgb`/`rgba` (packed 0x00RRGGBB
/// in FLOAT32 or UINT32) or separate UINT8 `r`, `g`, `b`, and `intensity` when present; frame =
/// the message's frame_id; NaN points are delivered (an organized cloud keeps its image layout
/// and arrives in whole rows), as the PCD reader does.
///
/// @throws InvalidInput naming the file for a missing, truncated or corrupt bag, a bag with
///         neither a RealSense depth stream nor a PointCloud2 topic, or unusable messages.
class BagReader final : public CloudSource {
 public:
  struct Options {
    std::size_t first_frame = 0;           ///< 0-based index of the first frame delivered
    std::optional<std::size_t> end_frame;  ///< one past the last frame delivered; none = to the end
    std::string topic;  ///< a PointCloud2 or RealSense depth topic; empty = found automatically
    double max_color_offset = 0.5;  ///< [s] largest |depth stamp − colour stamp| paired
    /// Deliver points outside the colour view (colourless chunks; frames unorganized).
    bool keep_uncolored = false;
  };

  explicit BagReader(const std::filesystem::path& path);
  BagReader(const std::filesystem::path& path, Options options);
  ~BagReader() override;

  [[nodiscard]] std::optional<ColoredCloud> next(std::size_t max_points) override;
  /// Records (pixels or cloud points) of the frames in the range, when known in advance.
  [[nodiscard]] std::optional<std::size_t> recordsTotal() const override;
  [[nodiscard]] const BagInfo& info() const;
  /// Frames delivered so far.
  [[nodiscard]] std::size_t framesRead() const;
  /// RealSense: depth pixels read so far that had no depth (0).
  [[nodiscard]] std::size_t pixelsWithoutDepth() const;
  /// RealSense: points read so far outside the view of their colour frame.
  [[nodiscard]] std::size_t pixelsOutsideColor() const;
  /// The NaN pixels of organized frames: no_return (no depth) and no_color (outside the colour
  /// view), as CloudSource::invalidDelivered() says.
  [[nodiscard]] RejectCounts invalidDelivered() const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Parses a frame range "A:B" (frames A…B−1), "A:" (from A on), ":B" or "A" (frame A only)
/// into `options`. @throws InvalidConfig naming `flag` for anything else or B ≤ A.
void parseBagFrameRange(const std::string& text, BagReader::Options& options,
                        const std::string& flag = "--frames");

/// openCloud()'s factory for ".bag" (all frames, topics found automatically).
[[nodiscard]] std::unique_ptr<CloudSource> openBag(const std::filesystem::path& path);

}  // namespace travex::perception
