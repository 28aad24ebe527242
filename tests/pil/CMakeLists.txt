# Processor in the loop (port/pil/, programs/covbridge.c, covrun --pil):
# the serial link's framing and the portable wire format (unit), and PIL
# runs of the firmware under QEMU against covtrain (label target).
cov_unit_test(test_frame SOURCES test_frame.c LIBS cov_proto cov_files)
cov_unit_test(test_delta SOURCES test_delta.c LIBS cov_proto)
cov_unit_test(test_msgs SOURCES test_msgs.c LIBS cov_proto cov_files cov_lcmtypes)
add_executable(pilcheck pilcheck.c)
target_link_libraries(pilcheck PRIVATE cov_node)

# PIL runs: covrun --pil 1 inside a private network namespace (netns.sh),
# against covtrain bit for bit: experiment 1 (short runs: pil_tests.sh), with
# the shaped reward (the LP runs on the target), with corrupted serial
# frames, with the bridge (then QEMU) or drone 0 killed, and resumed. They need the
# firmware (port/pil/firmware.cmake) and QEMU. Label target; the long runs
# (the whole of experiment 1, ...) are long_pil_* with the label long, which
# scripts/test.sh leaves out (the release test preset) and CI runs.
find_program(COV_PIL_QEMU qemu-system-arm)
if(TARGET covpil_firmware AND COV_PIL_QEMU)
  foreach(case global shaped corrupt killed rejoin fwrejoin resume forged refused)
    add_test(NAME target_pil_${case}
      COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
              sh ${CMAKE_CURRENT_SOURCE_DIR}/pil_tests.sh ${case}
              ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
    # two at a time (ctest -j): each in its own network namespace and
    # folder, every wait a poll under a deadline, the bridge's boot timeout
    # 20 s and the nodes' 20-30 s
    set_tests_properties(target_pil_${case} PROPERTIES LABELS target TIMEOUT 600
                         SKIP_RETURN_CODE 77)
  endforeach()
  # One at a time, though, the runs where a drone rejoins from the other's
  # learning state over the serial line (rejoin, fwrejoin, resume): with
  # QEMU starved of CPU (two PIL runs and pytest beside each other at a
  # load of 14) the transfer did not finish before drone 0 sent it again,
  # over and over, and the simulator gave up on drone 1 ("has not answered
  # for 30.0 s", "silent for 4.3 s").
  set_tests_properties(target_pil_rejoin target_pil_fwrejoin target_pil_resume
                       PROPERTIES RUN_SERIAL TRUE)
  foreach(case global shaped corrupt resume)
    add_test(NAME long_pil_${case}
      COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/netns.sh
              sh ${CMAKE_CURRENT_SOURCE_DIR}/pil_tests.sh long-${case}
              ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
    set_tests_properties(long_pil_${case} PROPERTIES LABELS long TIMEOUT 1800
                         SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  endforeach()
else()
  message(STATUS "no arm-none-eabi-gcc or qemu-system-arm: no PIL tests (target_pil_*)")
endif()
