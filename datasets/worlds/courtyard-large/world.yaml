# travex world (shared/docs/world-format.md)
name: courtyard-large
resolution: 0.1
origin: [0, 0]
elevation_scale: 0.001
elevation_offset: 0
gaits:
  - {name: fast, max_speed: 0.25, cycle: 0.22, step_height: 0.04, turn_rate: 2.5}
  - {name: tall, max_speed: 0.0625, cycle: 0.58, step_height: 0.07, turn_rate: 1}
terrains:
  - {id: 0, name: pavement-gray, speed: {fast: 1, tall: 1}}
  - {id: 1, name: pavement-red, speed: {fast: 1, tall: 1}}
  - {id: 2, name: turf-green, speed: {fast: 0.03, tall: 0.8}}
  - {id: 3, name: turf-brown-green, speed: {fast: 0.03, tall: 0.7}}
  - {id: 4, name: wall, speed: {fast: 0, tall: 0}}
  - {id: 5, name: box, speed: {fast: 0, tall: 0}}
speed_noise: 0.05
robot:
  footprint_radius: 0.4
  sensor:
    type: ring
    range: 10
    rate_hz: 5
    mount_height: 0.3
start: {x: 1.55, y: 1.55, yaw: 0}
bounds: [0.5, 0.5, 19.5, 24.5]
profile: large
tours:
  tour1: [[1.55, 1.55], [18.55, 1.55], [18.55, 12.55], [14.05, 17.55], [6.05, 20.55], [6.05, 13.85], [1.55, 13.05], [1.55, 1.55]]
