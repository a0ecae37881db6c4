#pragma once
// Ray casting against the world's surface (world-format.md "Surface"): each pixel is a flat square
// at its elevation, joined to its neighbours by vertical faces where their elevations differ. The
// mesh lives in an Embree 3 scene; Embree stays inside Terrain.cpp.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "travex/core/Types.hpp"

namespace travex::robot {

class World;

/// How a batch of rays is handed to Embree: one call per ray (rtcIntersect1 / rtcOccluded1, the
/// benchmark baseline), 16-wide packets (rtcIntersect16 / rtcOccluded16), or one ray stream per
/// batch (rtcIntersect1M / rtcOccluded1M). All three give the same hits.
enum class CastMode { Single, Packet16, Stream };

/// The first surface hit of one ray.
struct RayHit {
  float distance = std::numeric_limits<float>::infinity();  ///< [m] along the unit direction
  int cell = -1;  ///< linear index (iy·width + ix) of the pixel whose surface was hit; -1 = miss
  [[nodiscard]] bool hit() const { return cell >= 0; }
};

/// The world's surface as a triangle mesh in an Embree scene.
///
/// Coordinates are stored relative to the world's origin in single precision (a world is at most
/// a few hundred metres across, so float keeps sub-millimetre precision); the API takes map-frame
/// doubles. A vertical face belongs to (takes the colour of) the higher of its two pixels. Outside
/// the images there is no geometry: rays leaving the world return nothing ("never observed").
/// Thread-safe for concurrent queries after construction. Move-only.
/// Construction: O(cells) triangles (2 per pixel plus 2 per differing neighbour pair) and one BVH
/// build; queries O(log triangles) per ray.
class TerrainScene {
 public:
  /// Builds the mesh of `world` (which must outlive nothing: the mesh is copied into Embree).
  /// @throws travex::Error (an internal failure) when Embree cannot create its device.
  explicit TerrainScene(const World& world);
  ~TerrainScene();
  TerrainScene(TerrainScene&&) noexcept;
  TerrainScene& operator=(TerrainScene&&) noexcept;
  TerrainScene(const TerrainScene&) = delete;
  TerrainScene& operator=(const TerrainScene&) = delete;

  /// First hits of rays from one origin.
  /// @param origin_map [m] ray origin in the map frame
  /// @param directions unit directions (map frame)
  /// @param max_distance [m] per ray, or a single value for all rays when it has one entry
  /// @param hits resized to directions.size(); hits[i].cell = -1 when nothing lies within range
  void intersect(const Position3& origin_map, const std::vector<Eigen::Vector3f>& directions,
                 const std::vector<float>& max_distance, std::vector<RayHit>& hits,
                 CastMode mode = CastMode::Packet16) const;

  /// Whether any surface lies on each segment origin + t·direction, t ∈ (0, max_distance).
  /// @param blocked resized to directions.size(); 1 = something lies between, 0 = free
  void occluded(const Position3& origin_map, const std::vector<Eigen::Vector3f>& directions,
                const std::vector<float>& max_distance, std::vector<std::uint8_t>& blocked,
                CastMode mode = CastMode::Packet16) const;

  [[nodiscard]] std::size_t triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace travex::robot
