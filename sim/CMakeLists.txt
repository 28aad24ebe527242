# Simulator core: portable (no I/O, no malloc).
add_library(cov_sim STATIC core/sim.c core/oracle.c)
target_include_directories(cov_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cov_sim PUBLIC cov_common)
if(NOT COV_CORE_ONLY)
  target_link_libraries(cov_sim PUBLIC m)
endif()
