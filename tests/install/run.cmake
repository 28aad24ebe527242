# cmake -DBUILD=<build> -DSOURCE=<source> -DWORK=<dir> -DCC=<compiler>
#       [-DGENERATOR=<gen>] [-DCFLAGS=<flags>] [-DLDFLAGS=<flags>]
#       [-DHOST=ON [-DCAPI=ON] [-DPYTHON=<python>]] -P run.cmake
# Installs the build into WORK/prefix (cmake --install), then builds
# and runs tests/install/consumer three ways: find_package(covswarm CONFIG
# REQUIRED COMPONENTS agent sim), plain compiler with pkg-config --cflags
# --libs covswarm, and add_subdirectory with COV_CORE_ONLY. Each must print
# the same "covswarm consumer: ... ok" line; an unknown required component
# must fail find_package, naming it.
# HOST (a host build): the prefix is moved to WORK/moved (no build folder,
# no LCM prefix in any run path) and its covtrain runs 2 episodes of
# experiments/exp1-baseline.ini, its log and checkpoint byte for byte the
# build's covtrain's. CAPI: libcovswarm_c.so and the generated Python types
# are installed too. PYTHON (an interpreter with the tools' dependencies):
# tools/ is installed with pip into WORK/site and the environment steps
# against the moved prefix, COV_BUILD_DIR unset (tests/install/prefix.py;
# not in a sanitizer build).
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
          lib/cmake/covswarm/covswarmConfigVersion.cmake lib/pkgconfig/covswarm.pc
          lib/libcov_proto.a include/cov/dronecore.h include/cov/msgs.h include/cov/frame.h)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
set(host_files)
if(HOST)
  list(APPEND host_files bin/covsim bin/covtrain bin/covagent bin/covrun bin/covbridge
       bin/covlog bin/covce lib/liblcm.so.1)
endif()
if(CAPI)
  list(APPEND host_files lib/libcovswarm_c.so share/covswarm/python/cov/episode_t.py
       share/covswarm/python/cov/eval_t.py share/covswarm/python/cov/__init__.py)
endif()
foreach(f ${host_files})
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

# 1b. an unknown required component: find_package fails and names it
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER} -B ${WORK}/unknown -G ${GENERATOR}
                -DCMAKE_C_COMPILER=${CC} -DCOVSWARM_VIA=package -DCOVSWARM_EXTRA_COMPONENT=bogus
                -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "unknown component\\(s\\) bogus: covswarm's components are")
  message(FATAL_ERROR "find_package(covswarm COMPONENTS ... bogus): expected a failure naming "
                      "the component, got exit ${rc}:\n${out}\n${err}")
endif()
message(STATUS "find_package(covswarm COMPONENTS agent sim bogus): fails, naming bogus")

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

if(NOT HOST)
  return()
endif()

# 4. the installed programs, away from the build: the prefix moved elsewhere,
# run with no build folder or LCM prefix in their run paths or the environment
set(MOVED ${WORK}/moved)
file(COPY ${PREFIX}/ DESTINATION ${MOVED})
file(REMOVE_RECURSE ${PREFIX})
set(elves bin/covtrain bin/covsim bin/covagent bin/covrun bin/covbridge bin/covlog bin/covce)
if(CAPI)
  list(APPEND elves lib/libcovswarm_c.so)
endif()
foreach(f ${elves})
  file(READ_ELF ${MOVED}/${f} RUNPATH rp RPATH rp2)
  if(NOT "${rp}${rp2}" MATCHES "^\\$ORIGIN(/[.][.]/lib)?$")
    message(FATAL_ERROR "${f}: run path '${rp}${rp2}', expected $ORIGIN/../lib or $ORIGIN")
  endif()
endforeach()
set(clean_env ${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH --unset=COV_BUILD_DIR
              --unset=COVSWARM_LIB --unset=COV_LCMTYPES_PY --unset=COV_PREFIX)
run("installed covtrain --version" ${clean_env} ${MOVED}/bin/covtrain --version)
if(NOT OUT MATCHES "^covtrain [0-9]")
  message(FATAL_ERROR "installed covtrain --version printed: ${OUT}")
endif()
run("installed covtrain: 2 episodes" ${clean_env} ${MOVED}/bin/covtrain
    ${SOURCE}/experiments/exp1-baseline.ini --out ${WORK}/run-installed --episodes 2 --quiet)
run("build's covtrain: 2 episodes" ${BUILD}/bin/covtrain
    ${SOURCE}/experiments/exp1-baseline.ini --out ${WORK}/run-build --episodes 2 --quiet)
foreach(f log.lcm theta.ckpt)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/run-installed/${f}
                          ${WORK}/run-build/${f} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed covtrain's ${f} differs from the build's")
  endif()
endforeach()
message(STATUS "installed covtrain (moved prefix): 2 episodes, log and checkpoint = the build's")

if(NOT CAPI OR NOT PYTHON)
  if(CAPI)
    message(STATUS "no Python for the tools (COV_TEST_PYTHON): the Python part is skipped")
  endif()
  return()
endif()
if("${CFLAGS} ${LDFLAGS}" MATCHES "-fsanitize")
  # a sanitizer's libcovswarm_c.so cannot load into an interpreter without it
  message(STATUS "a sanitizer build: the Python part is skipped")
  return()
endif()

# 5. the Python package installed with pip, against the moved prefix
set(TOOLS ${WORK}/tools-src) # a copy: pip's build writes into its source folder
file(COPY ${SOURCE}/tools/ DESTINATION ${TOOLS} PATTERN __pycache__ EXCLUDE
     PATTERN "*.egg-info" EXCLUDE PATTERN build EXCLUDE)
run("pip install tools/" ${CMAKE_COMMAND} -E env PIP_NO_INPUT=1 ${PYTHON} -m pip install -q
    --no-deps --no-build-isolation --no-index --disable-pip-version-check --target ${WORK}/site
    ${TOOLS})
foreach(how prefix path)
  if(how STREQUAL "prefix") # COV_PREFIX names the prefix
    set(env_how COV_PREFIX=${MOVED})
  else() # no COV_PREFIX: the covtrain on PATH
    set(env_how "PATH=${MOVED}/bin:$ENV{PATH}")
  endif()
  execute_process(COMMAND ${clean_env} PYTHONPATH=${WORK}/site ${env_how} ${PYTHON}
                          ${SOURCE}/tests/install/prefix.py ${MOVED} ${WORK}/site
                          ${SOURCE}/experiments/exp1-baseline.ini
                  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "covswarm prefix: [^\n]* ok")
    message(FATAL_ERROR "Python against the installed prefix (${how}) failed (${rc}):\n"
                        "${out}\n${err}")
  endif()
  string(REGEX MATCH "covswarm prefix: [^\n]* ok" line "${out}")
  message(STATUS "Python (${how}): ${line}")
endforeach()
