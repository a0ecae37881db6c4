// clang-format off: one row per parameter, kept on one line so the table reads as a table.
// Learning parameters beyond Table 3. TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning)
TRAVEX_PARAM(gp_merge_descriptors, "", "-", 1, 1, 1, 0, 1, true, "merge learning pairs with identical descriptors into one GP input (mean target, noise sigma_eps^2/k; exact)")
TRAVEX_PARAM(gp_refactorise_fraction, "", "-", 0.25, 0.25, 0.25, 0.0, 1e6, false, "rebuild the GP from scratch when more than this fraction of its points change in one learning step")
