#include "travex/mapping/CloudGrid.hpp"

#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/mapping/Mapper.hpp"
#include "travex/perception/CloudInputs.hpp"
#include "travex/perception/NoiseModel.hpp"

namespace travex::mapping {

namespace fs = std::filesystem;

GriddedClouds gridClouds(const std::vector<fs::path>& paths, const Parameters& params,
                         const CloudGridOptions& options) {
  const double res = options.cell_size;
  if (!(res > 0.0) || !std::isfinite(res))
    throw InvalidConfig("--resolution: the cell size must be a positive number of metres");
  if (options.noise_model != "auto" && options.noise_model != "depth" &&
      options.noise_model != "constant")
    throw InvalidConfig("--noise-model: expected auto, depth or constant, got '" +
                        options.noise_model + "'");
  if (paths.empty()) throw InvalidInput("no input cloud given");
  perception::CloudInputs::Options in;
  in.cell_size = res;
  in.progress = options.progress;
  in.scan_period = 2.0 * params.get("scanning_duration") + 1.0;  // as `travex map`
  in.filter = perception::FrameFilter::Options::fromParameters(params);
  in.filter.max_range = options.max_range;
  // The output frame is reached inside CloudInputs, before the crops, the voxel grid, the
  // outlier removal and the noise model, exactly where `travex map` applies its --pose: so a
  // cloud gridded under T_out_map·T_map_sensor is the map of `travex map --pose` with that pose
  // (docs/decisions/evaluation.md). Moving the finished points afterwards would voxelise them on
  // a rotated lattice and take their height variance along the wrong axis.
  in.pose = options.T_map_sensor;
  in.transform = options.T_out_map;
  // CloudInputs takes the ray origin in the frame its transforms lead to (here the output
  // frame), where `travex map` takes its --sensor-origin: given there, it is not moved by
  // T_out_map.
  in.sensor_origin = options.sensor_origin;
  in.local_origin = options.output_origin;
  if (options.bounds) {  // as `travex map --bounds`: a crop of the points, z open
    const double inf = std::numeric_limits<double>::infinity();
    in.filter.bounds = Eigen::AlignedBox3d(
        Eigen::Vector3d(options.bounds->min().x(), options.bounds->min().y(), -inf),
        Eigen::Vector3d(options.bounds->max().x(), options.bounds->max().y(), inf));
  }
  perception::CloudInputs inputs(paths, in);
  const Eigen::Vector3d& lo_out = inputs.localOrigin();

  // Grid geometry: the inputs' bounds in the (shifted) output frame, cropped, on the lattice.
  const Eigen::AlignedBox3d& b = inputs.bounds();
  Eigen::AlignedBox2d xy(b.min().head<2>(), b.max().head<2>());
  if (options.bounds) {
    const Eigen::AlignedBox2d data = xy;
    xy = xy.intersection(*options.bounds);
    if (xy.isEmpty())
      throw InvalidConfig(
          "--bounds: no input point lies inside " + formatNumber(options.bounds->min().x()) + "," +
          formatNumber(options.bounds->min().y()) + "," + formatNumber(options.bounds->max().x()) +
          "," + formatNumber(options.bounds->max().y()) + " (the inputs span x " +
          formatNumber(data.min().x()) + "…" + formatNumber(data.max().x()) + ", y " +
          formatNumber(data.min().y()) + "…" + formatNumber(data.max().y()) + ")");
  }
  const Position2 lattice = options.lattice_origin ? *options.lattice_origin : Position2::Zero();
  const LatticeCover cx = coverInterval(xy.min().x(), xy.max().x(), res, lattice.x());
  const LatticeCover cy = coverInterval(xy.min().y(), xy.max().y(), res, lattice.y());
  const double w = cx.count, h = cy.count;
  if (w * h > options.max_cells)
    throw InvalidConfig("--max-cells: the grid would have " + formatNumber(w) + " x " +
                        formatNumber(h) + " = " + formatNumber(w * h) + " cells, more than " +
                        formatNumber(options.max_cells) +
                        "; use a larger --resolution or --bounds");
  GridGeometry g;
  g.resolution = res;
  g.origin = Position2(cx.origin, cy.origin);
  g.width = static_cast<int>(w);
  g.height = static_cast<int>(h);

  // Second pass: the same noise models and elevation filter as `travex map`, on the frames as
  // CloudInputs delivers them (already in the output frame, T_frame_sensor = T_out_sensor).
  const perception::DepthNoiseModel depth_model;
  const perception::ConstantVarianceModel scan_model =
      perception::ConstantVarianceModel::fromParameters(params);
  Mapper mapper(g, params, /*with_octree=*/false);
  GriddedClouds out{mapper.grid(), lo_out, inputs.records(), 0, 0, ""};
  const double ray_range = options.max_range > 0.0 ? options.max_range : -1.0;
  inputs.forEachFrame([&](perception::FilteredFrame& frame, const perception::FrameInfo& info) {
    out.points_used += frame.used;
    if (frame.cloud.empty()) return;
    const bool depth =
        options.noise_model == "depth" || (options.noise_model == "auto" && info.organized);
    const perception::NoiseModel& model =
        depth ? static_cast<const perception::NoiseModel&>(depth_model) : scan_model;
    const std::string name = depth ? "depth" : "constant";
    if (out.noise_model.empty())
      out.noise_model = name;
    else if (out.noise_model != name)
      out.noise_model = "mixed";
    const std::vector<float> variances =
        perception::heightVariances(frame.cloud, frame.cloud.T_frame_sensor, model);
    out.points_in_grid += mapper.integrate(frame.cloud, variances, ray_range, info.global_scan);
  });
  if (out.points_in_grid == 0)
    throw InvalidInput(paths.front().string() + ": no point left inside the grid" +
                       (options.bounds ? " (--bounds)" : ""));
  mapper.finish();
  out.grid = mapper.grid();
  return out;
}

}  // namespace travex::mapping
