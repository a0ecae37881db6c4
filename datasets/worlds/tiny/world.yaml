# travex world (shared/docs/world-format.md)
name: tiny
resolution: 0.05
origin: [0, 0]
elevation_scale: 0.001
elevation_offset: 0
gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
terrains:
  - {id: 0, name: pavement-gray, speed: {fast: 1, tall: 1}}
  - {id: 1, name: turf-green, speed: {fast: 0.03, tall: 0.8}}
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
    width: 212
    height: 120
    pitch_deg: 25
    depth_noise: {a: 0.000611, b: 0.003587, c: 0.3515}
start: {x: 0.525, y: 0.525, yaw: 0}
bounds: [0.25, 0.25, 2.25, 1.75]
profile: small
tours:
  tour1: [[0.525, 0.525], [1.875, 1.025], [0.525, 1.525]]
