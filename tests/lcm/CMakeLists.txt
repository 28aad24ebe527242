# The multi-process system over real UDP multicast, each test inside a
# private network namespace (netns.sh: loopback multicast, ttl=0).
add_executable(covlogcmp covlogcmp.c)
target_link_libraries(covlogcmp PRIVATE cov_lcmtypes)
add_executable(covfuzz covfuzz.c)
target_link_libraries(covfuzz PRIVATE cov_lcmtypes cov_common)

foreach(case equal loss fuzz missing silent childdies sigint)
  add_test(NAME lcm_${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/netns.sh
            sh ${CMAKE_CURRENT_SOURCE_DIR}/lcm_tests.sh ${case}
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  # one at a time: they measure timeouts and share the 2 cores
  set_tests_properties(lcm_${case} PROPERTIES LABELS integration TIMEOUT 300
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
