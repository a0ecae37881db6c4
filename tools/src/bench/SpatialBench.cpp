// travex bench spatial: information gain (Eq. 10–11) and entropy representatives (Algorithm 3) on
// a 200 × 250 grid with a realistic known/unknown layout, for the small and the large profile,
// against the naive baseline of one Amanatides–Woo ray per (candidate, target) pair measured in
// the same run.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "travex/core/Parallel.hpp"
#include "travex/core/Random.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/mapping/SpatialGoals.hpp"

namespace travex::tools {
namespace {

volatile float g_sink = 0.0f;  ///< keeps the measured results alive

using mapping::ElevationGrid;
using mapping::SpatialGoalOptions;
using mapping::SpatialGoals;

/// A partly explored world: gentle ground, boxes and walls, observed by a ring sensor from a
/// serpentine path over the lower-left part (true line of sight on the true terrain), with a
/// few random holes; candidates are the footprint-eroded passable known cells connected to the
/// path's start, as planning's valid robot positions would be.
struct Layout {
  ElevationGrid grid;
  Layer candidates;
  double known_fraction = 0.0;
  int candidate_count = 0;
};

Layout makeLayout(double resolution, double sensor_range, double robot_radius, std::uint64_t seed) {
  const GridGeometry g{resolution, Position2::Zero(), 200, 250};
  auto rng = makeRng(seed, "bench-spatial");
  std::vector<float> truth(static_cast<std::size_t>(g.size()));
  for (int i = 0; i < g.size(); ++i) {
    const Position2 p = g.center(g.fromLinear(i));
    truth[static_cast<std::size_t>(i)] =
        static_cast<float>(0.04 * std::sin(0.9 * p.x()) * std::cos(0.6 * p.y()) + 0.01 * p.x());
  }
  auto box = [&](double x0, double y0, double x1, double y1, float height) {
    for (int i = 0; i < g.size(); ++i) {
      const Position2 p = g.center(g.fromLinear(i));
      if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1)
        truth[static_cast<std::size_t>(i)] += height;
    }
  };
  const double sx = g.sizeX(), sy = g.sizeY();
  for (int k = 0; k < 14; ++k) {  // boxes 0.4–1.2 m tall, 3–10 % of the world wide
    const double w = (0.03 + 0.07 * uniform01(rng)) * sx, h = (0.03 + 0.07 * uniform01(rng)) * sy;
    const double x = uniform01(rng) * (sx - w), y = uniform01(rng) * (sy - h);
    box(x, y, x + w, y + h, static_cast<float>(0.4 + 0.8 * uniform01(rng)));
  }
  box(0.45 * sx, 0.10 * sy, 0.46 * sx, 0.45 * sy, 1.2f);  // walls
  box(0.10 * sx, 0.62 * sy, 0.40 * sx, 0.63 * sy, 1.2f);

