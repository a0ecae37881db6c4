// The only translation unit that includes Embree.
#include "travex/robot/Terrain.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

namespace {
/// One quad of the merged mesh: a flat rectangle of pixels [x0, x1) × [y0, y1) (Top), or a run
/// of vertical faces on the line between columns x0 and x1 = x0 + 1 spanning rows [y0, y1)
/// (XFace), or between rows y0 and y1 = y0 + 1 spanning columns [x0, x1) (YFace), owned by the
/// higher side (`owner` = that pixel's column resp. row).
struct Quad {
  enum Kind : std::uint8_t { Top, XFace, YFace };
  Kind kind;
  int x0, x1, y0, y1, owner;
};
}  // namespace

struct TerrainScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // map-frame position of the local frame
  double inv_resolution = 1.0;
  int width = 0;
  std::vector<Quad> quads;  // triangle t belongs to quads[t / 2]

  /// The pixel (linear index) owning a hit at local coordinates (hx, hy).
  int cellOf(const Quad& q, double hx, double hy) const {
    auto clampi = [](int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); };
    auto floori = [](double v) {  // std::floor is a libm call without SSE4.1
      const int i = static_cast<int>(v);
      return v < i ? i - 1 : i;
    };
    const int ix = floori(hx * inv_resolution);
    const int iy = floori(hy * inv_resolution);
    switch (q.kind) {
      case Quad::Top:
        return clampi(iy, q.y0, q.y1 - 1) * width + clampi(ix, q.x0, q.x1 - 1);
      case Quad::XFace:
        return clampi(iy, q.y0, q.y1 - 1) * width + q.owner;
      default:
        return q.owner * width + clampi(ix, q.x0, q.x1 - 1);
    }
  }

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

/// Greedy meshing of the flat tops: runs of equal elevation along each row, merged with the
/// identical run (same columns, same elevation) of the next rows into rectangles.
void mergeTops(const Layer& z, std::vector<Quad>& out, std::vector<float>& quad_z) {
  const int W = static_cast<int>(z.rows()), H = static_cast<int>(z.cols());
  struct Open {
    int x0, x1, y0;
    float z;
  };
  std::vector<Open> open, next;
  for (int iy = 0; iy <= H; ++iy) {
    next.clear();
    std::size_t k = 0;  // open runs are sorted by x0
    int ix = 0;
    while (iy < H && ix < W) {
      const float zv = z(ix, iy);
      int e = ix + 1;
      while (e < W && z(e, iy) == zv) ++e;
      while (k < open.size() && open[k].x0 < ix) {  // runs of the previous rows that end here
        out.push_back({Quad::Kind::Top, open[k].x0, open[k].x1, open[k].y0, iy, 0});
        quad_z.push_back(open[k].z);
        ++k;
      }
      if (k < open.size() && open[k].x0 == ix && open[k].x1 == e && open[k].z == zv) {
        next.push_back(open[k]);
        ++k;
      } else {
        next.push_back({ix, e, iy, zv});
      }
      ix = e;
    }
    for (; k < open.size(); ++k) {
      out.push_back({Quad::Kind::Top, open[k].x0, open[k].x1, open[k].y0, iy, 0});
      quad_z.push_back(open[k].z);
    }
    open.swap(next);
  }
}

}  // namespace

TerrainScene::TerrainScene(const World& world) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=1,verbose=0");
  if (!impl_->device)
    throw Error("Embree: cannot create a device (error " +
                std::to_string(rtcGetDeviceError(nullptr)) + ")");
  const GridGeometry& g = world.geometry();
  const Layer& z = world.elevation();
  impl_->origin = Eigen::Vector3d(g.origin.x(), g.origin.y(), 0.0);
  impl_->inv_resolution = 1.0 / g.resolution;
  impl_->width = g.width;
  const double res = g.resolution;
  const int W = g.width, H = g.height;

  // Tops as maximal rectangles; vertical faces as runs with the same (low, high, owner side).
  std::vector<Quad>& quads = impl_->quads;
  std::vector<float> quad_lo, quad_hi;  // per quad: z (tops) or the face's z range
  {
    std::vector<float> tz;
    mergeTops(z, quads, tz);
    quad_lo = tz;
    quad_hi = tz;
  }
  // Faces on the line between columns ix and ix + 1, merged along y; and between rows.
  for (int pass = 0; pass < 2; ++pass) {
    const bool xface = pass == 0;
    const int lines = xface ? W - 1 : H - 1, along = xface ? H : W;
    for (int l = 0; l < lines; ++l) {
      int a = 0;
      while (a < along) {
        auto zab = [&](int t, int side) { return xface ? z(l + side, t) : z(t, l + side); };
        if (zab(a, 0) == zab(a, 1)) {
          ++a;
          continue;
        }
        const float lo = std::min(zab(a, 0), zab(a, 1)), hi = std::max(zab(a, 0), zab(a, 1));
        const int owner_side = zab(a, 0) > zab(a, 1) ? 0 : 1;
        int b = a + 1;
        while (b < along && std::min(zab(b, 0), zab(b, 1)) == lo &&
               std::max(zab(b, 0), zab(b, 1)) == hi &&
               (zab(b, 0) > zab(b, 1) ? 0 : 1) == owner_side)
          ++b;
        if (xface)
          quads.push_back({Quad::Kind::XFace, l, l + 1, a, b, l + owner_side});
        else
          quads.push_back({Quad::Kind::YFace, a, b, l, l + 1, l + owner_side});
        quad_lo.push_back(lo);
        quad_hi.push_back(hi);
        a = b;
      }
    }
  }

  const std::size_t nq = quads.size();
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * nq));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 2 * nq));
  // Corner coordinates come from the integer grid, so coinciding corners are bitwise equal.
  auto X = [&](int ix) { return static_cast<float>(ix * res); };
  auto Y = [&](int iy) { return static_cast<float>(iy * res); };
  for (std::size_t q = 0; q < nq; ++q) {
    const Quad& c = quads[q];
    const float lo = quad_lo[q], hi = quad_hi[q];
    Eigen::Vector3f p[4];
    if (c.kind == Quad::Kind::Top) {
      p[0] = {X(c.x0), Y(c.y0), lo};
      p[1] = {X(c.x1), Y(c.y0), lo};
      p[2] = {X(c.x1), Y(c.y1), lo};
      p[3] = {X(c.x0), Y(c.y1), lo};
    } else if (c.kind == Quad::Kind::XFace) {
      p[0] = {X(c.x1), Y(c.y0), lo};
      p[1] = {X(c.x1), Y(c.y1), lo};
      p[2] = {X(c.x1), Y(c.y1), hi};
      p[3] = {X(c.x1), Y(c.y0), hi};
    } else {
      p[0] = {X(c.x0), Y(c.y1), lo};
      p[1] = {X(c.x1), Y(c.y1), lo};
      p[2] = {X(c.x1), Y(c.y1), hi};
      p[3] = {X(c.x0), Y(c.y1), hi};
    }
    for (int k = 0; k < 4; ++k) {
      v[12 * q + 3 * k + 0] = p[k].x();
      v[12 * q + 3 * k + 1] = p[k].y();
      v[12 * q + 3 * k + 2] = p[k].z();
    }
    const auto base = static_cast<unsigned>(4 * q);
    unsigned* t = idx + 6 * q;
    t[0] = base;
    t[1] = base + 1;
    t[2] = base + 2;
    t[3] = base;
    t[4] = base + 2;
    t[5] = base + 3;
  }
  rtcCommitGeometry(geom);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw Error("Embree: building the terrain scene failed");
}

