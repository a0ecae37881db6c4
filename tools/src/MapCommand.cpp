// travex map INPUT... : builds the map (colour octree, 2.5D colour-elevation grid, renderings)
// from recorded point clouds, exactly as cli.md's `travex map` section says, plus exports for
// other tools (map.ply, map.pgm + map.yaml, octomap.bt: mapping/MapExport.hpp). Everything is
// read and validated before anything is written; each output file is written atomically.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "Command.hpp"
#include "Common.hpp"
#include "PoseFlag.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Progress.hpp"
#include "travex/mapping/GridIO.hpp"
#include "travex/mapping/MapExport.hpp"
#include "travex/mapping/Mapper.hpp"
#include "travex/mapping/Render.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/CloudInputs.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/NoiseModel.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// OctoMap keys are 16-bit: coordinates must stay within ±32768 voxels of the origin.
constexpr double kOctreeHalfVoxels = 32000.0;

class MapCommand : public Command {
 public:
  std::string name() const override { return "map"; }
  std::string description() const override {
    return "Build the map (colour octree, colour-elevation grid, renderings) from recorded clouds";
  }

  void configure(CLI::App& app) override {
    std::string formats;  // the registered readers (perception/CloudSource.hpp)
    for (const auto& ext : perception::cloudFormats())
      if (ext != ".laz") formats += (formats.empty() ? "" : " ") + ext;
    formats += "; .laz needs LASzip, which Debian 12 lacks: decompress it first";
    app.add_option("INPUT", inputs_, "point clouds: " + formats + " (several are fused)")
        ->required();
    app.add_option("--cell-size", cell_size_, "grid cell size d_nu [m] (parameter cell_size)");
    app.add_option("--pose", pose_,
                   "sensor pose in the map frame T_map_sensor: x,y,z,qw,qx,qy,qz; replaces a "
                   "PCD VIEWPOINT or a scan's own pose");
    addSensorOriginFlag(app, sensor_origin_);
    app.add_option("--max-range", max_range_,
                   "drop points farther than this from the sensor [m]; recordings are not "
                   "range-cropped otherwise");
    app.add_option("--bounds", bounds_, "crop xmin,ymin,xmax,ymax [m] in the (shifted) map frame");
    app.add_option("--max-cells", max_cells_, "refuse grids with more cells (default 2e7)");
    app.add_option("--frames", frames_,
                   "frames of .bag inputs: A:B (A…B−1), A:, :B or A (0-based)");
    app.add_option("--noise-model", noise_model_,
                   "height noise: auto (organized frames: depth camera D435, others: constant "
                   "scan_variance), depth, constant")
        ->check(CLI::IsMember({"auto", "depth", "constant"}));
    opts_.add(app, "out/map", false);
  }

