// courtyard-small: the paper's small simulated environment (Section 5.1.1, Figure 6): a 6 m × 5 m
// section of gray pavement with a red pavement area, a thin red painted line and two turf patches
// (green, brown), the hexapod of Table 2 with the RealSense-like pinhole camera of world-format.md.
//
// tour1 (Figure 6's blue points): bottom-left → bottom-right → top-right → top-left → start,
// counter-clockwise. Between the bottom-right and top-right waypoints the green turf covers the
// direct route from the right image edge to x = 3.8 m, so the fast gait is quicker round it on
// pavement (the paper's segment 2: about 240 s for the reactive baseline, 120 s learned); the
// top-left waypoint lies inside the brown turf, which cannot be avoided, so the tall gait is
// needed there (0.2 m of turf on the way in, 0.6 m on the way out). tour2: 20 points drawn with a
// fixed seed among the reachable valid positions.
//
// usage: gen_courtyard_small OUT_DIR

#include "Painter.hpp"

using namespace travex;
using namespace travex::datasets;

int main(int argc, char** argv) {
  return generatorMain(argc, argv, [] {
    Painter p(0.05, 120, 100, 2022);  // 6 m × 5 m, d_ν = 0.05 m
    const Material gray{0, {128, 128, 124}, 6.0, 8.0, 0.0};
    const Material red{1, {156, 74, 62}, 6.0, 8.0, 0.0};
    const Material paint{1, {188, 46, 42}, 5.0, 4.0, 0.0};  // painted line: red, on pavement
    const Material green{2, {70, 122, 46}, 12.0, 12.0, 0.015};
    const Material brown{3, {116, 94, 58}, 12.0, 12.0, 0.015};
    p.fillAll(gray);
    p.blob(red, 1.7, 1.75, 3.1, 3.15, 0.15, 0.02);
    p.line(paint, {0.3, 1.3}, {3.4, 1.3}, 0.1);
    p.blob(green, 3.8, 1.7, 6.4, 3.3, 0.35, 0.05);
    // Top-left waypoint (1.025, 4.225): about 0.2 m inside the turf's east edge (the way in,
    // segment 3) and 0.6 m inside its south edge (the way out, segment 4), as the paper's learned
    // segment times imply (112 s and 142 s; see datasets/README.md).
    p.blob(brown, -0.5, 3.6, 1.25, 5.5, 0.3, 0.03);

    robot::WorldSpec s;
    s.name = "courtyard-small";
    s.elevation_scale = 0.001;
    s.elevation_offset = 0.0;
    smallHexapod(s, 424, 240);
    s.terrains = {{0, "pavement-gray", {1.00, 1.00}},
                  {1, "pavement-red", {1.00, 1.00}},
                  {2, "turf-green", {0.03, 0.80}},
                  {3, "turf-brown", {0.03, 0.70}}};
    const GridGeometry& g = p.geometry();
    const Position2 bl = snap(g, {1.0, 0.8}), br = snap(g, {5.0, 0.8});
    const Position2 tr = snap(g, {5.0, 4.2}), tl = snap(g, {1.0, 4.2});
    s.has_start = true;
    s.start = Pose2{bl, 0.0};
    s.has_bounds = true;
    s.bounds = {0.4, 0.4, 5.6, 4.6};  // the explored area (Figure 6's red box)
    s.tours = {{"tour1", {bl, br, tr, tl, bl}}};
    robot::World w = p.build(s);
    s.tours.push_back({"tour2", randomReachablePoints(w, bl, s.bounds, 20, 0.5, 2022)});
    return p.build(s);
  });
}
