#pragma once
// ASPRS LAS 1.0–1.4 reader (point formats 0–10), streamed in chunks. LAZ (LASzip-compressed LAS)
// is refused: LASzip is not packaged for Debian 12. Decisions: docs/decisions/formats.md.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "travex/perception/CloudSource.hpp"

namespace travex::perception {

/// The public header block of a LAS file, with the values a reader and a map need.
struct LasHeader {
  int version_major = 1;
  int version_minor = 2;
  int point_format = 0;            ///< 0–10 (LASzip's compression bits removed)
  bool compressed = false;         ///< the point format id had LASzip's bit 7 or 6 set
  std::size_t header_size = 0;     ///< [bytes]
  std::uint64_t point_offset = 0;  ///< [bytes] offset to the point records
  std::size_t record_length = 0;   ///< [bytes] per point record, extra bytes included
  std::uint64_t point_count = 0;   ///< number of point records (64-bit count in LAS 1.4)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();   ///< x = X·scale + offset
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d min = Eigen::Vector3d::Zero();     ///< [m] header bounds (as the writer says)
  Eigen::Vector3d max = Eigen::Vector3d::Zero();     ///< [m]
  std::string system_identifier;
  std::string generating_software;

  [[nodiscard]] bool hasColor() const;    ///< formats 2, 3, 5, 7, 8, 10
  [[nodiscard]] bool hasGpsTime() const;  ///< formats 1, 3, 4–10
};

/// Reads and checks a LAS header: the grid of `travex map` can be sized from its bounds without
/// a pass over the points. @throws InvalidInput naming the file when it is missing, not LAS,
/// LAZ-compressed (with the LASzip message), of an unsupported point format, or truncated.
[[nodiscard]] LasHeader readLasHeader(const std::filesystem::path& path);

/// How 16-bit LAS colour fields hold colour. The specification says 16 bits, but many writers
/// store 8-bit values (0–255) in them.
enum class LasColorDepth {
  Auto,    ///< 8-bit when no probed value exceeds 255, else 16-bit
  Bits8,   ///< values are 0–255 (larger ones are clamped and counted)
  Bits16,  ///< values are 0–65535, scaled by 255/65535
};

/// Streaming LAS point source: one record buffer of at most `max_points` records in memory,
/// whatever the file size. Points in double precision (X·scale + offset), frame "file",
/// identity T_frame_sensor and a zero sensor_origin (LAS records no sensor position: `travex
/// map --sensor-origin` sets one). Intensity scaled to [0, 1] (value / 65535, the specification's
/// 16-bit normalisation); colour to 8 bits as colorDepth() says.
class LasReader final : public CloudSource {
 public:
  struct Options {
    LasColorDepth color_depth = LasColorDepth::Auto;
    /// Auto reads the colour of at most this many records before streaming: all of them when
    /// the file has no more, else evenly spaced blocks through the file.
    std::size_t color_probe_records = std::size_t{1} << 20;
  };

  /// @throws InvalidInput as readLasHeader() does.
  explicit LasReader(const std::filesystem::path& path);
  LasReader(const std::filesystem::path& path, Options options);
  ~LasReader() override;

  [[nodiscard]] std::optional<ColoredCloud> next(std::size_t max_points) override;
  [[nodiscard]] std::optional<std::size_t> recordsTotal() const override;
  [[nodiscard]] const LasHeader& header() const { return header_; }
  /// The colour depth in use: detected (Auto) or as given; Bits8 for a colourless file.
  [[nodiscard]] LasColorDepth colorDepth() const { return depth_; }
  /// Colour values above 255 met after 8-bit detection, clamped to 255 (0 when detection saw
  /// every record).
  [[nodiscard]] std::size_t colorClamped() const { return clamped_; }

 private:
  void readRecords(std::uint64_t first, std::size_t count);
  std::filesystem::path path_;
  LasHeader header_;
  Options options_;
  LasColorDepth depth_ = LasColorDepth::Bits8;
  std::size_t clamped_ = 0;
  std::FILE* file_ = nullptr;
  std::vector<unsigned char> buffer_;
};

/// openCloud()'s factory for ".las". @throws InvalidInput as readLasHeader() does.
[[nodiscard]] std::unique_ptr<CloudSource> openLas(const std::filesystem::path& path);

/// openCloud()'s factory for ".laz": always throws InvalidInput saying that LAZ needs LASzip,
/// which Debian 12 does not package, and how to convert the file to LAS.
[[nodiscard]] std::unique_ptr<CloudSource> openLaz(const std::filesystem::path& path);

}  // namespace travex::perception
