// tiny: a 2.5 m × 2 m world for fast tests: gray pavement on the left, green turf on the right
// (fast gait 0.03 of its speed: stuck below v_max / c_max; tall 0.8), the small-profile hexapod
// and a half-resolution pinhole camera (212 × 120 rays, the same field of view), so an exploration
// finishes in a few hundred simulated seconds. tour1: a short loop over both terrains.
//
// usage: gen_tiny OUT_DIR

#include "Painter.hpp"

using namespace travex;
using namespace travex::datasets;

int main(int argc, char** argv) {
  return generatorMain(argc, argv, [] {
    Painter p(0.05, 50, 40, 7);
    const Material gray{0, {128, 128, 124}, 6.0, 8.0, 0.0};
    const Material green{1, {70, 122, 46}, 12.0, 12.0, 0.015};
    p.fillAll(gray);
    p.rect(green, 1.3, -1.0, 3.0, 3.0);

    robot::WorldSpec s;
    s.name = "tiny";
    s.elevation_scale = 0.001;
    s.elevation_offset = 0.0;
    smallHexapod(s, 212, 120);
    s.terrains = {{0, "pavement-gray", {1.00, 1.00}}, {1, "turf-green", {0.03, 0.80}}};
    const GridGeometry& g = p.geometry();
    s.has_start = true;
    s.start = Pose2{snap(g, {0.5, 0.5}), 0.0};
    s.has_bounds = true;
    s.bounds = {0.25, 0.25, 2.25, 1.75};
    s.tours = {{"tour1", {snap(g, {0.5, 0.5}), snap(g, {1.9, 1.0}), snap(g, {0.5, 1.5})}}};
    return p.build(s);
  });
}
