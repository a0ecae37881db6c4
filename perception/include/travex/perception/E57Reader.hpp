#pragma once
// ASTM E57 (E2807) reader: the XML section through Xerces-C, the binary pages, CRC-32C page
// checksums and CompressedVector bit-packed records decoded here (no E57 library is packaged for
// Debian 12). Decisions: docs/decisions/formats.md.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception {

/// What one `data3D` entry (a scan) of an E57 file holds, read from its XML description.
struct E57ScanInfo {
  std::string name;                       ///< the scan's `name`, may be empty
  std::string guid;                       ///< the scan's `guid`, may be empty
  Pose3 T_file_scan = Pose3::Identity();  ///< `pose`: p_file = R·p_scan + t (identity if absent)
  std::uint64_t record_count = 0;         ///< records in `points`, invalid ones included
  bool spherical = false;                 ///< coordinates are range/azimuth/elevation
  bool has_color = false;                 ///< colorRed, colorGreen and colorBlue are present
  bool has_intensity = false;             ///< intensity is present
  bool has_invalid_state = false;         ///< cartesianInvalidState / sphericalInvalidState
  bool has_grid_index = false;            ///< rowIndex and columnIndex are present
  std::optional<Seconds> acquisition_start;  ///< [s] GPS time of acquisitionStart, if given
  std::vector<std::string> fields;           ///< prototype leaves in bytestream order (qualified)
};

/// A batch of decoded records of one scan in the scan's own frame (the pose is not applied).
/// All non-empty vectors have size() entries.
struct E57Records {
  std::vector<Eigen::Vector3d> xyz;  ///< [m] scan frame; spherical records converted to x, y, z
  /// 0 = valid; else the record's E57 invalid state (1: direction only, 2: no point) or 3 when a
  /// coordinate is NaN/Inf.
  std::vector<std::uint8_t> invalid;
  std::vector<Rgb8> colors;  ///< scaled by colorLimits to 0–255; empty if no colour
  std::vector<std::uint8_t> color_invalid;  ///< isColorInvalid (1 = no colour), empty if absent
  std::vector<float> intensities;           ///< scaled by intensityLimits to [0, 1]; NaN if invalid
  std::vector<std::int64_t> rows;           ///< rowIndex, empty if absent
  std::vector<std::int64_t> columns;        ///< columnIndex, empty if absent

  [[nodiscard]] std::size_t size() const { return xyz.size(); }
  void clear();
};

class E57ScanStream;

/// An open E57 file: header and XML checked at construction, points streamed per scan.
/// Every page that contributes a byte (header, XML, point data) has its CRC-32C verified before
/// the byte is used; pages read by no one (image blobs) are not checked.
/// @throws InvalidInput (one line naming the file) for a missing, truncated, corrupt (bad page
///         checksum, malformed XML or binary section) or unsupported (page size other than 1024,
///         String fields in a point prototype) file.
class E57File {
 public:
  explicit E57File(const std::string& path);
  ~E57File();
  E57File(E57File&&) noexcept;
  E57File& operator=(E57File&&) noexcept;

  [[nodiscard]] const std::string& path() const;
  /// The scans in `data3D` order; empty for a file without `data3D` entries (images only).
  [[nodiscard]] const std::vector<E57ScanInfo>& scans() const;
  /// Number of `images2D` entries (not decoded).
  [[nodiscard]] std::size_t imageCount() const;
  /// Sum of the scans' record counts.
  [[nodiscard]] std::uint64_t recordCount() const;
  /// A sequential decoder of scan `index` (0-based). Several may be open at once.
  [[nodiscard]] E57ScanStream openScan(std::size_t index) const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// Sequential decoder of one scan's CompressedVector: packets are read as needed, so memory is
/// bounded by the batch size, not the scan. Keeps the file open.
class E57ScanStream {
 public:
  ~E57ScanStream();
  E57ScanStream(E57ScanStream&&) noexcept;
  E57ScanStream& operator=(E57ScanStream&&) noexcept;

  /// Decodes up to `max_records` further records into `out` (cleared first).
  /// @return the number decoded; 0 once the scan is exhausted.
  /// @throws InvalidInput if the data is corrupt or ends before the scan's record count.
  std::size_t read(std::size_t max_records, E57Records& out);
  [[nodiscard]] std::uint64_t recordsRemaining() const;
  [[nodiscard]] const E57ScanInfo& info() const;

  struct State;

 private:
  friend class E57File;
  explicit E57ScanStream(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Chunked point source over every scan of an E57 file: each chunk holds points of one scan
/// (scan_index = its data3D index) in the file frame with the scan's pose applied
/// (T_frame_sensor = the pose, sensor_origin = the scan position, frame "file").
/// Invalid-state and NaN/Inf records are dropped and counted in rejected().nan; a point whose
/// colour is invalid (isColorInvalid) comes in a colourless chunk of its own, never with a fake
/// colour. A file without points (no data3D, images only, zero-point scans) yields no chunk.
class E57Reader final : public CloudSource {
 public:
  /// @throws InvalidInput as E57File does.
  explicit E57Reader(const std::string& path);

  /// The next chunk of at most `max_points` valid points, never empty; nullopt at the end.
  /// @throws InvalidInput on corrupt data (bad page checksum, truncated section).
  [[nodiscard]] std::optional<ColoredCloud> next(std::size_t max_points) override;
  [[nodiscard]] std::optional<std::size_t> recordsTotal() const override;
  [[nodiscard]] const E57File& file() const { return file_; }

 private:
  E57File file_;
  std::size_t scan_ = 0;
  std::unique_ptr<E57ScanStream> stream_;
  std::optional<ColoredCloud> pending_;  ///< colourless points split off the last chunk
  E57Records records_;
};

/// openCloud()'s factory for ".e57": an E57Reader. @throws InvalidInput as E57File does.
[[nodiscard]] std::unique_ptr<CloudSource> openE57(const std::filesystem::path& path);

}  // namespace travex::perception
