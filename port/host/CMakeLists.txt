# Host side of the Cortex-M4F port, added from host/CMakeLists.txt:
#   covvectors  writes the agent-core test vectors the target firmware replays
#   covswarmvec writes the swarm target's vectors (port/vectors/swarm8.h)
#   covsize     prints the agent's memory footprint for this build's maxima
# and tests (label integration): the committed vectors (port/vectors/)
# are exactly what the current code generates, with the real trainer as a
# cross-check; covswarmvec and covsize run.
# The vectors are of IEEE single theta, as on the target: no covvectors in a
# COV_REAL_DOUBLE build.
if(NOT COV_REAL_DOUBLE)
  add_executable(covvectors covvectors.c)
  target_link_libraries(covvectors PRIVATE cov_learn)
  target_include_directories(covvectors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
  # the swarm target's vectors (port/vectors/swarm8.h)
  add_executable(covswarmvec covswarmvec.c)
  target_link_libraries(covswarmvec PRIVATE cov_learn)
  target_include_directories(covswarmvec PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
endif()

add_executable(covsize covsize.c)
target_link_libraries(covsize PRIVATE cov_learn)

if(NOT COV_REAL_DOUBLE)
  add_test(NAME port_vectors_current
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../vectors/regenerate.sh --check
            $<TARGET_FILE:covvectors> ${CMAKE_CURRENT_BINARY_DIR}/vectors)
  set_tests_properties(port_vectors_current PROPERTIES LABELS integration TIMEOUT 600)
  # covswarmvec runs (a short window of swarm8.ini: the trained agent and one
  # restored from the window's start must agree bit for bit); its vectors
  # need a build at the cortex-m7-swarm preset's maxima
  # (port/vectors/regenerate-swarm.sh)
  add_test(NAME port_covswarmvec
    COMMAND covswarmvec ${CMAKE_CURRENT_SOURCE_DIR}/../vectors/swarm8.ini --train 2
            --arrivals 50 --out ${CMAKE_CURRENT_BINARY_DIR}/swarm8-smoke.h)
  set_tests_properties(port_covswarmvec PROPERTIES LABELS integration TIMEOUT 120)
endif()
add_test(NAME port_covsize COMMAND covsize)
set_tests_properties(port_covsize PROPERTIES LABELS integration TIMEOUT 60)
