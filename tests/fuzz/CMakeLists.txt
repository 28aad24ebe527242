# libFuzzer targets (clang, -fsanitize=fuzzer), one per parser or handler of
# outside data. With COV_FUZZ (preset fuzz: ASan + UBSan, LeakSanitizer on)
# each is a libFuzzer binary that tests/fuzz/run.sh runs; in every other
# build each is linked with replay.c instead and its seed corpus
# (tests/fuzz/corpus/NAME, regression inputs included) replays as a unit test.
if(COV_FUZZ AND NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "COV_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

add_library(cov_fuzz_common STATIC fuzz_common.c fuzz_node.c)
target_link_libraries(cov_fuzz_common PUBLIC cov_node)
target_compile_definitions(cov_fuzz_common PUBLIC COV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_custom_target(cov_fuzzers)
# cov_fuzzer(NAME [NOCOMMON] SOURCES a.c ... [LIBS x ...]): fuzz_NAME
# (NOCOMMON: without cov_fuzz_common and so without the project's LCM
# library, for a target that compiles LCM's sources itself)
function(cov_fuzzer name)
  cmake_parse_arguments(F "NOCOMMON" "" "SOURCES;LIBS" ${ARGN})
  if(COV_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(cov_fuzzers fuzz_${name})
  else()
    add_executable(fuzz_${name} ${F_SOURCES} replay.c)
    add_test(NAME fuzz_corpus_${name}
             COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS "unit" TIMEOUT 300)
  endif()
  if(F_NOCOMMON)
    # fuzz.h only (its cov/config.h)
    target_include_directories(fuzz_${name} PRIVATE
      $<TARGET_PROPERTY:cov_files,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  else()
    target_link_libraries(fuzz_${name} PRIVATE cov_fuzz_common ${F_LIBS})
  endif()
endfunction()

cov_fuzzer(simnode SOURCES fuzz_simnode.c)
cov_fuzzer(dronenode SOURCES fuzz_dronenode.c)

# The node targets' seeds: a short run of the three nodes over memq://, each
# node's received messages and polls in the targets' input format.
add_executable(fuzz_mkseeds mkseeds.c)
target_link_libraries(fuzz_mkseeds PRIVATE cov_fuzz_common)

cov_fuzzer(config SOURCES fuzz_config.c)
cov_fuzzer(field SOURCES fuzz_field.c)
cov_fuzzer(ckpt SOURCES fuzz_ckpt.c)
cov_fuzzer(covce SOURCES fuzz_covce.c ${PROJECT_SOURCE_DIR}/programs/covce_game.c)
target_include_directories(fuzz_covce PRIVATE ${PROJECT_SOURCE_DIR}/programs)
cov_fuzzer(runlog SOURCES fuzz_runlog.c)
# the serial link of covrun --pil, as the firmware receives it
cov_fuzzer(frame SOURCES fuzz_frame.c LIBS cov_proto)

# LCM's udpm receive path (lcm_udpm.c and its reassembly, lcm.c's dispatch)
# from the patched source build-deps/lcm/src that third_party/lcm/build.sh
# left, compiled into the target with this build's flags and sanitizers;
# lcm_udpm_shim.c feeds it datagrams in place of a socket
set(lcm_src ${COV_LCM_SOURCE_DIR}/lcm)
if(NOT EXISTS ${lcm_src}/lcm_udpm.c OR NOT EXISTS ${lcm_src}/udpm_util.h)
  message(FATAL_ERROR "no patched LCM source in ${COV_LCM_SOURCE_DIR} (bash third_party/lcm/build.sh)")
endif()
add_library(cov_fuzz_lcm OBJECT lcm_udpm_shim.c
  ${lcm_src}/lcm.c ${lcm_src}/lcm_file.c ${lcm_src}/lcm_memq.c ${lcm_src}/lcm_mpudpm.c
  ${lcm_src}/lcm_tcpq.c ${lcm_src}/ringbuffer.c ${lcm_src}/udpm_util.c ${lcm_src}/eventlog.c
  ${lcm_src}/lcmtypes/channel_to_port_t.c ${lcm_src}/lcmtypes/channel_port_map_update_t.c)
target_include_directories(cov_fuzz_lcm PRIVATE ${lcm_src} ${CMAKE_CURRENT_SOURCE_DIR})
# LCM's own code, with its configure.ac's flags (not ours: -w)
target_compile_options(cov_fuzz_lcm PRIVATE -w)
target_compile_definitions(cov_fuzz_lcm PRIVATE _FILE_OFFSET_BITS=64 _LARGEFILE_SOURCE
                           _REENTRANT GLIB_DISABLE_DEPRECATION_WARNINGS)
set_target_properties(cov_fuzz_lcm PROPERTIES C_STANDARD 99 C_EXTENSIONS ON)
target_link_libraries(cov_fuzz_lcm PUBLIC PkgConfig::GLIB)
cov_fuzzer(lcmudpm NOCOMMON SOURCES fuzz_lcmudpm.c $<TARGET_OBJECTS:cov_fuzz_lcm>
           LIBS PkgConfig::GLIB)
target_include_directories(fuzz_lcmudpm SYSTEM PRIVATE ${COV_LCM_SOURCE_DIR})
