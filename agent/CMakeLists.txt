# Agent core: portable (no malloc, no stdio, no globals, no OS headers).
add_library(cov_agent STATIC core/ce.c core/agent.c)
target_include_directories(cov_agent PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cov_agent PUBLIC cov_common)
if(NOT COV_CORE_ONLY)
  target_link_libraries(cov_agent PUBLIC m)
  # covce: one stage game on stdin, its uCE on stdout.
  add_executable(covce tools/covce.c)
  target_link_libraries(covce PRIVATE cov_agent)
endif()
