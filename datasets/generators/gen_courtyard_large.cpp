// courtyard-large: the paper's large simulated environment (Section 5.1.2, Figure 8): 20 m × 25 m
// of rearranged courtyard terrains (gray and red pavement, brown-green turf on the left, green turf
// in the centre and on the right) with obstacles — a two-room building with 1 m walls and doors,
// and 0.5 m boxes, all above obstacle_roughness — d_ν = 0.10 m, the robot five times faster
// (fast 0.25 m/s, tall 0.0625 m/s, turn rates ×5), an omnidirectional `ring` sensor of 10 m range,
// footprint 0.40 m, profile large, and a counter-clockwise test tour from the bottom-left corner.
//
// usage: gen_courtyard_large OUT_DIR

#include "Painter.hpp"

using namespace travex;
using namespace travex::datasets;

int main(int argc, char** argv) {
  return generatorMain(argc, argv, [] {
    Painter p(0.10, 200, 250, 2023);  // 20 m × 25 m
    const Material gray{0, {128, 128, 124}, 6.0, 8.0, 0.0};
    const Material red{1, {156, 74, 62}, 6.0, 8.0, 0.0};
    const Material green{2, {70, 122, 46}, 12.0, 12.0, 0.015};
    const Material brown_green{3, {104, 104, 56}, 14.0, 14.0, 0.015};
    const Material wall{4, {188, 180, 166}, 4.0, 4.0, 1.0};
    const Material box{5, {150, 110, 70}, 5.0, 3.0, 0.5};
    p.fillAll(gray);
    // Outdoor part (y < 15 m).
    p.blob(brown_green, 0.6, 3.0, 5.0, 11.0, 0.8, 0.15);
    p.blob(green, 8.0, 5.5, 12.0, 9.5, 0.6, 0.12);
    p.blob(green, 15.0, 2.5, 19.6, 7.0, 0.6, 0.12);
    p.blob(red, 6.0, 11.5, 14.0, 13.5, 0.3, 0.05);
    p.rect(box, 6.8, 2.7, 7.4, 3.3);
    p.rect(box, 12.8, 3.7, 13.4, 4.3);
    p.rect(box, 16.2, 9.7, 16.8, 10.3);
    p.rect(box, 2.7, 12.7, 3.3, 13.3);
    // Building: x ∈ [2, 18], y ∈ [15, 23]; left room floored with red pavement, right room gray
    // with a green turf mat; doors 2 m wide in the south wall and between the rooms.
    p.rect(red, 2.0, 15.0, 10.0, 23.0);
    p.blob(green, 12.5, 19.5, 16.5, 22.2, 0.4, 0.08);
    p.rect(wall, 2.0, 15.0, 18.0, 15.2);   // south
    p.rect(wall, 2.0, 22.8, 18.0, 23.0);   // north
    p.rect(wall, 2.0, 15.0, 2.2, 23.0);    // west
    p.rect(wall, 17.8, 15.0, 18.0, 23.0);  // east
    p.rect(wall, 9.9, 15.0, 10.1, 23.0);   // between the rooms
    p.rect(gray, 5.0, 14.9, 7.0, 15.3);    // south door, left room
    p.rect(gray, 13.0, 14.9, 15.0, 15.3);  // south door, right room
    p.rect(red, 9.8, 18.0, 10.2, 20.0);    // door between the rooms

    robot::WorldSpec s;
    s.name = "courtyard-large";
    s.elevation_scale = 0.001;
    s.elevation_offset = 0.0;
    s.gaits = {{"fast", 0.25, 0.22, 0.04, 2.5}, {"tall", 0.0625, 0.58, 0.07, 1.0}};
    s.terrains = {{0, "pavement-gray", {1.00, 1.00}},
                  {1, "pavement-red", {1.00, 1.00}},
                  {2, "turf-green", {0.03, 0.80}},
                  {3, "turf-brown-green", {0.03, 0.70}},
                  {4, "wall", {0.0, 0.0}},
                  {5, "box", {0.0, 0.0}}};
    s.speed_noise = 0.05;
    s.robot.footprint_radius = 0.40;
    robot::SensorSpec& ring = s.robot.sensor;
    ring.type = robot::SensorType::Ring;
    ring.range = 10.0;
    ring.rate_hz = 5;
    ring.mount_height = 0.30;
    const GridGeometry& g = p.geometry();
    const Position2 start = snap(g, {1.5, 1.5});
    s.has_start = true;
    s.start = Pose2{start, 0.0};
    s.has_bounds = true;
    s.bounds = {0.5, 0.5, 19.5, 24.5};
    s.profile = "large";
    // Counter-clockwise: east along the south edge, north past the right turf, into the right
    // room, through the inner door to the left room, out of its door and back down the west side.
    s.tours = {{"tour1",
                {start, snap(g, {18.5, 1.5}), snap(g, {18.5, 12.5}), snap(g, {14.0, 17.5}),
                 snap(g, {6.0, 20.5}), snap(g, {6.0, 13.8}), snap(g, {1.5, 13.0}), start}}};
    return p.build(s);
  });
}
