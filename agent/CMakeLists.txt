# Agent core: portable (no malloc, no stdio, no globals, no OS headers).
add_library(cov_agent STATIC core/ce.c core/ce_single.c core/agent.c core/team.c)
target_include_directories(cov_agent PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                    $<INSTALL_INTERFACE:include>)
target_link_libraries(cov_agent PUBLIC cov_common)
