# cmake -DBUILD=<build> -DSOURCE=<source> -DWORK=<dir> -DCC=<compiler>
#       [-DGENERATOR=<gen>] [-DCFLAGS=<flags>] [-DLDFLAGS=<flags>] -P run.cmake
# Installs the build's cores into WORK/prefix (cmake --install), then builds
# and runs tests/install/consumer three ways: find_package(covswarm), plain
# compiler with pkg-config --cflags --libs covswarm, and add_subdirectory with
# COV_CORE_ONLY. Each must print the same "covswarm consumer: ... ok" line.
# CFLAGS and LDFLAGS are the build's (a sanitizer build's objects need the
# sanitizer at the consumer's link too).
foreach(v BUILD SOURCE WORK CC)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run.cmake: -D${v}=... missing")
  endif()
endforeach()
if(NOT GENERATOR)
  set(GENERATOR "Unix Makefiles")
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(PREFIX ${WORK}/prefix)
set(CONSUMER ${SOURCE}/tests/install/consumer)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(OUT "${out}" PARENT_SCOPE)
endfunction()

function(check_line what text)
  string(REGEX MATCH "covswarm consumer: [^\n]* ok" line "${text}")
  if(NOT line)
    message(FATAL_ERROR "${what}: no 'covswarm consumer: ... ok' line in:\n${text}")
  endif()
  message(STATUS "${what}: ${line}")
  set(LINE "${line}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX})
foreach(f include/cov/cov_config.h include/cov/agent.h include/cov/sim.h include/cov/rng.h
          include/cov/types.h include/cov/ce.h lib/libcov_agent.a lib/libcov_sim.a
          lib/cmake/covswarm/covswarmConfig.cmake
          lib/cmake/covswarm/covswarmConfigVersion.cmake lib/pkgconfig/covswarm.pc)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()

# 1. find_package(covswarm) from the installed prefix
run("consumer (find_package): configure" ${CMAKE_COMMAND} -S ${CONSUMER}
    -B ${WORK}/package -G ${GENERATOR} -DCMAKE_C_COMPILER=${CC} -DCOVSWARM_VIA=package
    "-DCMAKE_C_FLAGS=${CFLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LDFLAGS}"
    -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run("consumer (find_package): build" ${CMAKE_COMMAND} --build ${WORK}/package)
run("consumer (find_package): run" ${WORK}/package/consumer)
check_line("find_package" "${OUT}")
set(want "${LINE}")

# 2. pkg-config and the compiler alone, as a Makefile project would
find_program(PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
set(ENV{PKG_CONFIG_PATH} ${PREFIX}/lib/pkgconfig)
run("pkg-config" ${PKG_CONFIG} --cflags --libs covswarm)
string(STRIP "${OUT}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
separate_arguments(cflags UNIX_COMMAND "${CFLAGS}")
separate_arguments(ldflags UNIX_COMMAND "${LDFLAGS}")
run("consumer (pkg-config): compile" ${CC} -std=c11 ${cflags} ${CONSUMER}/main.c -o
    ${WORK}/consumer-pc ${flags} ${ldflags})
run("consumer (pkg-config): run" ${WORK}/consumer-pc)
check_line("pkg-config" "${OUT}")
if(NOT LINE STREQUAL want)
  message(FATAL_ERROR "pkg-config build printed\n  ${LINE}\nthe find_package build\n  ${want}")
endif()

# 3. the sources with add_subdirectory and COV_CORE_ONLY
run("consumer (add_subdirectory): configure" ${CMAKE_COMMAND} -S ${CONSUMER}
    -B ${WORK}/subdir -G ${GENERATOR} -DCMAKE_C_COMPILER=${CC} -DCOVSWARM_VIA=subdir
    "-DCMAKE_C_FLAGS=${CFLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LDFLAGS}"
    -DCOVSWARM_SOURCE_DIR=${SOURCE})
run("consumer (add_subdirectory): build" ${CMAKE_COMMAND} --build ${WORK}/subdir)
run("consumer (add_subdirectory): run" ${WORK}/subdir/consumer)
check_line("add_subdirectory" "${OUT}")
if(NOT LINE STREQUAL want)
  message(FATAL_ERROR "add_subdirectory build printed\n  ${LINE}\nthe find_package build\n  ${want}")
endif()
