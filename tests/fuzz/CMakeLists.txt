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
# cov_fuzzer(NAME SOURCES a.c ... [LIBS x ...]): fuzz_NAME
function(cov_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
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
  target_link_libraries(fuzz_${name} PRIVATE cov_fuzz_common ${F_LIBS})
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
