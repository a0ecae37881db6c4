// travex bench sim: the simulator's sensors and clock.
//  - camera frames/s and rays/s with Embree: courtyard-small's pinhole camera (424 × 240 rays) and
//    courtyard-large's ring sensor (one occlusion ray per cell within 10 m), each cast in 16-ray
//    packets (rtcIntersect16 / rtcOccluded16, what the simulator uses) and as one ray stream per
//    frame (rtcIntersect1M), against the same rays cast one at a time (rtcIntersect1) in the
//    same run;
//  - simulated seconds per wall second of the robot walking courtyard-small's tour1 (straight
//    lines between the waypoints, reactive gaits) with the camera running at its 5 Hz, against
//    the same run with single-ray casting; and as further rows the same walk with
//    sim_camera_stride 2 and 4, without sensing, and courtyard-large with its ring sensor.
// Poses: eight poses along tour1 (frames), the start of tour1 (walks, 20 simulated seconds).

#include <memory>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "Datasets.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/RingSensor.hpp"
#include "travex/robot/Simulator.hpp"

namespace travex::tools {
namespace {

using robot::CastMode;
using robot::World;

volatile std::size_t g_sink = 0;  ///< keeps the measured clouds alive

/// A built-in world (datasets/worlds/<name>, wherever findDataset finds it).
std::shared_ptr<const World> loadWorld(const std::string& name) {
  return std::make_shared<const World>(World::load(findDataset("worlds/" + name)));
}

/// Poses spread along the world's first tour, facing along it.
std::vector<Pose2> tourPoses(const World& w, int n) {
  const auto& pts = w.tours().front().points;
  std::vector<Pose2> poses;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / n * static_cast<double>(pts.size() - 1);
    const auto k = static_cast<std::size_t>(s);
    const Position2 a = pts[k], b = pts[std::min(k + 1, pts.size() - 1)];
    const Position2 p = a + (s - static_cast<double>(k)) * (b - a);
    const Position2 d = b - a;
    poses.push_back(Pose2{w.geometry().center(w.geometry().cellOf(p)), std::atan2(d.y(), d.x())});
  }
  return poses;
}

struct FrameFigures {
  double seconds_per_frame = 0;
  double rays_per_frame = 0;
};

FrameFigures measureFrames(const std::shared_ptr<const World>& w,
                           const std::shared_ptr<const robot::TerrainScene>& scene, CastMode mode,
                           double min_time) {
  auto sensor = robot::makeSensor(w, 1, scene);
  sensor->setCastMode(mode);
  const std::vector<Pose2> poses = tourPoses(*w, 8);
  std::size_t i = 0;
  double rays = 0;
  std::size_t frames = 0;
  const double s = measureSeconds(
      "frame",
      [&] {
        const auto cloud = sensor->sense(poses[i++ % poses.size()], 0.0);
        g_sink = g_sink + cloud.size();
        ++frames;
        if (auto* ring = dynamic_cast<robot::RingSensor*>(sensor.get()))
          rays += static_cast<double>(ring->lastRayCount());
        else
          rays += static_cast<double>(sensor->raysPerFrame());
      },
      min_time);
  return FrameFigures{s, rays / static_cast<double>(frames)};
}

/// Wall seconds to simulate `sim_seconds` of the robot walking the first tour with reactive
/// gaits, sensing whenever a frame is due (when `sense`).
double measureWalk(const std::shared_ptr<const World>& w,
                   const std::shared_ptr<const robot::TerrainScene>& scene, CastMode mode,
                   bool sense, double sim_seconds, double min_time, int camera_stride = 1) {
  const Parameters params = [&] {
    Parameters p(w->profile());
    for (const auto& [name, v] : w->impliedParameters()) p.set(name, v);
    return p;
  }();
  const auto& pts = w->tours().front().points;
  std::vector<Position2> path;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    auto seg = robot::straightLinePath(w->geometry(), pts[k], pts[k + 1]);
    path.insert(path.end(), seg.begin() + (k ? 1 : 0), seg.end());
  }
  return measureSeconds(
      "walk",
      [&] {
        robot::SimulatorOptions opt;
        opt.camera_stride = camera_stride;
        robot::Simulator sim(w, 1, opt, Pose2{pts.front(), 0.0}, scene);
        sim.sensor().setCastMode(mode);
        robot::Controller c(sim, robot::Controller::Options::fromParameters(params));
        c.follow(path);
        std::size_t points = 0;
        while (sim.now() < sim_seconds) {
          if (sense && sim.sensorDue()) points += sim.sense().size();
          c.update();
          sim.step();
        }
        g_sink = g_sink + points;
      },
      min_time);
}

