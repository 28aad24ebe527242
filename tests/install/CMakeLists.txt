# The cores as a package: install this build into a prefix inside the build
# folder and build a tiny consumer against it (find_package, pkg-config,
# add_subdirectory with COV_CORE_ONLY), then run it (run.cmake).
# Then the installed programs and, with a Python that has the tools'
# dependencies (COV_TEST_PYTHON, default the repository's .venv of
# scripts/setup.sh), the pip-installed Python package, both against the
# prefix moved away from the build.
if(EXISTS "${PROJECT_SOURCE_DIR}/.venv/bin/python")
  set(cov_default_python "${PROJECT_SOURCE_DIR}/.venv/bin/python")
else()
  set(cov_default_python "")
endif()
set(COV_TEST_PYTHON "${cov_default_python}" CACHE FILEPATH
    "Python with the tools' dependencies for the install test (empty: no Python part)")
if(TARGET covswarm_c)
  set(cov_capi ON)
else()
  set(cov_capi OFF)
endif()
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work -DCC=${CMAKE_C_COMPILER}
                 -DGENERATOR=${CMAKE_GENERATOR} -DHOST=ON -DCAPI=${cov_capi}
                 -DPYTHON=${COV_TEST_PYTHON}
                 # the build's own flags (sanitizers: the installed objects need them)
                 "-DCFLAGS=${CMAKE_C_FLAGS}" "-DLDFLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "unit" TIMEOUT 300)
