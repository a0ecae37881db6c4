#pragma once
// Open-addressing hash of voxel keys → running sums, shared by voxelDownsample() and
// FrameFilter. Keys are floor(p / leaf) in 32-bit integers; consecutive points of an organized
// frame mostly fall in the voxel of their predecessor, so the last voxel is checked before the
// table. The table is cleared by the slots it used, so a FrameFilter reuses it without a memset.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception::detail {

class VoxelAccumulator {
 public:
  /// Starts a new cloud. @throws InvalidConfig for leaf ≤ 0.
  void reset(double leaf, bool with_color, bool with_intensity);

  /// Adds a finite point; false when its voxel index overflows 32 bits (the caller reports it).
  [[nodiscard]] bool add(const Eigen::Vector3d& p, const Rgb8* color, const float* intensity) {
    const double fx = p.x() * inv_leaf_, fy = p.y() * inv_leaf_, fz = p.z() * inv_leaf_;
    if (!(std::abs(fx) < 2.1e9 && std::abs(fy) < 2.1e9 && std::abs(fz) < 2.1e9)) return false;
    const std::int32_t kx = floorInt(fx), ky = floorInt(fy), kz = floorInt(fz);
    std::uint32_t v;
    if (last_ != kNone && kx == last_x_ && ky == last_y_ && kz == last_z_) {
      v = last_;
    } else {
      v = find(kx, ky, kz);
      last_ = v;
      last_x_ = kx;
      last_y_ = ky;
      last_z_ = kz;
    }
    Voxel& vox = voxels_[v];
    vox.sum += p;
    ++vox.count;
    if (with_color_) {
      vox.r += color->r;
      vox.g += color->g;
      vox.b += color->b;
    }
    if (with_intensity_) vox.intensity += *intensity;
    return true;
  }

  [[nodiscard]] std::size_t size() const { return voxels_.size(); }

  /// Writes the centroids (and mean colours/intensities) to `out` (points, colors, intensities
  /// replaced) and the counts to `counts`; then clears the table for the next cloud.
  void emit(ColoredCloud& out, std::vector<std::uint32_t>& counts);

 private:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  struct Slot {
    std::int32_t x, y, z;
    std::uint32_t voxel;  // kNone = empty
  };
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::uint32_t count = 0;
    std::uint32_t r = 0, g = 0, b = 0;
    double intensity = 0.0;
    std::uint32_t slot = 0;
  };

  /// floor() without the libm call (baseline x86-64 has no SSE4.1 roundsd); |v| < 2^31.
  static std::int32_t floorInt(double v) {
    const auto i = static_cast<std::int32_t>(v);  // truncates toward zero
    return i - (v < static_cast<double>(i));
  }

  static std::uint64_t hash(std::int32_t x, std::int32_t y, std::int32_t z) {
    std::uint64_t h = static_cast<std::uint32_t>(x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint32_t>(y) * 0xC2B2AE3D27D4EB4Full;
    h ^= static_cast<std::uint32_t>(z) * 0x165667B19E3779F9ull;
    return h ^ (h >> 29);
  }

  std::uint32_t find(std::int32_t x, std::int32_t y, std::int32_t z);
  void grow();

  double inv_leaf_ = 1.0;
  bool with_color_ = false, with_intensity_ = false;
  std::vector<Slot> table_;  // size a power of two, load ≤ 1/2
  std::vector<Voxel> voxels_;
  std::uint32_t last_ = kNone;
  std::int32_t last_x_ = 0, last_y_ = 0, last_z_ = 0;
};

}  // namespace travex::perception::detail
