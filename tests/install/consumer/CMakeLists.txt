# A tiny project that links the cores the two ways a porter would:
#   -DCOVSWARM_VIA=package  find_package(covswarm CONFIG REQUIRED COMPONENTS
#                           agent sim) from an installed prefix (CMAKE_PREFIX_PATH)
#   -DCOVSWARM_VIA=subdir   add_subdirectory(COVSWARM_SOURCE_DIR) with
#                           COV_CORE_ONLY=ON (only the portable cores build)
cmake_minimum_required(VERSION 3.20)
project(covswarm_consumer LANGUAGES C)
set(COVSWARM_VIA package CACHE STRING "package or subdir")

# -DCOVSWARM_EXTRA_COMPONENT=NAME: one more required component (the test asks
# for an unknown one and expects the configure step to fail, naming it)
set(COVSWARM_EXTRA_COMPONENT "" CACHE STRING "one more required component of covswarm")

if(COVSWARM_VIA STREQUAL "package")
  find_package(covswarm 0.1 CONFIG REQUIRED COMPONENTS agent sim ${COVSWARM_EXTRA_COMPONENT}
               OPTIONAL_COMPONENTS proto nosuch)
  if(NOT covswarm_agent_FOUND OR NOT covswarm_sim_FOUND OR NOT covswarm_proto_FOUND
     OR NOT TARGET covswarm::proto)
    message(FATAL_ERROR "covswarm: components agent, sim or proto not found")
  endif()
  if(covswarm_nosuch_FOUND)
    message(FATAL_ERROR "covswarm: an unknown optional component was found")
  endif()
elseif(COVSWARM_VIA STREQUAL "subdir")
  set(COV_CORE_ONLY ON CACHE BOOL "" FORCE)
  add_subdirectory(${COVSWARM_SOURCE_DIR} covswarm EXCLUDE_FROM_ALL)
else()
  message(FATAL_ERROR "COVSWARM_VIA must be package or subdir, got '${COVSWARM_VIA}'")
endif()

add_executable(consumer main.c)
set_target_properties(consumer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(consumer PRIVATE covswarm::agent covswarm::sim covswarm::proto)
if(DEFINED covswarm_COV_MAX_X)
  target_compile_definitions(consumer PRIVATE EXPECT_MAX_X=${covswarm_COV_MAX_X})
endif()
if(NOT TARGET covswarm::agent OR NOT TARGET covswarm::sim OR NOT TARGET covswarm::proto)
  message(FATAL_ERROR "covswarm::agent, covswarm::sim or covswarm::proto missing")
endif()