std::vector<BenchResult> runSimBench(const BenchContext& ctx) {
  const double t = ctx.quick ? 0.2 : 1.0;
  const auto small = loadWorld("courtyard-small");
  const auto large = loadWorld("courtyard-large");
  const auto small_scene = std::make_shared<const robot::TerrainScene>(*small);
  const auto large_scene = std::make_shared<const robot::TerrainScene>(*large);
  std::vector<BenchResult> rows;

  for (const auto& [name, w, scene] :
       {std::tuple{std::string("pinhole 424x240, courtyard-small"), small, small_scene},
        std::tuple{std::string("ring 10 m, courtyard-large"), large, large_scene}}) {
    const FrameFigures packet = measureFrames(w, scene, CastMode::Packet16, t);
    const FrameFigures stream = measureFrames(w, scene, CastMode::Stream, t);
    const FrameFigures single = measureFrames(w, scene, CastMode::Single, t);
    const std::string rays =
        std::to_string(static_cast<long>(packet.rays_per_frame)) + " rays/frame";
    rows.push_back({name + " frames/s, packets of 16", 1.0 / packet.seconds_per_frame, "frames/s",
                    "rays one at a time", 1.0 / single.seconds_per_frame, rays});
    rows.push_back({name + " rays/s, packets of 16",
                    packet.rays_per_frame / packet.seconds_per_frame / 1e6, "Mrays/s",
                    "rays one at a time", single.rays_per_frame / single.seconds_per_frame / 1e6,
                    ""});
    rows.push_back({name + " frames/s, ray stream (1M)", 1.0 / stream.seconds_per_frame, "frames/s",
                    "rays one at a time", 1.0 / single.seconds_per_frame, ""});
  }

  const double sim_s = ctx.quick ? 5.0 : 20.0;
  const double walk_packet = measureWalk(small, small_scene, CastMode::Packet16, true, sim_s, t);
  const double walk_single = measureWalk(small, small_scene, CastMode::Single, true, sim_s, t);
  const double walk_blind = measureWalk(small, small_scene, CastMode::Packet16, false, sim_s, t);
  rows.push_back({"courtyard-small tour1 walk, camera 5 Hz", sim_s / walk_packet, "sim s/wall s",
                  "camera rays one at a time", sim_s / walk_single, "target >= 500x real time"});
  const double walk_stride2 =
      measureWalk(small, small_scene, CastMode::Packet16, true, sim_s, t, 2);
  const double walk_stride4 =
      measureWalk(small, small_scene, CastMode::Packet16, true, sim_s, t, 4);
  rows.push_back({"courtyard-small tour1 walk, camera 5 Hz, stride 2", sim_s / walk_stride2,
                  "sim s/wall s", "full camera", sim_s / walk_packet,
                  "sim_camera_stride=2: 212x120 rays"});
  rows.push_back({"courtyard-small tour1 walk, camera 5 Hz, stride 4", sim_s / walk_stride4,
                  "sim s/wall s", "full camera", sim_s / walk_packet,
                  "sim_camera_stride=4: 106x60 rays"});
  rows.push_back({"courtyard-small tour1 walk, no sensing", sim_s / walk_blind, "sim s/wall s", "",
                  0.0, "motion, collision and controller only"});
  const double walk_ring = measureWalk(large, large_scene, CastMode::Packet16, true, sim_s, t);
  const double walk_ring_single = measureWalk(large, large_scene, CastMode::Single, true, sim_s, t);
  rows.push_back({"courtyard-large tour1 walk, ring 5 Hz", sim_s / walk_ring, "sim s/wall s",
                  "ring rays one at a time", sim_s / walk_ring_single, ""});
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Sim, "sim",
                      "simulator: camera/ring frames/s and rays/s (Embree packets vs single "
                      "rays), simulated s per wall s walking tour1",
                      ::travex::tools::runSimBench)
