// clang-format off: one row per parameter, kept on one line so the table reads as a table.
// Robot parameters beyond Table 3. TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning)
TRAVEX_PARAM(localization_noise, "sigma_loc", "m", 0.0, 0.0, 0.0, 0.0, 100.0, false, "simulator: std of the localisation position estimate per axis and step (0 = ground truth)")
TRAVEX_PARAM(localization_yaw_noise, "sigma_yaw", "rad", 0.0, 0.0, 0.0, 0.0, 3.2, false, "simulator: std of the localisation yaw estimate per step (0 = ground truth)")
TRAVEX_PARAM(gait_footprint_radius, "", "m", 0, 0, -1, -1, 100.0, false, "footprint radius of the gait choice (Algorithm 4 line 6); 0 = the cell under the robot's centre, whose terrain sets the simulated speed; -1 = r_robot as in the paper (the real profile's default)")
TRAVEX_PARAM(sim_camera_stride, "", "px", 1, 1, 1, 1, 16, true, "simulator: the pinhole camera casts every k-th pixel of every k-th row (1 = the world's full resolution); a speed knob")
