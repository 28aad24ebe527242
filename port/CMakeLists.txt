# Cortex-M4F port of the agent core (cross build only: added from the top
# level when COV_CORE_ONLY and CMAKE_CROSSCOMPILING, i.e. the cortex-m4
# presets). Firmware for QEMU's mps2-an386 board, run with semihosting
# through CMAKE_CROSSCOMPILING_EMULATOR; every test has the label "target".
#
#   covvectors-m4  replays the host's test vectors (port/vectors/NAME.h): same
#                  decisions, TD errors and theta, bit for bit
#   covbench-m4    instructions per decision over many states
#   covcore-m4     the core as one drone uses it: the footprint image
#   covswarm-m7    a big team's build (preset cortex-m7-swarm) instead of the
#                  three above: the swarm's vectors, one drone in 384 KB
#   target_core_symbols[_negative]  no malloc / stdio / syscalls / globals
#   target_footprint_report          flash and RAM from arm-none-eabi-size
enable_testing()

set(COV_PORT_LD ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld)

# Board support: vector table, reset (FPU on), semihosting, SysTick counter.
add_library(cov_port OBJECT src/startup.c src/board.c)
target_include_directories(cov_port PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# cov_firmware(NAME SOURCES ... [LIBS ...] [LINK_OPTIONS ...])
function(cov_firmware name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;LINK_OPTIONS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${COV_PORT_LD})
  target_link_libraries(${name} PRIVATE cov_port ${F_LIBS})
  target_link_options(${name} PRIVATE -nostartfiles -T${COV_PORT_LD}
                      -Wl,-Map=$<TARGET_FILE:${name}>.map ${F_LINK_OPTIONS})
endfunction()

# The agent core needs no libm (its own cov_exp and power-of-two scaling,
# agent/core/pow2.h; fabs is inlined), so none is linked: a libm call would
# fail the link here. libc and libgcc follow the cores.
set(COV_PORT_CORE_LIBS cov_agent)

# The vectors the build replays: a COV_LP_FLOAT build decides with the
# single-precision LP, so it replays the vectors of a host built alike.
if(COV_LP_FLOAT)
  set(COV_PORT_VECTORS ${CMAKE_CURRENT_SOURCE_DIR}/vectors/lp-float)
else()
  set(COV_PORT_VECTORS ${CMAKE_CURRENT_SOURCE_DIR}/vectors)
endif()

# A big team's build (COV_MAX_DRONES above the LP's team: preset
# cortex-m7-swarm) replays the swarm's vectors (port/vectors/swarm8.h) in
# covswarm-m7, one drone's agent placed in 384 KB (port/fw/fw_swarm.c); the
# paper's vectors are the small builds' (same cores, same CPU: cortex-m7).
if(COV_MAX_DRONES GREATER COV_LP_MAX_DRONES)
  set(COV_PORT_SWARM ON)
else()
  set(COV_PORT_SWARM OFF)
endif()

if(COV_PORT_SWARM)
  cov_firmware(covswarm-m7 SOURCES fw/fw_swarm.c LIBS ${COV_PORT_CORE_LIBS})
  target_include_directories(covswarm-m7 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/vectors)
  set(COV_PORT_CORE_IMAGE covswarm-m7)
else()
  cov_firmware(covvectors-m4 SOURCES fw/fw_vectors.c LIBS ${COV_PORT_CORE_LIBS})
  target_include_directories(covvectors-m4 PRIVATE ${COV_PORT_VECTORS})

  cov_firmware(covbench-m4 SOURCES fw/fw_bench.c LIBS ${COV_PORT_CORE_LIBS})
  target_include_directories(covbench-m4 PRIVATE ${COV_PORT_VECTORS})

  cov_firmware(covcore-m4 SOURCES fw/fw_core.c LIBS ${COV_PORT_CORE_LIBS})
  set(COV_PORT_CORE_IMAGE covcore-m4)
endif()

# The negative portability test's image: heap, printf and stdio on purpose,
# linked against newlib's nosys stubs (never run).
add_library(cov_bad_core STATIC test/bad_core.c)
target_compile_options(cov_bad_core PRIVATE -Wno-error)
cov_firmware(covbad-m4 SOURCES test/bad_main.c LIBS cov_bad_core
             LINK_OPTIONS -specs=nosys.specs -Wl,--defsym=end=__bss_end__)

# ---- tests (label target) ----
if(COV_PORT_SWARM)
  add_test(NAME target_swarm COMMAND covswarm-m7)
  set(COV_PORT_RUN_TESTS target_swarm)
  set(COV_PORT_IMAGES "$<TARGET_FILE:covswarm-m7>")
else()
  add_test(NAME target_vectors COMMAND covvectors-m4)
  add_test(NAME target_bench COMMAND covbench-m4)
  add_test(NAME target_footprint COMMAND covcore-m4)
  set(COV_PORT_RUN_TESTS target_vectors target_bench target_footprint)
  set(COV_PORT_IMAGES "$<TARGET_FILE:covcore-m4>;$<TARGET_FILE:covvectors-m4>")
endif()
set_tests_properties(${COV_PORT_RUN_TESTS} PROPERTIES
  LABELS target TIMEOUT 600
  FAIL_REGULAR_EXPRESSION "MISMATCH;FAIL")

add_test(NAME target_core_symbols
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
                 "-DIMAGES=${COV_PORT_IMAGES}"
                 "-DARCHIVES=$<TARGET_FILE:cov_agent>;$<TARGET_FILE:cov_sim>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
add_test(NAME target_core_symbols_negative
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
                 "-DIMAGES=$<TARGET_FILE:covbad-m4>"
                 "-DARCHIVES=$<TARGET_FILE:cov_bad_core>"
                 "-DEXPECT=malloc;free;printf;fopen;fwrite;puts;bad_core_counter;_sbrk;_write"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)

add_test(NAME target_footprint_report
         COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE}
                 -DIMAGE=$<TARGET_FILE:${COV_PORT_CORE_IMAGE}>
                 "-DARCHIVES=$<TARGET_FILE:cov_agent>;$<TARGET_FILE:cov_sim>"
                 "-DLABEL=${COV_MAX_X}x${COV_MAX_Y}x${COV_MAX_Z}, ${COV_MAX_DRONES} drones"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/size_report.cmake)
set_tests_properties(target_core_symbols target_core_symbols_negative
                     target_footprint_report PROPERTIES LABELS target TIMEOUT 60)

# Processor-in-the-loop: a whole drone as firmware (port/pil/), the small
# builds' (its drone holds the agent at the build's maxima).
if(NOT COV_PORT_SWARM)
  add_subdirectory(pil)
endif()
