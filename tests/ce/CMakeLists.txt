# Correlated-equilibrium LP: the project's solver against GLPK and against the
# LP's definition (unit), and the covce program (integration).
add_library(cov_ce_check STATIC ce_check.c)
target_link_libraries(cov_ce_check PUBLIC cov_agent cov_glpk m)

# >= 10,000 random games (2 and 3 drones) against GLPK.
cov_unit_test(ce_random_vs_glpk SOURCES test_ce_random.c LIBS cov_ce_check)
# Hand-built games, options, statuses, determinism, the pure shortcut.
cov_unit_test(ce_solver SOURCES test_ce.c LIBS cov_ce_check)
# The single-precision LP on the same families: fallbacks, objective gap,
# changed distributions (the figures of docs/porting.md); the build's LP.
cov_unit_test(ce_single_vs_glpk SOURCES test_ce_single.c LIBS cov_ce_check)

# covce: a known game's output, every bad-input case, the non-optimal exit.
add_test(NAME covce_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/covce_cli.sh $<TARGET_FILE:covce>)
set_tests_properties(covce_cli PROPERTIES LABELS integration TIMEOUT 60)
