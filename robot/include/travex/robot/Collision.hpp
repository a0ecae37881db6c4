#pragma once
// Collision of the robot's footprint disc with the world's obstacle geometry (FCL; FCL stays
// inside Collision.cpp).

#include <cstddef>
#include <memory>

#include "travex/core/Types.hpp"

namespace travex::robot {

class World;

/// The footprint disc against the obstacle cells and the outside of the images.
///
/// Geometry, matching world-format.md's discrete "valid robot position": the footprint overlaps an
/// obstacle cell when the cell's *centre* lies within the footprint radius. So FCL holds each
/// horizontal run of obstacle cells as a thin box through their centres, and the outside of the
/// images as four boxes whose inner faces pass through the centres of the first cells outside;
/// the footprint is a vertical cylinder. The collision radius is r_robot − min(d²/(2 r_robot),
/// r_robot/2): a straight move between two 8-adjacent valid cell centres dips at most d²/(4 r)
/// closer to an obstacle centre than its end points, so a path of valid cells never collides, while
/// the robot still stops within that tolerance of where the discrete definition puts the contact.
/// Broad phase: FCL's dynamic AABB tree. Thread-compatible (const queries on separate objects).
class FootprintCollision {
 public:
  /// Obstacles from world.passability() and the image border; radius from the world's footprint.
  explicit FootprintCollision(const World& world);
  ~FootprintCollision();
  FootprintCollision(FootprintCollision&&) noexcept;
  FootprintCollision& operator=(FootprintCollision&&) noexcept;

  /// Whether the disc centred at `centre` [m] overlaps obstacle geometry.
  [[nodiscard]] bool collides(const Position2& centre) const;
  /// The largest s ∈ [0, 1] such that the disc moved from `from` towards `to` by s·(to − from)
  /// stays collision-free (1 when the whole move is free). The move is checked in pieces of at
  /// most a quarter cell and the first contact located by bisection to 1/1024 of a piece.
  /// A disc that already collides at `from` may only move to a free `to` (1) or not at all (0).
  [[nodiscard]] double freeFraction(const Position2& from, const Position2& to) const;
  /// [m] the cylinder radius used.
  [[nodiscard]] double radius() const;
  /// Number of FCL boxes (obstacle runs + 4 border boxes).
  [[nodiscard]] std::size_t boxCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace travex::robot
