# travex world (shared/docs/world-format.md)
name: courtyard-small
resolution: 0.05
origin: [0, 0]
elevation_scale: 0.001
elevation_offset: 0
gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
terrains:
  - {id: 0, name: pavement-gray, speed: {fast: 1, tall: 1}}
  - {id: 1, name: pavement-red, speed: {fast: 1, tall: 1}}
  - {id: 2, name: turf-green, speed: {fast: 0.03, tall: 0.8}}
  - {id: 3, name: turf-brown, speed: {fast: 0.03, tall: 0.7}}
speed_noise: 0.05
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
start: {x: 1.025, y: 0.825, yaw: 0}
bounds: [0.4, 0.4, 5.6, 4.6]
profile: small
tours:
  tour1: [[1.025, 0.825], [5.025, 0.825], [5.025, 4.225], [1.025, 4.225], [1.025, 0.825]]
  tour2: [[5.275, 2.475], [4.725, 1.875], [4.625, 3.275], [2.475, 1.425], [3.325, 4.275], [1.175, 1.525], [0.425, 3.975], [1.675, 1.625], [4.375, 4.425], [3.775, 1.775], [1.825, 3.075], [2.775, 0.575], [0.475, 1.075], [4.175, 2.175], [1.625, 0.525], [0.575, 1.825], [3.725, 3.925], [4.975, 0.525], [1.125, 4.575], [0.925, 2.475]]
