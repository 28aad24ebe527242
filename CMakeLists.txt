cmake_minimum_required(VERSION 3.20)
project(covswarm VERSION 0.1.0 LANGUAGES C)

# ---------------------------------------------------------------------------
# Compiled maxima: every fixed array in the cores is sized from these.
# ---------------------------------------------------------------------------
set(COV_MAX_X 64 CACHE STRING "Largest grid size along x")
set(COV_MAX_Y 64 CACHE STRING "Largest grid size along y")
set(COV_MAX_Z 8 CACHE STRING "Largest number of grid levels (ground plus altitudes)")
set(COV_MAX_DRONES 16 CACHE STRING "Largest team size")
set(COV_LP_MAX_DRONES 4 CACHE STRING
    "Largest team whose 6^n joint actions are enumerated: the paper's method, the LP (method = improved with different rewards)")
# the graph solver's tables: a small team's whole joint space (its
# clusters, enumerated) twice over, a big team's factors; a build may set it
if(NOT DEFINED CACHE{COV_GRAPH_POOL})
  if(COV_MAX_DRONES LESS 5)
    set(pool 2)
    foreach(i RANGE 1 ${COV_MAX_DRONES})
      math(EXPR pool "${pool} * 6")
    endforeach()
    if(pool LESS 64)
      set(pool 64)
    endif()
  else()
    set(pool 131072)
  endif()
  set(COV_GRAPH_POOL ${pool} CACHE STRING
      "method = improved: entries of the coordination graph solver's tables (32 bytes each)")
endif()
set(COV_REL_MAX 4 CACHE STRING "improved: pair offsets clipped to +-this many cells along x and y")
set(COV_IMP_PCELL_MAX 300000 CACHE STRING "improved: largest pairs' joint-cell table (entries)")
set(COV_IMP_LEVELS 4 CACHE STRING "improved: levels of the cells' tables (1 .. 4: cells, 2x2, 4x4, 8x8 blocks)")
set(COV_TRACE_MAX 64 CACHE STRING "improved: longest eligibility trace (pairs)")
option(COV_REAL_DOUBLE "Use double for theta and Q values (default: IEEE single)" OFF)
option(COV_IMPROVED_MAX "Size theta for method = improved at the compiled maxima (OFF: the paper's size; improved runs only where it fits)" ON)
option(COV_WERROR "Treat compiler warnings as errors" OFF)
option(COV_CORE_ONLY "Build only the portable cores (cross builds)" OFF)
option(COV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; preset fuzz)" OFF)
option(COV_LP_FLOAT "cov_ce_solve: the single-precision LP, the double one as its fallback (OFF: double only)" OFF)

foreach(v COV_MAX_X COV_MAX_Y COV_MAX_Z COV_MAX_DRONES COV_LP_MAX_DRONES COV_GRAPH_POOL
          COV_REL_MAX COV_IMP_PCELL_MAX COV_IMP_LEVELS COV_TRACE_MAX)
  if(NOT ${v} MATCHES "^[0-9]+$")
    message(FATAL_ERROR "${v} must be a positive integer, got '${${v}}'")
  endif()
endforeach()
if(COV_MAX_X LESS 2 OR COV_MAX_Y LESS 2 OR COV_MAX_Z LESS 2 OR COV_MAX_DRONES LESS 1)
  message(FATAL_ERROR "compiled maxima too small: need X,Y,Z >= 2 and at least one drone")
endif()
if(COV_REL_MAX LESS 1 OR COV_TRACE_MAX LESS 1 OR COV_IMP_LEVELS LESS 1 OR COV_IMP_LEVELS GREATER 4)
  message(FATAL_ERROR "COV_REL_MAX and COV_TRACE_MAX must be at least 1, COV_IMP_LEVELS 1 to 4")
endif()
if(COV_MAX_X GREATER 255 OR COV_MAX_Y GREATER 255 OR COV_MAX_Z GREATER 255 OR COV_MAX_DRONES GREATER 24)
  message(FATAL_ERROR "compiled maxima too large: X,Y,Z <= 255 and at most 24 drones (a joint action in 64 bits)")
endif()
if(COV_LP_MAX_DRONES GREATER COV_MAX_DRONES) # a small build (cross builds): its whole team
  set(COV_LP_MAX_DRONES ${COV_MAX_DRONES})
endif()
if(COV_LP_MAX_DRONES LESS 1 OR COV_LP_MAX_DRONES GREATER 5)
  message(FATAL_ERROR "COV_LP_MAX_DRONES must be 1 .. 5 (6^5 joint actions)")
endif()
if(COV_GRAPH_POOL LESS 64)
  message(FATAL_ERROR "COV_GRAPH_POOL must be at least 64")
endif()
set(COV_MAX_JOINT 1)
foreach(i RANGE 1 ${COV_LP_MAX_DRONES})
  math(EXPR COV_MAX_JOINT "${COV_MAX_JOINT} * 6")
endforeach()
if(COV_IMPROVED_MAX)
  set(COV_IMPROVED_MAX_01 1)
else()
  set(COV_IMPROVED_MAX_01 0)
endif()
if(COV_LP_FLOAT)
  set(COV_LP_FLOAT_01 1)
