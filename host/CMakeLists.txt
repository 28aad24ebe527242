# Host libraries, above the portable cores (common, sim, agent) and below the
# programs: each folder is one library with its own include/ folder.
#
#   files  cov_files   configuration and field files, checkpoints, LCM logs
#   learn  cov_learn   Algorithm 1's host side: the oracle, rewards, greedy
#                      evaluation, episode messages, metrics, the in-process
#                      trainer (covtrain)
#   node   cov_node    the LCM nodes: the simulator node and the drone node
#   glpk   cov_glpk    GLPK's correlated-equilibrium LP, the reference the
#                      agent's own LP is tested and benchmarked against

add_library(cov_files STATIC files/config.c files/field.c files/ckpt.c files/evlog.c)
target_include_directories(cov_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/files/include)
target_link_libraries(cov_files PUBLIC cov_sim cov_agent PkgConfig::INIH PkgConfig::LCM)

add_library(cov_learn STATIC learn/optimal.c learn/metrics.c learn/episode.c
                             learn/trainer.c learn/runlog.c)
target_include_directories(cov_learn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/learn/include)
target_link_libraries(cov_learn PUBLIC cov_files cov_lcmtypes)

add_library(cov_node STATIC node/lcmnode.c node/wire.c node/simnode.c node/dronenode.c
                            node/loops.c)
target_include_directories(cov_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/node/include)
target_link_libraries(cov_node PUBLIC cov_learn)

add_library(cov_glpk STATIC glpk/glpk_ce.c)
target_include_directories(cov_glpk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/glpk/include)
target_link_libraries(cov_glpk PUBLIC cov_agent GLPK::GLPK)
