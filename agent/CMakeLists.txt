# Agent core: portable (no malloc, no stdio, no globals, no OS headers).
# The LP's simplex is one source compiled twice: double (cov_ce_solve_double)
# and single precision (cov_ce_solve_single).
add_library(cov_simplex_double OBJECT core/simplex.c)
target_compile_definitions(cov_simplex_double PRIVATE CE_PRECISION=64)
add_library(cov_simplex_single OBJECT core/simplex.c)
target_compile_definitions(cov_simplex_single PRIVATE CE_PRECISION=32)
foreach(t cov_simplex_double cov_simplex_single)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${t} PRIVATE cov_common)
endforeach()
add_library(cov_agent STATIC core/ce.c core/agent.c core/paper.c core/improved.c core/graph.c
            core/map.c core/team.c
            $<TARGET_OBJECTS:cov_simplex_double> $<TARGET_OBJECTS:cov_simplex_single>)
target_include_directories(cov_agent PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                    $<INSTALL_INTERFACE:include>)
target_link_libraries(cov_agent PUBLIC cov_common)
