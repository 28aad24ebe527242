# libcovswarm_c.so: the flat C API of include/cov/capi.h over the simulator
# core, the agent core and the host's configuration and checkpoint readers,
# for foreign-function callers (the Python package tools/covswarm loads it
# with ctypes from <build>/lib). The static libraries it is made of are
# compiled position-independent for it; -fno-semantic-interposition keeps
# their code what it is without (every call inside them stays direct).
set(cov_pic_libs cov_common cov_sim cov_agent cov_simplex_double cov_simplex_single cov_cli cov_files
                 cov_learn cov_lcmtypes)
set_property(TARGET ${cov_pic_libs} PROPERTY POSITION_INDEPENDENT_CODE ON)
include(CheckCCompilerFlag)
check_c_compiler_flag(-fno-semantic-interposition COV_HAVE_NO_SEMANTIC_INTERPOSITION)
if(COV_HAVE_NO_SEMANTIC_INTERPOSITION)
  foreach(t ${cov_pic_libs})
    target_compile_options(${t} PRIVATE -fno-semantic-interposition)
  endforeach()
endif()

add_library(covswarm_c SHARED capi.c)
target_include_directories(covswarm_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(covswarm_c PRIVATE COVPY_VERSION="${PROJECT_VERSION}")
target_link_libraries(covswarm_c PRIVATE cov_learn)
set_target_properties(covswarm_c PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
  C_VISIBILITY_PRESET hidden)
# Only the covpy_ functions are exported (cov/capi.h; the static
# libraries' symbols stay inside the library).
target_link_options(covswarm_c PRIVATE -Wl,--exclude-libs,ALL)
