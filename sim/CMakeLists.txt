# Simulator core: portable (no I/O, no malloc).
add_library(cov_sim STATIC core/sim.c core/oracle.c core/bound.c core/fieldgen.c)
target_include_directories(cov_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                  $<INSTALL_INTERFACE:include>)
target_link_libraries(cov_sim PUBLIC cov_common)
# libm (tan): on the host, also in a COV_CORE_ONLY build (a project that
# takes the cores with add_subdirectory); a cross toolchain brings its own.
if(NOT COV_CORE_ONLY OR NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(cov_sim PUBLIC m)
endif()