TerrainScene::~TerrainScene() = default;
TerrainScene::TerrainScene(TerrainScene&&) noexcept = default;
TerrainScene& TerrainScene::operator=(TerrainScene&&) noexcept = default;

std::size_t TerrainScene::triangleCount() const { return 2 * impl_->quads.size(); }

void TerrainScene::intersect(const Position3& origin_map,
                             const std::vector<Eigen::Vector3f>& directions,
                             const std::vector<float>& max_distance, std::vector<RayHit>& hits,
                             CastMode mode) const {
  const std::size_t n = directions.size();
  hits.resize(n);
  if (n == 0) return;
  const Eigen::Vector3f o = (origin_map - impl_->origin).cast<float>();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  auto store = [&](std::size_t i, unsigned geom_id, unsigned prim_id, float tfar) {
    if (geom_id == RTC_INVALID_GEOMETRY_ID) {
      hits[i] = RayHit{};
      return;
    }
    hits[i].distance = tfar;
    const Eigen::Vector3f& d = directions[i];
    hits[i].cell =
        impl_->cellOf(impl_->quads[prim_id / 2], o.x() + static_cast<double>(tfar) * d.x(),
                      o.y() + static_cast<double>(tfar) * d.y());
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
    for (std::size_t k = 0; k < 16; ++k) {  // constant lanes
      p.ray.org_x[k] = o.x();
      p.ray.org_y[k] = o.y();
      p.ray.org_z[k] = o.z();
      p.ray.tnear[k] = 0.0f;
      p.ray.time[k] = 0.0f;
      p.ray.mask[k] = 0xFFFFFFFFu;
      p.ray.id[k] = 0;
      p.ray.flags[k] = 0;
    }
    const bool one_range = max_distance.size() == 1;
    for (std::size_t s = 0; s < n; s += 16) {
      const std::size_t m = std::min<std::size_t>(16, n - s);
      for (std::size_t k = 0; k < 16; ++k) {
        const bool on = k < m;
        valid[k] = on ? -1 : 0;
        const Eigen::Vector3f& d = directions[on ? s + k : s];
        p.ray.dir_x[k] = d.x();
        p.ray.dir_y[k] = d.y();
        p.ray.dir_z[k] = d.z();
        p.ray.tfar[k] = on ? (one_range ? max_distance[0] : max_distance[s + k]) : 0.0f;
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
    for (std::size_t k = 0; k < 16; ++k) {  // constant lanes (Embree only writes tfar)
      p.org_x[k] = o.x();
      p.org_y[k] = o.y();
      p.org_z[k] = o.z();
      p.tnear[k] = 0.0f;
      p.time[k] = 0.0f;
      p.mask[k] = 0xFFFFFFFFu;
      p.id[k] = 0;
      p.flags[k] = 0;
    }
    const bool one_range = max_distance.size() == 1;
    for (std::size_t s = 0; s < n; s += 16) {
      const std::size_t m = std::min<std::size_t>(16, n - s);
      for (std::size_t k = 0; k < 16; ++k) {
        const bool on = k < m;
        valid[k] = on ? -1 : 0;
        const Eigen::Vector3f& d = directions[on ? s + k : s];
        p.dir_x[k] = d.x();
        p.dir_y[k] = d.y();
        p.dir_z[k] = d.z();
        p.tfar[k] = on ? (one_range ? max_distance[0] : max_distance[s + k]) : 0.0f;
      }
      rtcOccluded16(valid, impl_->scene, &ctx, &p);
      for (std::size_t k = 0; k < m; ++k) blocked[s + k] = p.tfar[k] == -kInf ? 1 : 0;
    }
  }
}

}  // namespace travex::robot
