// travex bench mapping: the whole per-frame mapping step (filters + noise + octree + grid +
// descriptors) on a real 640×480 RGB-D frame at 5 cm cells and 2.5 m range, against bare
// octomap::ColorOcTree::insertPointCloud of the same frame in the same run; plus the filter
// stage alone and the hash voxel grid against pcl::VoxelGrid.

#include <benchmark/benchmark.h>
#include <octomap/ColorOcTree.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/mapping/Mapper.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/Filters.hpp"
#include "travex/perception/FrameFilter.hpp"
#include "travex/perception/NoiseModel.hpp"

namespace travex::tools {
namespace {

using perception::ColoredCloud;

constexpr double kCell = 0.05;  // [m] small profile's cell_size
constexpr double kRange = 2.5;  // [m] small profile's sensor_range

/// Optical frame → z-up map frame (x forward, y left, z up), camera 1 m above the origin.
Eigen::Affine3d cameraPose() {
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  return T;
}

/// The 1-minute load average: wall-clock figures on a shared machine need it beside them.
std::string loadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return "?";
  char buf[64] = {0};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  if (!ok) return "?";
  const std::string s(buf);
  return s.substr(0, s.find(' '));
}

std::vector<BenchResult> runMappingBench(const BenchContext& ctx) {
  const std::string load_before = loadAverage();
  const std::string path = ctx.shared_data + "/pcl_rgbd/milk_cartoon_all_small_clorox.pcd";
  const ColoredCloud frame = perception::readCloud(path);
  const Eigen::Affine3d T = cameraPose();
  const double min_time = ctx.quick ? 0.2 : 1.0;
  std::size_t valid = 0;
  for (const auto& p : frame.points) valid += p.allFinite();

  // The travex path: FrameFilter with the parameters `travex map` / the explorer use.
  Parameters params;
  perception::FrameFilter::Options fo = perception::FrameFilter::Options::fromParameters(params);
  fo.max_range = kRange;
  perception::FrameFilter filter(fo);
  const perception::DepthNoiseModel noise;
  perception::FilteredFrame probe = filter.process(frame, T);
  // An explorer-sized grid (200 × 250 cells = 10 × 12.5 m, as bench spatial) around the camera,
  // so passability and descriptors cost what they cost during exploration.
  GridGeometry g;
  g.resolution = kCell;
  g.origin = Position2(-5.0, -6.25);
  g.width = 200;
  g.height = 250;
  const auto step = [&](mapping::Mapper& mapper) {
    perception::FilteredFrame f = filter.process(frame, T);
    const std::vector<float> var =
        perception::heightVariances(f.cloud, f.cloud.T_frame_sensor, noise);
    mapper.integrate(f.cloud, var, kRange);
    mapper.finish();
  };
  const double t_fresh = measureSeconds(
      "mapping step, fresh map",
      [&] {
        mapping::Mapper mapper(g, params, true);
        step(mapper);
      },
      min_time);
  mapping::Mapper steady(g, params, true);
  step(steady);
  const double t_steady = measureSeconds(
      "mapping step, existing map", [&] { step(steady); }, min_time);
  const double t_filter = measureSeconds(
      "filters + noise",
      [&] {
        perception::FilteredFrame f = filter.process(frame, T);
        const auto var = perception::heightVariances(f.cloud, f.cloud.T_frame_sensor, noise);
        benchmark::DoNotOptimize(var.data());
      },
      min_time);

  // Baseline: the frame's valid points straight into a fresh ColorOcTree.
  octomap::Pointcloud pc;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!frame.points[i].allFinite()) continue;
    const Eigen::Vector3d p = T * frame.points[i];
    pc.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  const octomap::point3d origin(0.0f, 0.0f, 1.0f);
  const auto bare = [&](bool discretize) {
    octomap::ColorOcTree tree(kCell);
    tree.insertPointCloud(pc, origin, kRange, false, discretize);
  };
  const double t_bare = measureSeconds(
      "bare insertPointCloud", [&] { bare(false); }, min_time);
  const double t_bare_d = measureSeconds(
      "bare insertPointCloud discretize", [&] { bare(true); }, min_time);

  // Voxel grid: travex's hash grid against pcl::VoxelGrid on the same finite points.
  const ColoredCloud finite =
      perception::removeNonFinite(perception::transformCloud(frame, T, "map"));
  const double leaf = fo.voxel_size;
  const double t_hash = measureSeconds(
      "hash voxel grid",
      [&] { benchmark::DoNotOptimize(perception::voxelDownsample(finite, leaf)); }, min_time);
  const double t_pcl = measureSeconds(
      "pcl::VoxelGrid",
      [&] { benchmark::DoNotOptimize(perception::voxelDownsamplePcl(finite, leaf)); }, min_time);

  const std::string frame_note = "milk_cartoon_all_small_clorox.pcd, 640x480, " +
                                 std::to_string(valid) + " valid points, " +
                                 std::to_string(probe.cloud.size()) + " after the voxel grid";
  std::vector<BenchResult> rows;
  rows.push_back({"mapping step, fresh map (frames/s)", 1.0 / t_fresh, "frames/s",
                  "bare ColorOcTree::insertPointCloud", 1.0 / t_bare,
                  frame_note + "; 200x250 grid; target >= 30 frames/s; load average " +
                      load_before + " before, " + loadAverage() + " after"});
  rows.push_back({"mapping step, existing map (frames/s)", 1.0 / t_steady, "frames/s",
                  "bare ColorOcTree::insertPointCloud", 1.0 / t_bare, ""});
  rows.push_back({"mapping step, existing map (points/s)", valid / t_steady, "points/s",
                  "bare ColorOcTree::insertPointCloud", valid / t_bare, "valid input points"});
  rows.push_back({"mapping step, existing map", 1e3 * t_steady, "ms",
                  "bare insertPointCloud discretize=true", 1e3 * t_bare_d, ""});
  rows.push_back({"filters + noise (FrameFilter, heightVariances)", 1e3 * t_filter, "ms",
                  "bare insertPointCloud", 1e3 * t_bare, "5 cm cells, 2.5 m range, voxel 2.5 cm"});
  rows.push_back({"hash voxel grid (voxelDownsample)", 1e3 * t_hash, "ms", "pcl::VoxelGrid",
                  1e3 * t_pcl, "same finite points, leaf " + std::to_string(leaf) + " m"});
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Mapping, "mapping",
                      "whole mapping step on a 640x480 RGB-D frame vs bare OctoMap insertion",
                      travex::tools::runMappingBench)
