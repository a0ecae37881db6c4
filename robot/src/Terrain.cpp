// The only translation unit that includes Embree.
#include "travex/robot/Terrain.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "travex/robot/World.hpp"

namespace travex::robot {

struct TerrainScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // map-frame position of the local frame
  std::vector<int> prim_cell;                        // triangle → pixel (linear index)

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float maxDistanceOf(const std::vector<float>& max_distance, std::size_t i) {
  return max_distance.size() == 1 ? max_distance[0] : max_distance[i];
}

void fillRay(RTCRay& r, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tfar) {
  r.org_x = o.x();
  r.org_y = o.y();
  r.org_z = o.z();
  r.tnear = 0.0f;
  r.dir_x = d.x();
  r.dir_y = d.y();
  r.dir_z = d.z();
  r.time = 0.0f;
  r.tfar = tfar;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
}

}  // namespace

TerrainScene::TerrainScene(const World& world) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=1,verbose=0");
  if (!impl_->device)
    throw std::runtime_error("Embree: cannot create a device (error " +
                             std::to_string(rtcGetDeviceError(nullptr)) + ")");
  const GridGeometry& g = world.geometry();
  const Layer& z = world.elevation();
  impl_->origin = Eigen::Vector3d(g.origin.x(), g.origin.y(), 0.0);
  const double res = g.resolution;
  const int W = g.width, H = g.height;

  // Count the triangles first: 2 per pixel and 2 per neighbour pair with differing elevation.
  std::size_t quads = static_cast<std::size_t>(W) * H;
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      if (ix + 1 < W && z(ix, iy) != z(ix + 1, iy)) ++quads;
      if (iy + 1 < H && z(ix, iy) != z(ix, iy + 1)) ++quads;
    }
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * quads));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 2 * quads));
  impl_->prim_cell.resize(2 * quads);

  // Corner coordinates come from the integer grid, so shared edges have bitwise-equal vertices
  // (watertight for Embree's robust mode).
  auto X = [&](int ix) { return static_cast<float>(ix * res); };
  auto Y = [&](int iy) { return static_cast<float>(iy * res); };
  std::size_t q = 0;
  auto addQuad = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                     const Eigen::Vector3f& d, int cell) {
    float* p = v + 12 * q;
    for (const Eigen::Vector3f* c3 : {&a, &b, &c, &d}) {
      *p++ = c3->x();
      *p++ = c3->y();
      *p++ = c3->z();
    }
    const unsigned base = static_cast<unsigned>(4 * q);
    unsigned* t = idx + 6 * q;
    t[0] = base;
    t[1] = base + 1;
    t[2] = base + 2;
    t[3] = base;
    t[4] = base + 2;
    t[5] = base + 3;
    impl_->prim_cell[2 * q] = impl_->prim_cell[2 * q + 1] = cell;
    ++q;
  };
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      const float zc = z(ix, iy);
      const int cell = g.linear(ix, iy);
      addQuad({X(ix), Y(iy), zc}, {X(ix + 1), Y(iy), zc}, {X(ix + 1), Y(iy + 1), zc},
              {X(ix), Y(iy + 1), zc}, cell);
      if (ix + 1 < W && zc != z(ix + 1, iy)) {
        const float zn = z(ix + 1, iy);
        const int owner = zc > zn ? cell : g.linear(ix + 1, iy);
        const float lo = std::min(zc, zn), hi = std::max(zc, zn);
        addQuad({X(ix + 1), Y(iy), lo}, {X(ix + 1), Y(iy + 1), lo}, {X(ix + 1), Y(iy + 1), hi},
                {X(ix + 1), Y(iy), hi}, owner);
      }
      if (iy + 1 < H && zc != z(ix, iy + 1)) {
        const float zn = z(ix, iy + 1);
        const int owner = zc > zn ? cell : g.linear(ix, iy + 1);
        const float lo = std::min(zc, zn), hi = std::max(zc, zn);
        addQuad({X(ix), Y(iy + 1), lo}, {X(ix + 1), Y(iy + 1), lo}, {X(ix + 1), Y(iy + 1), hi},
                {X(ix), Y(iy + 1), hi}, owner);
      }
    }
  rtcCommitGeometry(geom);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree: building the terrain scene failed");
}

TerrainScene::~TerrainScene() = default;
TerrainScene::TerrainScene(TerrainScene&&) noexcept = default;
TerrainScene& TerrainScene::operator=(TerrainScene&&) noexcept = default;

std::size_t TerrainScene::triangleCount() const { return impl_->prim_cell.size(); }

