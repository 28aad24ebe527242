# Host layer: configuration and field files, logs, checkpoints, programs.
add_library(cov_host STATIC config.c field.c optimal.c)
target_include_directories(cov_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cov_host PUBLIC cov_sim cov_agent PkgConfig::INIH)

# Runs: LCM logs, checkpoints, metrics, the in-process trainer.
add_library(cov_run STATIC evlog.c ckpt.c metrics.c learn.c train.c)
target_link_libraries(cov_run PUBLIC cov_host cov_lcmtypes)

add_executable(covtrain covtrain.c)
target_link_libraries(covtrain PRIVATE cov_run)

# LCM nodes: the simulator node (covsim run), one agent per drone, the launcher.
add_library(cov_node STATIC node.c simnode.c agentnode.c)
target_link_libraries(cov_node PUBLIC cov_run)
add_executable(covagent covagent.c)
target_link_libraries(covagent PRIVATE cov_node)
add_executable(covrun covrun.c)
target_link_libraries(covrun PRIVATE cov_node)
add_executable(covlog covlog.c)
target_link_libraries(covlog PRIVATE PkgConfig::LCM)

# GLPK reference solver for the correlated-equilibrium LP (tests, benchmark).
add_library(cov_glpk_ref STATIC ce/glpk_ce.c)
target_link_libraries(cov_glpk_ref PUBLIC cov_agent GLPK::GLPK)
target_include_directories(cov_glpk_ref PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(covbench covbench.c ce/bench_ce.c bench_decision.c bench_lcm.c)
target_link_libraries(covbench PRIVATE cov_run cov_glpk_ref)
target_compile_definitions(covbench PRIVATE COV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(covbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(${PROJECT_SOURCE_DIR}/port/host ${CMAKE_CURRENT_BINARY_DIR}/port)
