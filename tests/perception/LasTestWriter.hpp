#pragma once
// A minimal LAS writer for tests: versions 1.2–1.4, point formats 0–10, optional VLR and extra
// bytes per record, so every layout the reader supports is checked against known values.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace travex::test {

struct LasPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< [m]
  std::uint16_t intensity = 0;
  std::uint16_t r = 0, g = 0, b = 0;
  double gps_time = 0.0;
};

struct LasWriteOptions {
  int version_minor = 2;
  int point_format = 3;
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.01);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::size_t extra_bytes = 0;     ///< appended to every record (LAS "extra bytes")
  std::size_t vlr_bytes = 0;       ///< payload of one VLR between header and points
  bool legacy_count_zero = false;  ///< LAS 1.4: legacy 32-bit count left 0
};

inline std::size_t lasCoreLength(int format) {
  static const std::size_t kLen[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return kLen[format];
}

inline std::vector<unsigned char> writeLas(const std::string& path,
                                           const std::vector<LasPoint>& pts,
                                           const LasWriteOptions& o = {}) {
  const std::size_t header_size = o.version_minor >= 4 ? 375 : o.version_minor == 3 ? 235 : 227;
  const std::size_t vlr = o.vlr_bytes > 0 ? 54 + o.vlr_bytes : 0;
  const std::size_t rec = lasCoreLength(o.point_format) + o.extra_bytes;
  std::vector<unsigned char> f(header_size + vlr + rec * pts.size(), 0);
  auto put = [&](std::size_t at, const auto& v) { std::memcpy(&f[at], &v, sizeof v); };
  std::memcpy(&f[0], "LASF", 4);
  f[24] = 1;
  f[25] = static_cast<unsigned char>(o.version_minor);
  std::memcpy(&f[26], "travex test", 11);
  std::memcpy(&f[58], "LasTestWriter", 13);
  put(94, static_cast<std::uint16_t>(header_size));
  put(96, static_cast<std::uint32_t>(header_size + vlr));
  put(100, static_cast<std::uint32_t>(vlr > 0 ? 1 : 0));
  f[104] = static_cast<unsigned char>(o.point_format);
  put(105, static_cast<std::uint16_t>(rec));
  put(107, static_cast<std::uint32_t>(o.legacy_count_zero ? 0 : pts.size()));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& q : pts) {
    lo = lo.cwiseMin(q.p);
    hi = hi.cwiseMax(q.p);
  }
  for (int a = 0; a < 3; ++a) {
    put(131 + 8 * a, o.scale[a]);
    put(155 + 8 * a, o.offset[a]);
    put(179 + 16 * a, pts.empty() ? 0.0 : hi[a]);
    put(187 + 16 * a, pts.empty() ? 0.0 : lo[a]);
  }
  if (o.version_minor >= 4) put(247, static_cast<std::uint64_t>(pts.size()));
  if (vlr > 0) {
    put(header_size + 18, static_cast<std::uint16_t>(12345));  // record id
    put(header_size + 20, static_cast<std::uint16_t>(o.vlr_bytes));
  }
  const bool new_core = o.point_format >= 6;
  const int gps = o.point_format == 1 || (o.point_format >= 3 && o.point_format <= 5) ? 20
                  : new_core                                                          ? 22
                                                                                      : -1;
  const int rgb = o.point_format == 2                                                  ? 20
                  : o.point_format == 3 || o.point_format == 5                         ? 28
                  : o.point_format == 7 || o.point_format == 8 || o.point_format == 10 ? 30
                                                                                       : -1;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::size_t at = header_size + vlr + i * rec;
    for (int a = 0; a < 3; ++a)
      put(at + 4 * a,
          static_cast<std::int32_t>(std::llround((pts[i].p[a] - o.offset[a]) / o.scale[a])));
    put(at + 12, pts[i].intensity);
    f[at + 14] = 0x11;  // return 1 of 1
    if (gps >= 0) put(at + gps, pts[i].gps_time);
    if (rgb >= 0) {
      put(at + rgb, pts[i].r);
      put(at + rgb + 2, pts[i].g);
      put(at + rgb + 4, pts[i].b);
    }
    if (o.point_format == 8 || o.point_format == 10) put(at + 36, static_cast<std::uint16_t>(999));
    for (std::size_t e = 0; e < o.extra_bytes; ++e)
      f[at + lasCoreLength(o.point_format) + e] = 0xAB;
  }
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  return f;
}

}  // namespace travex::test
