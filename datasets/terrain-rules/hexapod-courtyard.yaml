# Terrain rules for `travex world` (../shared/docs/cli.md, "travex world"): the paper's hexapod
# (Table 2 gaits, the small/real profile) with an Intel RealSense D435-like camera, as in
# datasets/worlds/courtyard-small, and the courtyard's terrains recognised by colour.
#
#   build/tools/travex world --from SCAN... --terrain-rules datasets/terrain-rules/hexapod-courtyard.yaml \
#     --out results/my-world [--pose x,y,z,qw,qx,qy,qz] [--bounds xmin,ymin,xmax,ymax]
#   build/tools/travex explore --world results/my-world --out results/my-explore
#
# The first rule whose `when` holds decides a cell's terrain; a cell matching none gets
# `default`. Speeds are fractions of each gait's max_speed (world-format.md). The turf speeds are
# the paper's courtyard values; `ground` is a guess for whatever the rules do not recognise:
# change it, and the colour boxes, for your own scans.
gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
robot:
  footprint_radius: 0.25
  sensor:
    type: pinhole
    range: 2.5
    rate_hz: 5
    mount_height: 0.3
    hfov_deg: 87
    vfov_deg: 58
    width: 424
    height: 240
    pitch_deg: 25
    depth_noise: {a: 0.000611, b: 0.003587, c: 0.3515}
speed_noise: 0.05
profile: small
terrains:
  # mostly grey in the 9-bin colour descriptor (bin 2, docs/decisions/mapping.md): pavement
  - {id: 0, name: pavement-gray, speed: {fast: 1.0, tall: 1.0}, when: {descriptor_bin: 2, min_share: 0.5}}
  # not grey, in a box around turf greens (artificial or real turf). cli.md's example box,
  # [0, 80, 0]-[120, 255, 120], also takes brown wood such as (93, 83, 74); this one does not,
  # but a box cannot ask for green above red: it still takes brown-grey such as (104, 92, 85)
  # (41 cells of the README's table top). Check the world's preview-traversability.png and
  # narrow the box for your scans.
  - {id: 2, name: turf-green, speed: {fast: 0.03, tall: 0.8}, when: {rgb_min: [0, 90, 0], rgb_max: [110, 255, 90]}}
  # everything else
  - {id: 1, name: ground, speed: {fast: 0.6, tall: 0.9}}
default: 1
