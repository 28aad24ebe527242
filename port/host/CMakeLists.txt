# Host side of the Cortex-M4F port, added from host/CMakeLists.txt:
#   covvectors  writes the agent-core test vectors the target firmware replays
#   covswarmvec writes the swarm target's vectors (port/vectors/swarm8.h)
#   covsize     prints the agent's memory footprint for this build's maxima
# and two tests (label integration): the committed vectors (port/vectors/)
# are exactly what the current code generates, with the real trainer as a
# cross-check; covsize runs.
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
endif()
add_test(NAME port_covsize COMMAND covsize)
set_tests_properties(port_covsize PROPERTIES LABELS integration TIMEOUT 60)