else()
  set(COV_LP_FLOAT_01 0)
endif()
if(COV_REAL_DOUBLE)
  set(COV_REAL_DOUBLE_01 1)
else()
  set(COV_REAL_DOUBLE_01 0)
endif()
set(COV_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
configure_file(cmake/cov_config.h.in ${COV_GENERATED_DIR}/cov/cov_config.h @ONLY)

# ---------------------------------------------------------------------------
# Toolchain settings shared by every target.
# ---------------------------------------------------------------------------
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Binaries land in one place: <build>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes -Wcast-qual -Wpointer-arith
                    # Bit-for-bit determinism across hosts and the target:
                    # no fused multiply-add contraction, no fast-math.
                    -ffp-contract=off -fno-fast-math)
if(COV_WERROR)
  add_compile_options(-Werror)
endif()

# ---------------------------------------------------------------------------
# Portable cores: no malloc, no stdio, no OS headers.
# ---------------------------------------------------------------------------
# common: types, PCG32, the move rule and joint-action codec (header-only),
# the CRC-32 and the messages' seal.
add_library(cov_common STATIC common/core/crc32.c common/core/seal.c common/core/siphash.c
            common/core/auth.c)
target_include_directories(cov_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/common/include>
  $<BUILD_INTERFACE:${COV_GENERATED_DIR}>
  $<INSTALL_INTERFACE:include>)

add_subdirectory(sim)
add_subdirectory(agent)
# the drone's side of the protocol, its wire format and serial framing
# (covagent and the flight computer's firmware)
add_subdirectory(proto)
# The cores as a package for other projects (cmake/covswarm_install.cmake):
# cmake --install BUILD --prefix P, then find_package(covswarm) or
# pkg-config covswarm; in-tree, the same covswarm:: names.
include(cmake/covswarm_install.cmake)

if(COV_CORE_ONLY)
  if(CMAKE_CROSSCOMPILING)
    enable_testing()
    add_subdirectory(port)
  endif()
  return()
endif()

# ---------------------------------------------------------------------------
# Host side: dependencies, message types, programs, tests.
# ---------------------------------------------------------------------------
find_package(PkgConfig REQUIRED)
# LCM: built from its pinned source with the project's patch to its receive
# path (third_party/lcm/: build.sh, which scripts/setup.sh runs), never a
# system LCM: the library, headers, lcm-gen and lcm.jar all come from this
# prefix (a Debian liblcm-dev beside it is not used).
set(COV_LCM_PREFIX "${PROJECT_SOURCE_DIR}/build-deps/lcm/prefix" CACHE PATH
    "Prefix of the patched LCM (bash third_party/lcm/build.sh)")
set(COV_LCM_SOURCE_DIR "${COV_LCM_PREFIX}/../src/lcm-1.3.1")  # the patched tree (tests/fuzz)
if(NOT EXISTS "${COV_LCM_PREFIX}/share/lcm/covswarm-build.stamp"
   OR NOT EXISTS "${COV_LCM_PREFIX}/lib/liblcm.so.1")
  message(FATAL_ERROR "No patched LCM in ${COV_LCM_PREFIX}: run "
                      "'bash third_party/lcm/build.sh' (scripts/setup.sh does) first")
endif()
pkg_check_modules(GLIB REQUIRED IMPORTED_TARGET glib-2.0 gthread-2.0)
add_library(cov_lcm SHARED IMPORTED GLOBAL)
set_target_properties(cov_lcm PROPERTIES
  IMPORTED_LOCATION "${COV_LCM_PREFIX}/lib/liblcm.so.1"
  IMPORTED_SONAME "liblcm.so.1"
  INTERFACE_INCLUDE_DIRECTORIES "${COV_LCM_PREFIX}/include"
  INTERFACE_LINK_LIBRARIES PkgConfig::GLIB)
set(LCM_GEN "${COV_LCM_PREFIX}/bin/lcm-gen")
set(LCM_JAR "${COV_LCM_PREFIX}/share/java/lcm.jar")
# its programs beside the project's, in <build>/bin (lcm-logplayer replays a
# log; the links keep them in the prefix, next to their liblcm)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
foreach(p lcm-logplayer lcm-logger lcm-gen)
  file(CREATE_LINK "${COV_LCM_PREFIX}/bin/${p}" "${CMAKE_BINARY_DIR}/bin/${p}" SYMBOLIC)
endforeach()
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(GLPK REQUIRED)
find_package(cmocka CONFIG REQUIRED)
# libsodium: only the tests, as the reference the own SipHash is checked against
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_library(MATH_LIBRARY m)

enable_testing()
add_subdirectory(lcmtypes)
add_subdirectory(host)
option(COV_PYTHON "Build libcovswarm_c.so, the C API the Python package covswarm loads" ON)
if(COV_PYTHON)
  add_subdirectory(host/capi)
endif()
add_subdirectory(programs)
# cmake --install: the programs, libcovswarm_c.so, the patched liblcm and the
# generated Python types too
include(cmake/covswarm_install_host.cmake)
add_subdirectory(bench)
add_subdirectory(port/host)
add_subdirectory(tests)
