# The cores as a package: install this build into a prefix inside the build
# folder and build a tiny consumer against it (find_package, pkg-config,
# add_subdirectory with COV_CORE_ONLY), then run it (run.cmake).
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work -DCC=${CMAKE_C_COMPILER}
                 -DGENERATOR=${CMAKE_GENERATOR}
                 # the build's own flags (sanitizers: the installed objects need them)
                 "-DCFLAGS=${CMAKE_C_FLAGS}" "-DLDFLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "unit" TIMEOUT 300)
