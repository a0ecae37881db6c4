#pragma once
// The recorded clouds of one mapping run (`travex map INPUT...`, and the same rules for
// `world --from` and `evaluate --reference`): every input is read and validated in a first pass
// (bounds, counts, the local origin of cli.md) before anything is mapped or written, then
// streamed again as filtered map-frame frames. Small inputs are kept in memory between the
// passes; beyond a point budget the second pass re-reads the files, so memory stays bounded.

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "travex/perception/CloudSource.hpp"
#include "travex/perception/FrameFilter.hpp"

namespace travex::perception {

/// What a frame handed to CloudInputs::forEachFrame came from.
struct FrameInfo {
  std::size_t input = 0;        ///< index into the inputs
  int scan = 0;                 ///< scan within the input (PTX, E57)
  std::size_t global_scan = 0;  ///< scan counted over all inputs, 0-based
  bool organized = false;       ///< the input is an image-structured depth frame (a camera)
};

class CloudInputs {
 public:
  struct Options {
    /// `--pose`: T_map_sensor, replacing each input's own pose (PCD VIEWPOINT, PTX/E57 scan
    /// pose): points map as T_map_sensor·T_frame_sensor⁻¹·p. None: the inputs' own frames.
    std::optional<Eigen::Affine3d> pose;
    /// A further rigid transform T_out_map of the map frame into an output frame (`evaluate
    /// --transform`), applied with the pose, before the crops, the voxel grid and the outlier
    /// removal: points map as T_out_map·T_map_frame·p, so the output frame is the map frame
    /// for everything below (sensor_origin, filter.bounds, bounds(), the delivered frames).
    /// None: the identity.
    std::optional<Eigen::Affine3d> transform;
    /// `--sensor-origin` [m], unshifted map frame: the ray-casting origin of every frame.
    std::optional<Position3> sensor_origin;
    /// Crops, voxel grid and outlier removal of the second pass. `bounds` is in the shifted map
    /// frame. The first pass applies only the range, depth and field-of-view crops.
    FrameFilter::Options filter;
    double cell_size = 0.05;  ///< [m] the local origin is rounded to it
    /// [m] the local origin to subtract (another map's, to share its frame), unshifted map
    /// frame; none: chosen by cli.md's rule (LocalOrigin.hpp).
    std::optional<Eigen::Vector3d> local_origin;
    /// [s] when no input carries time stamps, scan k is stamped k·scan_period so that separate
    /// scans are separate in time (the elevation filter's same-scan rules); 0 = keep stamps.
    double scan_period = 0.0;
    std::size_t chunk_points = std::size_t{1} << 20;  ///< points per chunk read
    std::size_t cache_points = 20'000'000;  ///< keep up to this many points between the passes
    bool progress = false;                  ///< progress on stderr
  };

  /// First pass: opens and reads every input completely, so a bad file fails here, before
  /// anything is mapped or written.
  /// @throws InvalidInput naming the file (missing, unknown format, corrupt, no valid point).
  CloudInputs(std::vector<std::filesystem::path> paths, Options options);

  [[nodiscard]] const std::vector<std::filesystem::path>& paths() const { return paths_; }
  [[nodiscard]] const Options& options() const { return options_; }
  /// [x, y, 0] subtracted from every map-frame point (zero when no shift was needed).
  [[nodiscard]] const Eigen::Vector3d& localOrigin() const { return local_origin_; }
  /// [m] bounds of the points that survive the first pass's crops, in the shifted map frame.
  [[nodiscard]] const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  /// [m] the same, unshifted.
  [[nodiscard]] Eigen::AlignedBox3d unshiftedBounds() const;
  /// [m] bounds of the ray-casting origins of every scan, in the shifted map frame.
  [[nodiscard]] const Eigen::AlignedBox3d& originBounds() const { return origin_bounds_; }
  /// Sets the ray-casting origin of the second pass (unshifted map frame), as
  /// Options::sensor_origin would have: for inputs whose recorded origin is unusable.
  void setSensorOrigin(const Position3& origin_map) { options_.sensor_origin = origin_map; }
  /// Records read from all inputs (points_in).
  [[nodiscard]] std::size_t records() const { return records_; }
  /// Records the readers dropped themselves (PTX no-return cells, E57 invalid states).
  [[nodiscard]] const RejectCounts& readerRejected() const { return reader_rejected_; }
  /// The readers' records delivered as NaN, by reason (CloudSource::invalidDelivered()), counted
  /// under `nan` by the filters.
  [[nodiscard]] const RejectCounts& readerInvalid() const { return reader_invalid_; }
  /// Scans over all inputs.
  [[nodiscard]] std::size_t scans() const { return scans_; }

  /// Second pass: filters every chunk with options().filter and hands it to `fn` in input order.
  /// FilteredFrame::cloud carries the stamp, the shifted sensor pose and the ray origin.
  /// @return records rejected by the filters (add readerRejected() for the total).
  /// @throws InvalidInput if a re-read file changed in between; InvalidConfig from the filter.
  RejectCounts forEachFrame(
      const std::function<void(FilteredFrame& frame, const FrameInfo& info)>& fn);

 private:
  /// T_map_frame of a chunk: T_out_map·T_map_sensor·T_frame_sensor⁻¹ (identity without --pose
  /// and transform).
  [[nodiscard]] Eigen::Affine3d mapFromFrame(const ColoredCloud& chunk) const;

  std::vector<std::filesystem::path> paths_;
  Options options_;
  Eigen::Vector3d local_origin_ = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d bounds_, origin_bounds_;
  std::size_t records_ = 0, scans_ = 0;
  RejectCounts reader_rejected_;
  RejectCounts reader_invalid_;
  std::vector<bool> organized_;                   ///< per input
  bool stamped_ = false;                          ///< some chunk carries a non-zero stamp
  std::vector<std::vector<ColoredCloud>> cache_;  ///< per input, when within the budget
  bool cached_ = true;
};

}  // namespace travex::perception