void TerrainScene::intersect(const Position3& origin_map,
                             const std::vector<Eigen::Vector3f>& directions,
                             const std::vector<float>& max_distance, std::vector<RayHit>& hits,
                             CastMode mode) const {
  const std::size_t n = directions.size();
  hits.assign(n, RayHit{});
  if (n == 0) return;
  const Eigen::Vector3f o = (origin_map - impl_->origin).cast<float>();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  auto store = [&](std::size_t i, unsigned geom_id, unsigned prim_id, float tfar) {
    if (geom_id == RTC_INVALID_GEOMETRY_ID) return;
    hits[i].distance = tfar;
    hits[i].cell = impl_->prim_cell[prim_id];
  };
  if (mode == CastMode::Single) {
    RTCRayHit rh;
    for (std::size_t i = 0; i < n; ++i) {
      fillRay(rh.ray, o, directions[i], maxDistanceOf(max_distance, i));
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(impl_->scene, &ctx, &rh);
      store(i, rh.hit.geomID, rh.hit.primID, rh.ray.tfar);
    }
  } else if (mode == CastMode::Stream) {
    constexpr std::size_t kChunk = 1024;
    std::vector<RTCRayHit> rays(std::min(n, kChunk));
    for (std::size_t s = 0; s < n; s += kChunk) {
      const std::size_t m = std::min(kChunk, n - s);
      for (std::size_t k = 0; k < m; ++k) {
        fillRay(rays[k].ray, o, directions[s + k], maxDistanceOf(max_distance, s + k));
        rays[k].hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rays[k].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect1M(impl_->scene, &ctx, rays.data(), static_cast<unsigned>(m), sizeof(RTCRayHit));
      for (std::size_t k = 0; k < m; ++k)
        store(s + k, rays[k].hit.geomID, rays[k].hit.primID, rays[k].ray.tfar);
    }
  } else {
    RTCRayHit16 p;
    alignas(64) int valid[16];
    for (std::size_t s = 0; s < n; s += 16) {
      const std::size_t m = std::min<std::size_t>(16, n - s);
      for (std::size_t k = 0; k < 16; ++k) {
        const bool on = k < m;
        valid[k] = on ? -1 : 0;
        const Eigen::Vector3f& d = directions[on ? s + k : s];
        p.ray.org_x[k] = o.x();
        p.ray.org_y[k] = o.y();
        p.ray.org_z[k] = o.z();
        p.ray.tnear[k] = 0.0f;
        p.ray.dir_x[k] = d.x();
        p.ray.dir_y[k] = d.y();
        p.ray.dir_z[k] = d.z();
        p.ray.time[k] = 0.0f;
        p.ray.tfar[k] = on ? maxDistanceOf(max_distance, s + k) : 0.0f;
        p.ray.mask[k] = 0xFFFFFFFFu;
        p.ray.id[k] = 0;
        p.ray.flags[k] = 0;
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->scene, &ctx, &p);
      for (std::size_t k = 0; k < m; ++k)
        store(s + k, p.hit.geomID[k], p.hit.primID[k], p.ray.tfar[k]);
    }
  }
}

void TerrainScene::occluded(const Position3& origin_map,
                            const std::vector<Eigen::Vector3f>& directions,
                            const std::vector<float>& max_distance,
                            std::vector<std::uint8_t>& blocked, CastMode mode) const {
  const std::size_t n = directions.size();
  blocked.assign(n, 0);
  if (n == 0) return;
  const Eigen::Vector3f o = (origin_map - impl_->origin).cast<float>();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if (mode == CastMode::Single) {
    RTCRay r;
    for (std::size_t i = 0; i < n; ++i) {
      fillRay(r, o, directions[i], maxDistanceOf(max_distance, i));
      rtcOccluded1(impl_->scene, &ctx, &r);
      blocked[i] = r.tfar == -kInf ? 1 : 0;  // Embree marks an occluded ray with tfar = -inf
    }
  } else if (mode == CastMode::Stream) {
    constexpr std::size_t kChunk = 1024;
    std::vector<RTCRay> rays(std::min(n, kChunk));
    for (std::size_t s = 0; s < n; s += kChunk) {
      const std::size_t m = std::min(kChunk, n - s);
      for (std::size_t k = 0; k < m; ++k)
        fillRay(rays[k], o, directions[s + k], maxDistanceOf(max_distance, s + k));
      rtcOccluded1M(impl_->scene, &ctx, rays.data(), static_cast<unsigned>(m), sizeof(RTCRay));
      for (std::size_t k = 0; k < m; ++k) blocked[s + k] = rays[k].tfar == -kInf ? 1 : 0;
    }
  } else {
    RTCRay16 p;
    alignas(64) int valid[16];
    for (std::size_t s = 0; s < n; s += 16) {
      const std::size_t m = std::min<std::size_t>(16, n - s);
      for (std::size_t k = 0; k < 16; ++k) {
        const bool on = k < m;
        valid[k] = on ? -1 : 0;
        const Eigen::Vector3f& d = directions[on ? s + k : s];
        p.org_x[k] = o.x();
        p.org_y[k] = o.y();
        p.org_z[k] = o.z();
        p.tnear[k] = 0.0f;
        p.dir_x[k] = d.x();
        p.dir_y[k] = d.y();
        p.dir_z[k] = d.z();
        p.time[k] = 0.0f;
        p.tfar[k] = on ? maxDistanceOf(max_distance, s + k) : 0.0f;
        p.mask[k] = 0xFFFFFFFFu;
        p.id[k] = 0;
        p.flags[k] = 0;
      }
      rtcOccluded16(valid, impl_->scene, &ctx, &p);
      for (std::size_t k = 0; k < m; ++k) blocked[s + k] = p.tfar[k] == -kInf ? 1 : 0;
    }
  }
}

}  // namespace travex::robot
