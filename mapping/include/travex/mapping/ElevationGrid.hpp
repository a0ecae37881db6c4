#pragma once
// The colour-elevation grid map M2.5D (paper Section 4.2): per cell an elevation estimated by a
// one-dimensional Kalman filter (method-notes §1, after Fankhauser et al. 2014), a colour, an
// observation count, roughness and passability (Eqs. 7–9) and the 9-bin colour-histogram terrain
// appearance descriptor ta(ν).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/core/Types.hpp"
#include "travex/mapping/ColorQuantizer.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::mapping {

/// How a cell's colour is formed from the colours of its points.
enum class ColorMode {
  First,  ///< the first colour observed (the paper's real deployment, glossy floors)
  Mean,   ///< running mean of every colour fused into the cell
};

/// Options of the elevation filter (defaults: method-notes §1, core/params/Mapping.inc).
struct ElevationGridOptions {
  double gate = 2.5;                 ///< γ: Mahalanobis gate |z − h| / σ_h [-]
  double min_variance = 9e-6;        ///< [m²] lower clamp of σ_h² after every cloud (0.003²)
  double max_variance = 9e-4;        ///< [m²] upper clamp of σ_h² after every cloud (0.03²)
  double multi_height_noise = 9e-6;  ///< σ_mh² [m²] added when a later scan disagrees
  Seconds scanning_duration = 1.0;   ///< [s] observations closer in time are "the same scan"
  ColorMode color_mode = ColorMode::First;

  /// From elevation_gate, elevation_min_variance, elevation_max_variance, multi_height_noise,
  /// scanning_duration and color_mode. @throws InvalidConfig when min > max variance.
  static ElevationGridOptions fromParameters(const Parameters& p);
};

/// Every stored layer of a grid, by value (for I/O and for rebuilding a grid from a file).
struct ElevationGridLayers {
  Layer elevation, elevation_variance, color_r, color_g, color_b, observations, roughness,
      passability;
  std::array<Layer, kDescriptorBins> descriptors;
  Layer color_count;   ///< colour observations per cell (0 = no colour); may be empty
  Layer unobservable;  ///< 1 = retired unknown cell; may be empty
};

/// Summary figures of a grid (cli.md's `travex map` summary.json keys).
struct ElevationGridStats {
  std::size_t cells_known = 0;     ///< known cells (measured or assumed)
  double area_known_m2 = 0.0;      ///< [m²] cells_known · d²
  double elevation_min = 0.0;      ///< [m] over known cells (0 when none)
  double elevation_max = 0.0;      ///< [m] over known cells (0 when none)
  double passable_fraction = 0.0;  ///< passable / known cells, as of the last updatePassability
};

/// The 2.5D colour-elevation grid over a fixed GridGeometry. Value type (copyable, movable).
///
/// Invariants: a cell is known iff its elevation is finite; unknown cells have NaN elevation,
/// variance, roughness, passability and descriptor. Colour layers are NaN exactly when the cell
/// has no colour observation (a separate count, so pure white is a colour, never "unobserved").
/// Complexity: addPoint O(1); endCloud O(cells touched by the cloud); updatePassability O(cells);
/// updateDescriptors O(cells · rows of the r_hist disc).
class ElevationGrid {
 public:
  ElevationGrid(const GridGeometry& geometry, const ElevationGridOptions& options);

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const ElevationGridOptions& options() const { return options_; }

  /// Fuses one map-frame point (method-notes §1). Non-finite points and points outside the grid
  /// are ignored.
  /// @param p_map  [m] point in the grid's frame
  /// @param height_variance  σ_p² [m²] of the point's height
  /// @param color  the point's colour, nullptr for a colourless point (sets no colour)
  /// @param stamp  [s] acquisition time, for the same-scan rules
  /// @return true when the point fell into the grid.
  [[nodiscard]] bool addPoint(const Eigen::Vector3d& p_map, float height_variance,
                              const Rgb8* color, Seconds stamp);

  /// Fuses a cloud already in the grid's frame (stamp from the cloud), then calls endCloud().
  /// @param height_variances σ_p² [m²] per point (same size as the cloud).
  /// @return the number of points that fell into the grid.
  /// @throws InvalidInput when height_variances does not have one entry per point.
  std::size_t addCloud(const perception::ColoredCloud& cloud_map,
                       const std::vector<float>& height_variances);

  /// Clamps the variance of every cell touched since the last call (method-notes §1: "after every
  /// cloud"): below min_variance → min_variance; above max_variance → max_variance and the cell's
  /// next measurement re-initialises it (elevation_mapping voids such a cell), which is how a
  /// persistent change passes the gate. addCloud calls it; call it after a series of addPoint.
  void endCloud();

