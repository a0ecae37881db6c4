// Planning parameters beyond Table 3. TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning)
TRAVEX_PARAM(gtsp_iterations, "", "-", 0, 0, 0, 0, 1e9, true, "GTSP solver iteration budget per solve; 0 = the solver's own rule (reproducible either way)")
TRAVEX_PARAM(gtsp_time_limit, "", "s", 0.0, 0.0, 0.0, 0.0, 1e5, false, "wall-clock cap on one GTSP solve; only a cap (a capped run is not reproducible), 0 = none")
TRAVEX_PARAM(gtsp_exact_max_sets, "", "-", 12, 12, 12, 0, 20, true, "up to this many sets (goals) the GTSP is solved exactly by the Held-Karp DP")
