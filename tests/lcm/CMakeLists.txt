# The multi-process system over real UDP multicast, each test inside a
# private network namespace (netns.sh: loopback multicast, ttl=0).
add_executable(covlogcmp covlogcmp.c)
target_link_libraries(covlogcmp PRIVATE cov_learn)
add_executable(covfuzz covfuzz.c)
target_link_libraries(covfuzz PRIVATE cov_node cov_lcmtypes cov_files)
# malformed raw datagrams on a run's three buses (and the lcmudpm fuzz seeds)
add_executable(covdgram covdgram.c)
target_link_libraries(covdgram PRIVATE cov_node)

foreach(case equal improved oracle loss team_join team_loss fuzz inject replaylive resume_int resume_kill powerloss missing silent childdies killany sigint tworuns covrunkilled buses replay
             lock exitcodes recorder_end malformed covlog_invalid scale forged key fields recent)
  add_test(NAME lcm_${case}
    COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
            sh ${CMAKE_CURRENT_SOURCE_DIR}/lcm_tests.sh ${case}
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcm_${case} PROPERTIES LABELS integration TIMEOUT 300
                       SKIP_RETURN_CODE 77)
endforeach()
# Each test has a network namespace of its own (its own multicast), its own
# temporary folder and finds its processes by its run's id or as children of
# its own covrun, so two can run at once (ctest -j). Every wait polls a
# condition under a deadline that only bounds a hang, and the nodes' default
# timeouts are 20-30 s: a test beside another one (or under tests/stress.sh's
# rebuild) only takes longer. One at a time, though, the tests that give a
# node a timeout of seconds and check what it saw: missing (a 2 s start
# timeout, the whole test under 10 s), silent (drone 1 stopped, a 2 s fail
# timeout: a drone 0 slowed down for 2 s would be named instead).
set_tests_properties(lcm_missing lcm_silent PROPERTIES RUN_SERIAL TRUE)

# The Java types (for lcm-spy) decode a recorded multi-process log.
if(TARGET cov_lcmtypes_java)
  set(java_out ${CMAKE_CURRENT_BINARY_DIR}/java)
  add_custom_command(OUTPUT ${java_out}/DecodeLog.class
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_out}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR}:${COV_LCM_JAR}
            -d ${java_out} ${CMAKE_CURRENT_SOURCE_DIR}/DecodeLog.java
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/DecodeLog.java cov_lcmtypes_java)
  add_custom_command(OUTPUT ${java_out}/JavaListen.class
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_out}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${java_out}
            ${CMAKE_CURRENT_SOURCE_DIR}/JavaListen.java
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/JavaListen.java)
  add_custom_target(cov_decodelog_java ALL DEPENDS ${java_out}/DecodeLog.class
                                                   ${java_out}/JavaListen.class)
  add_test(NAME lcm_java_decode
    COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
            sh ${CMAKE_CURRENT_SOURCE_DIR}/lcm_tests.sh java
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcm_java_decode PROPERTIES LABELS integration TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "COV_JAVA=${Java_JAVA_EXECUTABLE};COV_JAVA_CP=${LCM_JAR}:${COV_LCM_JAR}:${java_out}")
  # the malformed datagrams against the Java bindings' receive path (lcm-spy's)
  add_test(NAME lcm_java_malformed
    COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
            sh ${CMAKE_CURRENT_SOURCE_DIR}/lcm_tests.sh java_malformed
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcm_java_malformed PROPERTIES LABELS integration TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "COV_JAVA=${Java_JAVA_EXECUTABLE};COV_JAVA_CP=${LCM_JAR}:${java_out}")
endif()

# Several hosts: one network namespace per process joined by a bridge, LCM
# multicast with ttl=1, the programs started by hand (multihost.sh creates
# and removes its namespaces itself: no netns.sh)
foreach(case cut rejoin simrejoin)
  add_test(NAME lcm_multihost_${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/multihost.sh ${case}
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcm_multihost_${case} PROPERTIES LABELS integration TIMEOUT 300
                       SKIP_RETURN_CODE 77)
endforeach()
# (namespaces named after the test's temporary folder: two at once is fine)
# cut alone: its nodes warn after 1.5 s, and it checks that the simulator
# named drone 1 (its cable pulled for 3 s) and never drone 0
set_tests_properties(lcm_multihost_cut PROPERTIES RUN_SERIAL TRUE)

# Storage failures on tiny tmpfs file systems (a private mount namespace):
# a full disk, a disk that fills mid-run, a read-only one, an output folder
# deleted under a running run; covtrain and covrun.
foreach(case full keeps readonly deleted covrun_full covrun_deleted)
  add_test(NAME storage_${case}
    COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
            sh ${CMAKE_CURRENT_SOURCE_DIR}/storage_tests.sh ${case}
            ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(storage_${case} PROPERTIES LABELS integration TIMEOUT 300
                       SKIP_RETURN_CODE 77)
endforeach()