  /// Eqs. 7–9: ρ(ν) = max over known 8-neighbours |h(ν) − h(ν')| (0 without known neighbours),
  /// π(ν) = 0 if ρ(ν) > ρ_obstacle else 1; unknown cells get NaN for both.
  /// @param obstacle_roughness ρ_obstacle [m]
  void updatePassability(double obstacle_roughness);

  /// The terrain appearance descriptor ta(ν): for each known cell, the share of each colour
  /// prototype among the coloured known cells whose centres lie within r_hist of its centre.
  /// Cells without any coloured cell in their disc (and unknown cells) stay NaN (undescribed).
  /// @param hist_radius r_hist [m]
  void updateDescriptors(double hist_radius);

  /// Marks an unknown cell known at `elevation` [m] with the largest variance and no colour or
  /// observation (the cells under the robot's footprint, method-notes §9). The first real
  /// measurement of the cell replaces the assumption. Known cells and cells outside are untouched.
  void assumeKnown(const CellIndex& c, float elevation);

  /// Marks a cell as unobservable (a retired spatial goal's unknown cells); it then no longer
  /// counts for information gain. Cells outside the grid are ignored.
  void markUnobservable(const CellIndex& c);

  [[nodiscard]] bool isKnown(int ix, int iy) const {
    return geometry_.contains(ix, iy) && std::isfinite(elevation_(ix, iy));
  }
  [[nodiscard]] bool isKnown(const CellIndex& c) const { return isKnown(c.x(), c.y()); }
  /// Number of known cells (measured or assumed).
  [[nodiscard]] std::size_t knownCount() const { return known_count_; }
  /// True when the cell has at least one colour observation.
  [[nodiscard]] bool hasColor(int ix, int iy) const {
    return color_count_[static_cast<std::size_t>(geometry_.linear(ix, iy))] > 0;
  }

  // Layers (width × height, indexed (ix, iy)).
  [[nodiscard]] const Layer& elevation() const { return elevation_; }         ///< [m]
  [[nodiscard]] const Layer& elevationVariance() const { return variance_; }  ///< [m²]
  [[nodiscard]] const Layer& colorR() const { return color_r_; }  ///< 0..255, NaN = no colour
  [[nodiscard]] const Layer& colorG() const { return color_g_; }  ///< 0..255, NaN = no colour
  [[nodiscard]] const Layer& colorB() const { return color_b_; }  ///< 0..255, NaN = no colour
  [[nodiscard]] const Layer& observations() const { return observations_; }  ///< fused points
  [[nodiscard]] const Layer& roughness() const { return roughness_; }        ///< ρ [m]
  /// π: 1 passable, 0 obstacle, NaN unknown (as of the last updatePassability).
  [[nodiscard]] const Layer& passability() const { return passability_; }
  /// Share of prototype `bin` (0..8) in ta(ν), NaN = undescribed (as of updateDescriptors).
  [[nodiscard]] const Layer& descriptor(int bin) const {
    return descriptors_[static_cast<std::size_t>(bin)];
  }
  /// 1 where markUnobservable was called, else 0.
  [[nodiscard]] const Layer& unobservable() const { return unobservable_; }
  /// Colour observations per cell (as a float layer, for I/O).
  [[nodiscard]] Layer colorCountLayer() const;
  /// The cell's colour prototype bin, or -1 without colour (valid after updateDescriptors).
  [[nodiscard]] int colorBin(int ix, int iy) const;

  /// Known cells, known area, elevation range and passable fraction.
  [[nodiscard]] ElevationGridStats stats() const;

  /// Copies every layer out.
  [[nodiscard]] ElevationGridLayers layers() const;
  /// Rebuilds a grid from stored layers (GridIO). Colour counts default to 1 where a colour is
  /// present, the unobservable layer to 0; scan times are "long ago".
  /// @throws InvalidInput when a layer's size does not match the geometry.
  static ElevationGrid fromLayers(const GridGeometry& geometry, const ElevationGridOptions& options,
                                  const ElevationGridLayers& layers);

 private:
  void touch(std::size_t i);
  void setColor(std::size_t i, const Rgb8& c, bool reset);

  GridGeometry geometry_;
  ElevationGridOptions options_;
  Layer elevation_, variance_, color_r_, color_g_, color_b_, observations_, roughness_,
      passability_, unobservable_;
  std::array<Layer, kDescriptorBins> descriptors_;
  std::vector<double> time_;                ///< [s] time of the last fused measurement per cell
  std::vector<std::uint32_t> color_count_;  ///< colour observations per cell
  std::vector<std::int8_t> bin_;            ///< prototype bin; -1 none; -2 colour changed
  std::vector<std::uint8_t> touched_flag_;  ///< cell touched since the last endCloud
  std::vector<std::int32_t> touched_;       ///< linear indices touched since the last endCloud
  std::vector<std::uint8_t> reinit_;        ///< 1: the next measurement (re)initialises the cell
  std::size_t known_count_ = 0;
};

}  // namespace travex::mapping
