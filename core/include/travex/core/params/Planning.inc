// clang-format off: one row per parameter, kept on one line so the table reads as a table.
// Planning parameters beyond Table 3. TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning)
TRAVEX_PARAM(gtsp_iterations, "", "-", 0, 0, 0, 0, 1e9, true, "GTSP solver iteration budget per solve; 0 = the solver's own rule (reproducible either way)")
TRAVEX_PARAM(gtsp_time_limit, "", "s", 0.0, 0.0, 0.0, 0.0, 1e5, false, "wall-clock cap on one GTSP solve; only a cap (a capped run is not reproducible), 0 = none")
TRAVEX_PARAM(gtsp_exact_max_sets, "", "-", 12, 12, 12, 0, 20, true, "up to this many sets (goals) the GTSP is solved exactly by the Held-Karp DP")
TRAVEX_PARAM(cost_footprint_radius, "", "m", 0, 0, -1, -1, 100.0, false, "radius of the footprint maximum (Eq. 12) in the planning cost; 0 = the cell under the robot's centre, whose terrain sets the simulated speed; -1 = r_robot as in the paper (the real profile's default). Valid positions always use r_robot")
