# covbench: the benchmarks. Each subcommand prints `name: value` lines
# (medians over repeats, ratios against a baseline measured in the same run).
add_executable(covbench covbench.c bench.c bench_sim.c bench_ce.c bench_decision.c
                        bench_lcm.c bench_oracle.c bench_scale.c bench_fields.c)
target_link_libraries(covbench PRIVATE cov_learn cov_glpk cov_lcm)
target_compile_definitions(covbench PRIVATE COV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
