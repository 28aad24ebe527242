# Tests, organised by what they prove. Labels: unit (CMocka, in-process),
# integration (real programs), target (cross-built, under an emulator).
# Their programs (the tests, the fuzz targets, covlogcmp, covfuzz, pilcheck)
# go to <build>/tests/bin: <build>/bin holds only the user's programs. The
# shell tests, given <build>/bin, find them in ../tests/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
add_library(cov_cmocka INTERFACE)
target_include_directories(cov_cmocka INTERFACE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(cov_cmocka INTERFACE ${CMOCKA_LIBRARY})

# cov_unit_test(NAME SOURCES a.c b.c LIBS x y): a CMocka test, label "unit".
function(cov_unit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE cov_cmocka ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    COV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COV_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "unit" TIMEOUT 600)
endfunction()

add_subdirectory(ce)

cov_unit_test(test_sim SOURCES sim/test_sim.c LIBS cov_sim)
cov_unit_test(test_fieldgen SOURCES sim/test_fieldgen.c LIBS cov_sim)
cov_unit_test(test_config SOURCES host/test_config.c LIBS cov_files cov_learn)
cov_unit_test(test_field SOURCES host/test_field.c LIBS cov_files)
cov_unit_test(test_crc32 SOURCES host/test_crc32.c LIBS cov_files)
# SipHash-2-4 against its published vectors and libsodium; the replay window
cov_unit_test(test_auth SOURCES host/test_auth.c LIBS cov_common PkgConfig::SODIUM)
cov_unit_test(test_evlog SOURCES host/test_evlog.c LIBS cov_files)
cov_unit_test(test_agent SOURCES agent/test_agent.c LIBS cov_agent m)
cov_unit_test(test_view SOURCES agent/test_view.c LIBS cov_agent cov_sim m)
cov_unit_test(test_pow2 SOURCES agent/test_pow2.c LIBS cov_common m)
cov_unit_test(test_train SOURCES host/test_train.c LIBS cov_learn)
# The LCM protocol in one process over memq://, on a simulated clock.
cov_unit_test(test_protocol SOURCES node/test_protocol.c LIBS cov_node)
# the nodes' signing and checking over memq://, and the foreign-run window
cov_unit_test(test_nodeauth SOURCES node/test_nodeauth.c LIBS cov_node)
cov_unit_test(test_runmsg SOURCES host/test_runmsg.c LIBS cov_learn)
add_subdirectory(lcm)
add_subdirectory(pil)
add_subdirectory(cli)
# libFuzzer targets on every parser and handler of outside data (preset
# fuzz); elsewhere their corpora replay as unit tests.
add_subdirectory(fuzz)
# The cores as a package another project links (cmake --install, find_package).
add_subdirectory(install)