  // Sensing positions along a serpentine over [0.05, 0.55] × [0.05, 0.55] of the world.
  std::vector<Position2> path;
  const double step = 0.5 * sensor_range;
  bool up = true;
  for (double x = 0.05 * sx; x <= 0.55 * sx; x += step, up = !up)
    for (int k = 0; k * step <= 0.5 * sy; ++k)
      path.emplace_back(x, up ? 0.05 * sy + k * step : 0.55 * sy - k * step);
  const double cam = 0.30;
  std::vector<std::uint8_t> seen(truth.size(), 0);
  const int rc = static_cast<int>(std::ceil(sensor_range / resolution));
  for (const auto& p : path) {
    const CellIndex o = g.cellOf(p);
    if (!g.contains(o)) continue;
    const float zo = truth[static_cast<std::size_t>(g.linear(o))] + static_cast<float>(cam);
    for (int dy = -rc; dy <= rc; ++dy)
      for (int dx = -rc; dx <= rc; ++dx) {
        const CellIndex c(o.x() + dx, o.y() + dy);
        const double dist = std::hypot(dx, dy);
        if (!g.contains(c) || dist * resolution > sensor_range) continue;
        const float zt = truth[static_cast<std::size_t>(g.linear(c))];
        bool visible = true;
        const int n = static_cast<int>(2 * dist);
        for (int s = 1; s < n && visible; ++s) {  // half-cell line-of-sight samples
          const double t = double(s) / n;
          const CellIndex m(static_cast<int>(std::floor(o.x() + 0.5 + t * dx)),
                            static_cast<int>(std::floor(o.y() + 0.5 + t * dy)));
          if ((m == o).all() || (m == c).all()) continue;
          visible = truth[static_cast<std::size_t>(g.linear(m))] <= zo + t * (zt - zo);
        }
        if (visible) seen[static_cast<std::size_t>(g.linear(c))] = 1;
      }
  }
  Layout out{ElevationGrid(g, {}), Layer::Zero(g.width, g.height)};
  int known = 0;
  for (int i = 0; i < g.size(); ++i) {
    if (!seen[static_cast<std::size_t>(i)] || uniform01(rng) < 0.0005) continue;
    const Position2 p = g.center(g.fromLinear(i));
    const double z = truth[static_cast<std::size_t>(i)] + 0.005 * standardNormal(rng);
    (void)out.grid.addPoint({p.x(), p.y(), z}, 1e-4f, nullptr, 0.0);
    ++known;
  }
  out.grid.endCloud();
  out.grid.updatePassability(0.25);
  out.known_fraction = double(known) / g.size();

