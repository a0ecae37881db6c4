// Robot parameters beyond Table 3. TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning)
TRAVEX_PARAM(localization_noise, "sigma_loc", "m", 0.0, 0.0, 0.0, 0.0, 100.0, false, "simulator: std of the localisation position estimate per axis and step (0 = ground truth)")
TRAVEX_PARAM(localization_yaw_noise, "sigma_yaw", "rad", 0.0, 0.0, 0.0, 0.0, 3.2, false, "simulator: std of the localisation yaw estimate per step (0 = ground truth)")
TRAVEX_PARAM(gait_footprint_radius, "", "m", -1, -1, -1, -1, 100.0, false, "footprint radius of the gait choice (Algorithm 4 line 6); -1 = r_robot as in the paper")
