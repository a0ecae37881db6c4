// The only translation unit that includes FCL.
#include "travex/robot/Collision.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "travex/robot/World.hpp"

namespace travex::robot {

struct FootprintCollision::Impl {
  double radius = 0.0;
  double piece = 0.0;  // [m] longest move checked at once
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> boxes;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::shared_ptr<fcl::Cylinderd> disc_shape;
  mutable std::unique_ptr<fcl::CollisionObjectd> disc;

  bool collides(const Position2& c) const {
    disc->setTranslation(fcl::Vector3d(c.x(), c.y(), 0.0));
    disc->computeAABB();
    fcl::DefaultCollisionData<double> data;  // stops at the first contact
    manager.collide(disc.get(), &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }
};

namespace {
constexpr double kThin = 1e-3;   // [m] thickness of a run box (through the cell centres)
constexpr double kHeight = 2.0;  // [m] boxes span z ∈ [−1, 1]; the disc z ∈ [−0.5, 0.5]
constexpr double kBorder = 1e4;  // [m] extent of the outside boxes
}  // namespace

FootprintCollision::FootprintCollision(const World& world) : impl_(std::make_unique<Impl>()) {
  const GridGeometry& g = world.geometry();
  const double r = world.robot().footprint_radius, d = g.resolution;
  impl_->radius = r > 0 ? r - std::min(d * d / (2.0 * r), 0.5 * r) : 1e-4;
  impl_->piece = 0.25 * d;
  auto addBox = [&](double x0, double y0, double x1, double y1) {
    auto shape =
        std::make_shared<fcl::Boxd>(std::max(x1 - x0, kThin), std::max(y1 - y0, kThin), kHeight);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0);
    impl_->boxes.push_back(std::make_unique<fcl::CollisionObjectd>(shape, tf));
  };
  const Layer& pass = world.passability();
  for (int iy = 0; iy < g.height; ++iy) {
    int ix = 0;
    while (ix < g.width) {
      if (pass(ix, iy) >= 0.5f) {
        ++ix;
        continue;
      }
      const int start = ix;
      while (ix < g.width && pass(ix, iy) < 0.5f) ++ix;
      const Position2 a = g.center(start, iy), b = g.center(ix - 1, iy);
      addBox(a.x(), a.y(), b.x(), b.y());
    }
  }
  // Outside the images: inner faces through the centres of the first cells outside.
  const double xl = g.origin.x() - 0.5 * d, xr = g.origin.x() + g.sizeX() + 0.5 * d;
  const double yb = g.origin.y() - 0.5 * d, yt = g.origin.y() + g.sizeY() + 0.5 * d;
  addBox(xl - kBorder, yb - kBorder, xl, yt + kBorder);
  addBox(xr, yb - kBorder, xr + kBorder, yt + kBorder);
  addBox(xl, yb - kBorder, xr, yb);
  addBox(xl, yt, xr, yt + kBorder);
  std::vector<fcl::CollisionObjectd*> objs;
  for (auto& b : impl_->boxes) objs.push_back(b.get());
  impl_->manager.registerObjects(objs);
  impl_->manager.setup();
  impl_->disc_shape = std::make_shared<fcl::Cylinderd>(impl_->radius, 1.0);
  impl_->disc = std::make_unique<fcl::CollisionObjectd>(impl_->disc_shape);
}

FootprintCollision::~FootprintCollision() = default;
FootprintCollision::FootprintCollision(FootprintCollision&&) noexcept = default;
FootprintCollision& FootprintCollision::operator=(FootprintCollision&&) noexcept = default;

double FootprintCollision::radius() const { return impl_->radius; }
std::size_t FootprintCollision::boxCount() const { return impl_->boxes.size(); }

bool FootprintCollision::collides(const Position2& centre) const { return impl_->collides(centre); }

double FootprintCollision::freeFraction(const Position2& from, const Position2& to) const {
  const double len = (to - from).norm();
  if (impl_->collides(from)) return impl_->collides(to) ? 0.0 : 1.0;
  const int pieces = std::max(1, static_cast<int>(std::ceil(len / impl_->piece)));
  for (int k = 1; k <= pieces; ++k) {
    const double s = static_cast<double>(k) / pieces;
    if (!impl_->collides(from + s * (to - from))) continue;
    double lo = static_cast<double>(k - 1) / pieces, hi = s;  // lo free, hi colliding
    for (int it = 0; it < 10; ++it) {
      const double mid = 0.5 * (lo + hi);
      (impl_->collides(from + mid * (to - from)) ? hi : lo) = mid;
    }
    return lo;
  }
  return 1.0;
}

}  // namespace travex::robot