  // Valid robot positions: the footprint disc overlaps no obstacle and no unknown cell.
  cv::Mat free(g.height, g.width, CV_8U);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      free.at<std::uint8_t>(iy, ix) = out.grid.passability()(ix, iy) == 1.0f ? 255 : 0;
  const int r = static_cast<int>(std::round(robot_radius / resolution));
  cv::Mat valid;
  cv::erode(free, valid,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat labels;
  cv::connectedComponents(valid, labels, 8, CV_32S);
  // The component of the valid cell nearest the path's start.
  int start_label = 0;
  double best = 1e18;
  const CellIndex s0 = g.cellOf(path.front());
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int l = labels.at<int>(iy, ix);
      const double d = std::hypot(ix - s0.x(), iy - s0.y());
      if (l > 0 && d < best) {
        best = d;
        start_label = l;
      }
    }
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (start_label > 0 && labels.at<int>(iy, ix) == start_label) {
        out.candidates(ix, iy) = 1.0f;
        ++out.candidate_count;
      }
  return out;
}

void runProfile(const std::string& name, double resolution, double sensor_range,
                double cluster_radius, double robot_radius, int gain_stride, int naive_stride,
                bool quick, std::vector<BenchResult>& rows) {
  Layout layout = makeLayout(resolution, sensor_range, robot_radius, 11);
  SpatialGoalOptions opt;
  opt.sensor_range = sensor_range;
  opt.cluster_radius = cluster_radius;
  opt.gain_stride = gain_stride;
  SpatialGoals goals(opt);
  std::size_t n_goals = 0;
  const double min_time = quick ? 0.1 : 0.5;
  const double t_identify = measureSeconds(
      "identify " + name,
      [&] { n_goals = goals.identify(layout.grid, layout.candidates, mapping::kNoBounds).size(); },
      min_time);
  const Layer cell_gain = SpatialGoals::computeCellGain(layout.grid, mapping::kNoBounds);
  const double t_cell = measureSeconds(
      "cell gain " + name,
      [&] { g_sink = SpatialGoals::computeCellGain(layout.grid, mapping::kNoBounds).sum(); },
      min_time);
  // Active candidates (within r_sensor of an unknown counting cell) of the fast path.
  int active = 0;
  const Layer& gain = goals.informationGain();
  for (int i = 0; i < gain.size(); ++i) active += gain.data()[i] > 0.0f;
  // The naive baseline on every naive_stride-th candidate, extrapolated to all of them.
  Layer sub = Layer::Zero(layout.candidates.rows(), layout.candidates.cols());
  int picked = 0, seen = 0;
  for (int i = 0; i < sub.size(); ++i)
    if (layout.candidates.data()[i] > 0.5f && (seen++ % naive_stride) == 0) {
      sub.data()[i] = 1.0f;
      ++picked;
    }
  Layer naive;
  const double t_naive_sub = measureSeconds(
      "naive " + name,
      [&] { naive = goals.computeInformationGainNaive(layout.grid, cell_gain, sub); }, 0.01);
  const double t_naive = t_naive_sub * double(layout.candidate_count) / std::max(picked, 1);
  // Agreement of the radial viewshed with the naive rays on the sampled candidates.
  double diff = 0.0, total = 0.0;
  for (int i = 0; i < sub.size(); ++i)
    if (sub.data()[i] > 0.0f) {
      diff += std::abs(gain.data()[i] - naive.data()[i]);
      total += naive.data()[i];
    }
  char note[256];
  std::snprintf(note, sizeof note,
                "d=%.2f m r_sensor=%.1f m gain_stride=%d; known %.0f %%, %d candidates, %d with "
                "gain, %zu goals; vs naive |diff| %.1f %% of the gain",
                resolution, sensor_range, gain_stride, 100.0 * layout.known_fraction,
                layout.candidate_count, active, n_goals, total > 0 ? 100.0 * diff / total : 0.0);
  rows.push_back({"identify (Eq. 10-11 + Alg. 3) " + name, 1e3 * t_identify, "ms",
                  "naive ray per pair (1/" + std::to_string(naive_stride) +
                      " of the candidates, extrapolated)",
                  1e3 * t_naive, note});
  rows.push_back({"cell gain I_cell (Eq. 10) " + name, 1e3 * t_cell, "ms", "", 0.0,
                  "target: identify < 100 ms on one core"});
  // The same identification with a worker on every CPU this process may use (the `threads`
  // parameter at 0) against one.
  const int hw = resolveThreads(0);
  if (hw < 2) return;
  SpatialGoalOptions all_opt = opt;
  all_opt.threads = hw;
  SpatialGoals all(all_opt);
  const double t_all = measureSeconds(
      "identify " + name + " threads",
      [&] {
        g_sink = static_cast<float>(
            all.identify(layout.grid, layout.candidates, mapping::kNoBounds).size());
      },
      min_time);
  const bool same = (all.informationGain() == goals.informationGain()).all();
  rows.push_back(
      {"identify " + name + ", " + std::to_string(hw) + " workers", 1e3 * t_all, "ms", "one worker",
       1e3 * t_identify,
       same ? "the same gain" : "A DIFFERENT GAIN (a bug: it must not depend on threads)"});
}

/// The 1-minute load average: wall-clock figures on a shared machine are only meaningful with it.
std::string loadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return "?";
  char buf[64] = {0};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  if (!ok) return "?";
  std::string s(buf);
  return s.substr(0, s.find(' '));
}

std::vector<BenchResult> runSpatialBench(const BenchContext& ctx) {
  std::vector<BenchResult> rows;
  const std::string load_before = loadAverage();
  // The profiles' Table 3 values and their gain_stride (core/params/Mapping.inc).
  runProfile("small 200x250", 0.05, 2.5, 0.5, 0.25, 1, ctx.quick ? 16 : 4, ctx.quick, rows);
  runProfile("large 200x250", 0.10, 10.0, 2.0, 0.40, 2, ctx.quick ? 256 : 64, ctx.quick, rows);
  runProfile("large 200x250 gain_stride=1", 0.10, 10.0, 2.0, 0.40, 1, ctx.quick ? 256 : 64,
             ctx.quick, rows);
  for (auto& r : rows)
    if (r.case_name.rfind("cell gain", 0) == 0)
      r.note += "; load average " + load_before + " before, " + loadAverage() + " after";
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Spatial, "spatial",
                      "information gain and representatives on 200x250 grids (small, large)",
                      ::travex::tools::runSpatialBench)