  int run() override {
    const auto t0 = std::chrono::steady_clock::now();
    // 1. Flags, before any file is read.
    Parameters params = opts_.resolve();
    if (cell_size_) {
      if (!(std::isfinite(*cell_size_) && *cell_size_ > 0.0))
        throw InvalidConfig("--cell-size: must be a positive number of metres, got " +
                            formatNumber(*cell_size_));
      params.set("cell_size", *cell_size_, "--cell-size");
    }
    const double res = params.get("cell_size");
    perception::CloudInputs::Options in;
    in.cell_size = res;
    in.progress = opts_.showProgress();
    in.scan_period = 2.0 * params.get("scanning_duration") + 1.0;
    in.filter = perception::FrameFilter::Options::fromParameters(params);
    if (pose_) in.pose = parsePoseFlag(*pose_, "--pose");
    in.sensor_origin = parseSensorOriginFlag(sensor_origin_);
    if (max_range_) {
      if (!(std::isfinite(*max_range_) && *max_range_ > 0.0))
        throw InvalidConfig("--max-range: must be a positive number of metres, got " +
                            formatNumber(*max_range_));
      in.filter.max_range = *max_range_;
    }
    std::optional<Eigen::AlignedBox2d> bounds;
    if (bounds_) {
      const auto b = parseNumberList(*bounds_, 4, "--bounds");
      if (!(b[0] < b[2] && b[1] < b[3]))
        throw InvalidConfig("--bounds: need xmin < xmax and ymin < ymax, got " + *bounds_);
      bounds = Eigen::AlignedBox2d(Eigen::Vector2d(b[0], b[1]), Eigen::Vector2d(b[2], b[3]));
      const double inf = std::numeric_limits<double>::infinity();
      in.filter.bounds =
          Eigen::AlignedBox3d(Eigen::Vector3d(b[0], b[1], -inf), Eigen::Vector3d(b[2], b[3], inf));
    }
    if (!(max_cells_ > 0.0)) throw InvalidConfig("--max-cells: must be positive");
    std::vector<fs::path> paths(inputs_.begin(), inputs_.end());
    if (frames_ && std::none_of(paths.begin(), paths.end(), [](const fs::path& p) {
          return perception::cloudExtension(p) == ".bag";
        }))
      throw InvalidConfig("--frames: selects frames of .bag inputs, and no input is a .bag");
    if (frames_) {  // the .bag reader of this run reads only these frames
      perception::BagReader::Options bag;
      perception::parseBagFrameRange(*frames_, bag, "--frames");
      perception::registerCloudFormat(".bag", [bag](const fs::path& p) {
        return std::unique_ptr<perception::CloudSource>(new perception::BagReader(p, bag));
      });
    }

    // 2. First pass: read and validate every input, bounds, local origin.
    perception::CloudInputs inputs(paths, in);
    const Eigen::Vector3d& local_origin = inputs.localOrigin();
    Eigen::AlignedBox3d mapped = inputs.bounds();
    if (in.filter.bounds) mapped = mapped.intersection(*in.filter.bounds);
    const GridGeometry geometry = gridGeometry(inputs.bounds(), bounds, res, local_origin);
    checkOctreeRange(mapped, res, "inputs reach ", "--bounds", &local_origin);
    // LAS records no sensor position (its reader reports zero, far from georeferenced points):
    // without --sensor-origin and --max-range, rays come from above the data, as an airborne
    // scanner's do, with a note; any other unusable origin is refused with a suggestion.
    std::string origin_source = sensor_origin_ ? "--sensor-origin" : "recorded";
    if (const auto assumed =
            checkOriginRange(inputs, res, allLas(paths) && !sensor_origin_ && !max_range_)) {
      inputs.setSensorOrigin(*assumed);
      origin_source = "assumed: 10 m above the data's centre (LAS records no sensor position)";
      std::cerr << "travex map: note: LAS records no sensor position; rays are cast from "
                << formatNumber(assumed->x(), 12) << "," << formatNumber(assumed->y(), 12) << ","
                << formatNumber(assumed->z(), 12)
                << ", 10 m above the data's centre (--sensor-origin chooses another)\n";
    }

    // The inputs are valid: --out is made (and checked writable) before the long second pass.
    const fs::path out = opts_.outDir();

    // 3. Second pass: filter, noise, integrate.
    const perception::DepthNoiseModel depth_model;
    const perception::ConstantVarianceModel scan_model =
        perception::ConstantVarianceModel::fromParameters(params);
    mapping::Mapper mapper(geometry, params, true);
    const double ray_range = max_range_ ? *max_range_ : -1.0;
    std::size_t used = 0, inserted = 0;
    std::string model_used;
    const perception::RejectCounts filtered = inputs.forEachFrame(
        [&](perception::FilteredFrame& frame, const perception::FrameInfo& info) {
          const bool depth = noise_model_ == "depth" || (noise_model_ == "auto" && info.organized);
          const perception::NoiseModel& model =
              depth ? static_cast<const perception::NoiseModel&>(depth_model) : scan_model;
          const std::string name = depth ? "depth" : "constant";
          if (model_used.empty())
            model_used = name;
          else if (model_used != name)
            model_used = "mixed";
          used += frame.used;
          inserted += frame.cloud.size();
          if (frame.cloud.empty()) return;
          const std::vector<float> variances =
              perception::heightVariances(frame.cloud, frame.cloud.T_frame_sensor, model);
          mapper.integrate(frame.cloud, variances, ray_range, info.global_scan);
        });
    if (used == 0)
      throw InvalidInput(paths.front().string() +
                         ": no point left after the crops (--bounds, --max-range)");
    mapper.finish();

    // 4. Outputs, each atomically; summary.json last.
    perception::RejectCounts rejected = inputs.readerRejected();
    rejected += filtered;
    // An organized depth frame's NaN pixels reach the filters, which count them under `nan`;
    // the reader knows why each is invalid. cli.md's four reasons stay the whole count: no depth
    // is `no_return`, and outside the colour camera's view is a field-of-view crop, `range`
    // (points_outside_color_view, an added key, gives that part).
    const perception::RejectCounts& kept_nan = inputs.readerInvalid();
    const std::size_t moved = kept_nan.no_return + kept_nan.no_color;
    if (moved > rejected.nan)  // both passes read the same frames: a bug, not bad input
      throw Error("map: " + std::to_string(moved) + " invalid pixels delivered as NaN but only " +
                  std::to_string(rejected.nan) + " NaN records filtered");
    rejected.nan -= moved;
    rejected.no_return += kept_nan.no_return;
    rejected.range += kept_nan.no_color;
    // Writing a large map takes seconds per file: progress counts the six outputs.
    Progress writing("writing outputs", 6.0, opts_.showProgress());
    writing.update(0.0);
    mapper.octree()->write(out / "octomap.ot");
    writing.update(1.0);
    mapping::saveGrid(mapper.grid(), out / "grid", local_origin, "map");
    writing.update(2.0);
    // PNGs of at least ~512 px on their long side, one cell up to 8×8 px.
    const int scale = std::clamp(512 / std::max(geometry.width, geometry.height), 1, 8);
    mapping::writeGridPngs(mapper.grid(), out, mapper.obstacleRoughness(), scale);
    writing.update(3.0);
    // Exports for other tools (docs/decisions/formats.md): the grid's cloud as PLY, passability
    // as a ROS map_server map, the octree as an occupancy-only .bt.
    const Eigen::Vector3d origin3(local_origin.x(), local_origin.y(), 0.0);
    const auto ply = mapping::writeGridPly(mapper.grid(), out / "map.ply", origin3);
    writing.update(4.0);
    const auto pgm = mapping::writeMapServerMap(mapper.grid(), out / "map.yaml", origin3);
    writing.update(5.0);
    const auto bt = mapping::writeOccupancyBt(*mapper.octree(), out / "octomap.bt");
    writing.finish();

    const auto& grid = mapper.grid();
    const Layer& elevation = grid.elevation();
    const Layer& passability = grid.passability();
    double zmin = 0.0, zmax = 0.0;
    std::size_t known = 0, passable = 0;
    for (Eigen::Index i = 0; i < elevation.size(); ++i) {
      const float h = elevation.data()[i];
      if (!std::isfinite(h)) continue;
      zmin = known ? std::min<double>(zmin, h) : h;
      zmax = known ? std::max<double>(zmax, h) : h;
      ++known;
      passable += passability.data()[i] == 1.0f;
    }
    json j;
    j["inputs"] = inputs_;
    j["points_in"] = inputs.records();
    j["points_used"] = used;
    j["points_rejected"] = {{"nan", rejected.nan},
                            {"no_return", rejected.no_return},
                            {"range", rejected.range},
                            {"outlier", rejected.outlier}};
    j["local_origin"] = {local_origin.x(), local_origin.y(), 0.0};
    j["resolution"] = res;
    j["cells_known"] = known;
    j["area_known_m2"] = static_cast<double>(known) * res * res;
    j["elevation_min"] = zmin;
    j["elevation_max"] = zmax;
    j["passable_fraction"] = known ? static_cast<double>(passable) / known : 0.0;
    j["octree_nodes"] = mapper.octree()->nodeCount();
    // Additions to cli.md's keys.
    j["points_inserted"] = inserted;
    j["points_outside_color_view"] = kept_nan.no_color;  // of points_rejected.range
    j["scans"] = inputs.scans();
    j["noise_model"] = model_used;
    j["sensor_origin"] = origin_source;
    // The PNG renderings are one pixel block per cell, without a legend (so they overlay the
    // grid exactly); their colour scales are recorded here.
    j["renderings"] = {
        {"elevation.png", {{"colormap", "turbo"}, {"min_m", zmin}, {"max_m", zmax}}},
        {"roughness.png",
         {{"colormap", "viridis"}, {"min_m", 0.0}, {"max_m", mapper.obstacleRoughness()}}},
        {"passability.png", "white passable, black obstacle"},
        {"color.png", "the cell's colour"},
        {"descriptor.png", "the prototype colour of the cell's dominant histogram bin"},
        {"unknown", "a gray checkerboard of single pixels"}};
    j["grid"] = {{"origin", {geometry.origin.x(), geometry.origin.y()}},
                 {"size", {geometry.width, geometry.height}}};
    j["exports"] = {
        {"octomap_ot", {{"file", "octomap.ot"}, {"nodes", mapper.octree()->nodeCount()}}},
        {"octomap_bt",
         {{"file", "octomap.bt"}, {"nodes", bt.nodes}, {"occupied_leaves", bt.occupied_leaves}}},
        {"cloud_ply",
         {{"file", "map.ply"}, {"points", ply.points}, {"uncolored_points", ply.uncolored}}},
        {"map_server",
         {{"yaml", "map.yaml"},
          {"image", "map.pgm"},
          {"size", {pgm.width, pgm.height}},
          {"free", pgm.free},
          {"occupied", pgm.occupied},
          {"unknown", pgm.unknown}}}};
    j["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeSummary(out, j, params);
    std::cout << "travex map: " << known << " cells known (" << j["area_known_m2"].get<double>()
              << " m²) from " << used << " of " << inputs.records() << " points; wrote "
              << out.string() << "\n";
    // Two things a map can be without being wrong, which a user should hear of.
    if (!pose_)
      for (const auto& path : paths)
        if (perception::cloudExtension(path) == ".bag") {
          std::cerr << "travex map: note: " << path.filename().string()
                    << ": points stay in the bag's sensor frame (a RealSense depth frame has z "
                       "forward, not up); give --pose T_map_sensor to map them z-up\n";
          break;
        }
    if (geometry.size() > 0 && known * 20 < static_cast<std::size_t>(geometry.size()))
      std::cerr << "travex map: note: only " << known << " of " << geometry.size()
                << " cells are known: the points cover little of their bounding box or are "
                   "sparser than --cell-size "
                << formatNumber(res)
                << " m (--bounds crops to the part that matters; cells about as wide as the "
                   "points' spacing fill sparse data)\n";
    return 0;
  }

 private:
  /// The grid over the inputs' shifted xy bounds (cropped to --bounds), cell edges at multiples
  /// of the cell size so grid cells and octree voxels coincide.
  GridGeometry gridGeometry(const Eigen::AlignedBox3d& points,
                            const std::optional<Eigen::AlignedBox2d>& crop, double res,
                            const Eigen::Vector3d& local_origin) const {
    Eigen::AlignedBox2d xy(points.min().head<2>(), points.max().head<2>());
    if (crop) {
      xy = xy.intersection(*crop);
      if (xy.isEmpty())
        throw InvalidConfig("--bounds: no input point lies inside " + *bounds_ +
                            " (the inputs span x " + formatNumber(points.min().x()) + "…" +
                            formatNumber(points.max().x()) + ", y " +
                            formatNumber(points.min().y()) + "…" + formatNumber(points.max().y()) +
                            " in the map frame" + shiftNote(local_origin) + ")");
    }
    const LatticeCover cx = coverInterval(xy.min().x(), xy.max().x(), res);
    const LatticeCover cy = coverInterval(xy.min().y(), xy.max().y(), res);
    const double w = cx.count, h = cy.count;
    if (w * h > max_cells_) {
      // The suggestion is a cell size of two significant digits whose lattice really fits: the
      // area's ratio rounded up, then the next such size while the cover's rounding adds cells.
      const auto fits = [&](double s) {
        return static_cast<double>(coverInterval(xy.min().x(), xy.max().x(), s).count) *
                   static_cast<double>(coverInterval(xy.min().y(), xy.max().y(), s).count) <=
               max_cells_;
      };
      const auto step = [](double s) { return std::pow(10.0, std::floor(std::log10(s)) - 1.0); };
      double suggest = res * std::sqrt(w * h / max_cells_);
      suggest = std::ceil(suggest / step(suggest) - 1e-9) * step(suggest);
      for (int i = 0; i < 1000 && !fits(suggest); ++i) suggest += step(suggest);
      throw InvalidConfig("--max-cells: the grid would have " + formatNumber(w) + " x " +
                          formatNumber(h) + " = " + formatNumber(w * h) + " cells (" +
                          formatNumber(w * res) + " m x " + formatNumber(h * res) + " m at " +
                          formatNumber(res) + " m), more than " + formatNumber(max_cells_) +
                          "; use a larger --cell-size (" + formatNumber(suggest, 3) +
                          " m fits) or --bounds");
    }
    GridGeometry g;
    g.resolution = res;
    g.origin = Position2(cx.origin, cy.origin);
    g.width = static_cast<int>(w);
    g.height = static_cast<int>(h);
    return g;
  }

  /// OctoMap addresses ±32768 voxels around the origin; beyond, points would be dropped silently.
  /// ", shifted by local_origin x,y (the first input's centre)" when the map frame is shifted.
  static std::string shiftNote(const Eigen::Vector3d& local_origin) {
    if (local_origin.head<2>().isZero()) return "";
    return ", which is the inputs' frame shifted by local_origin " +
           formatNumber(local_origin.x(), 12) + "," + formatNumber(local_origin.y(), 12) +
           " (the first input's centre)";
  }

  static void checkOctreeRange(const Eigen::AlignedBox3d& b, double res, const std::string& what,
                               const std::string& remedy,
                               const Eigen::Vector3d* local_origin = nullptr) {
    const double extent = std::max(b.min().cwiseAbs().maxCoeff(), b.max().cwiseAbs().maxCoeff());
    if (extent > kOctreeHalfVoxels * res) {
      // Far-apart inputs (a local cloud listed before a georeferenced one): the map origin is
      // the first input's centre, so the distance is the inputs' separation, not a size.
      const std::string origin =
          local_origin ? (local_origin->head<2>().isZero()
                              ? std::string(" (the map origin is the first input's centre, here "
                                            "unshifted: are the inputs in one frame?)")
                              : shiftNote(*local_origin))
                       : std::string();
      throw InvalidConfig("--cell-size: " + what + formatNumber(extent) + " m from the map origin" +
                          origin + ", beyond the octree's ±" +
                          formatNumber(kOctreeHalfVoxels * res) + " m at " + formatNumber(res) +
                          " m cells; use a larger --cell-size or " + remedy);
    }
  }

  static bool allLas(const std::vector<fs::path>& paths) {
    for (const auto& p : paths)
      if (perception::cloudExtension(p) != ".las") return false;
    return !paths.empty();
  }

  /// The ray origins must lie in the octree too. LAS files and some PTX scans record no usable
  /// sensor position (zero, far from georeferenced points). With `assume`, returns an origin 10 m
  /// above the data's centre (unshifted map frame) to use instead; else refuses, suggesting it.
  static std::optional<Position3> checkOriginRange(const perception::CloudInputs& inputs,
                                                   double res, bool assume) {
    const Eigen::AlignedBox3d& b = inputs.originBounds();
    const double extent = std::max(b.min().cwiseAbs().maxCoeff(), b.max().cwiseAbs().maxCoeff());
    if (extent <= kOctreeHalfVoxels * res) return std::nullopt;
    const Eigen::AlignedBox3d data = inputs.unshiftedBounds();
    // Whole metres; "+ 0.0" turns a rounded -0.3 into 0, which the suggestion prints as "0".
    const Eigen::Vector3d above(std::round(data.center().x()) + 0.0,
                                std::round(data.center().y()) + 0.0,
                                std::round(data.max().z() + 10.0) + 0.0);
    if (assume) return Position3(above.x(), above.y(), above.z());
    std::ostringstream s;
    s.precision(12);
    s << "--sensor-origin: the inputs' ray-casting origins lie up to " << extent
      << " m from the map origin, beyond the octree's ±" << kOctreeHalfVoxels * res << " m at "
      << res << " m cells (the file records no usable sensor position?); give one, e.g. "
      << "--sensor-origin " << above.x() << "," << above.y() << "," << above.z();
    throw InvalidConfig(s.str());
  }

  std::vector<std::string> inputs_;
  std::optional<double> cell_size_;
  std::optional<std::string> pose_, sensor_origin_, bounds_, frames_;
  std::optional<double> max_range_;
  double max_cells_ = 2e7;
  std::string noise_model_ = "auto";
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::MapCommand;
TRAVEX_REGISTER_COMMAND(MapCommand)
