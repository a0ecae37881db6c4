#pragma once
// Point-cloud files behind one interface: every format is a CloudSource that streams chunks, and
// openCloud() picks the reader by the file's extension through a small registry. Formats now:
// .pcd and .ply (through PCL), .ptx (Leica ASCII, by hand). A new format (E57, LAS, RealSense
// .bag) adds one factory: either a line in builtinCloudFormats() in src/CloudSource.cpp, or a
// registerCloudFormat() call at run time.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception {

/// Largest coordinate magnitude a file may hold [m]. Real coordinates stay below ~2·10⁷ m (UTM
/// northings, Web Mercator, ECEF); anything beyond 10⁹ m is a corrupt file or a wrong unit.
inline constexpr double kMaxAbsCoordinate = 1e9;

/// A stream of point chunks read from one source (a file, later a recording).
///
/// Each chunk holds the points of one scan only (so one sensor origin and one T_frame_sensor per
/// chunk), in the source's own frame with the source's own pose already applied. An organized
/// frame is delivered in whole image rows and keeps its NaN pixels; records the reader itself
/// drops (PTX "0 0 0" no-return cells) are counted in rejected(). Every record read counts in
/// recordsRead(), dropped or not (summary.json's points_in).
///
/// Sources returned by openCloud() also validate what they deliver: a coordinate beyond
/// ±kMaxAbsCoordinate, a source with no record, or one with no finite point throws InvalidInput
/// naming the file. Memory: one chunk at a time for streaming readers (PTX); the PCL-based readers
/// (PCD, PLY) hold the file's decoded buffer, as PCL loads files whole.
class CloudSource {
 public:
  virtual ~CloudSource();
  /// The next chunk of at most `max_points` points (≥ 1 point), or nullopt at the end.
  /// An organized frame wider than max_points is still delivered one row at a time.
  /// @throws InvalidInput naming the file when the data is truncated or malformed.
  [[nodiscard]] virtual std::optional<ColoredCloud> next(std::size_t max_points) = 0;
  /// Records the reader dropped itself, by reason (no_return for PTX "0 0 0").
  [[nodiscard]] virtual RejectCounts rejected() const { return rejected_; }
  /// Records delivered as NaN so that an organized frame keeps its pixel layout, by the
  /// reason they are invalid (a depth pixel without depth: no_return; outside the colour view:
  /// no_color). The first filter counts them under `nan` again; `travex map` moves them back to
  /// their reason. Empty for every reader but the RealSense one.
  [[nodiscard]] virtual RejectCounts invalidDelivered() const { return {}; }
  /// Records read so far, delivered or dropped.
  [[nodiscard]] virtual std::size_t recordsRead() const { return records_read_; }
  /// Total records of the source when the header says so (for progress), else nullopt.
  [[nodiscard]] virtual std::optional<std::size_t> recordsTotal() const { return std::nullopt; }

 protected:
  RejectCounts rejected_;
  std::size_t records_read_ = 0;
};

/// Opens a source. @throws InvalidInput naming the file when it cannot be read.
using CloudSourceFactory =
    std::function<std::unique_ptr<CloudSource>(const std::filesystem::path& path)>;

/// Registers (or replaces) the reader of an extension, given with its dot and matched without
/// regard to case (".e57"). Not thread-safe: register before reading.
void registerCloudFormat(const std::string& extension, CloudSourceFactory factory);

/// The registered extensions, lower-case with the dot, sorted.
[[nodiscard]] std::vector<std::string> cloudFormats();

/// `path`'s extension, lower-case with the dot (".las"): the key the readers are registered by.
[[nodiscard]] std::string cloudExtension(const std::filesystem::path& path);

/// True when `path`'s extension has a registered reader.
[[nodiscard]] bool isCloudFormat(const std::filesystem::path& path);

/// Opens a point-cloud file by its extension, wrapped in the validation described at CloudSource.
/// @throws InvalidInput naming the file when it is missing, has an unknown extension, or its
///         header is unreadable.
[[nodiscard]] std::unique_ptr<CloudSource> openCloud(const std::filesystem::path& path);

/// Everything a source holds, read at once.
struct CloudFile {
  std::vector<ColoredCloud> scans;  ///< one cloud per scan (chunks of one scan concatenated)
  RejectCounts rejected;            ///< records the reader dropped
  std::size_t records = 0;          ///< records read (points_in)
};

/// Reads a whole file, one cloud per scan. @throws InvalidInput as openCloud() and next() do.
[[nodiscard]] CloudFile readCloudFile(const std::filesystem::path& path);

/// Reads a whole file into one cloud. A multi-scan file's scans are concatenated and the result
/// carries the first scan's sensor_origin and T_frame_sensor (readCloudFile keeps each scan's);
/// an organized single frame stays organized. @throws InvalidInput as openCloud() and next() do.
[[nodiscard]] ColoredCloud readCloud(const std::filesystem::path& path);

}  // namespace travex::perception
