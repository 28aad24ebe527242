# The portable cores (common, sim, agent) and the protocol core (proto) as a
# package another project links.
#
#   cmake --install BUILD --prefix P   installs
#     P/include/cov/*.h                the cores' headers and the generated
#                                      cov_config.h (this build's maxima)
#     P/lib/libcov_common.a, libcov_sim.a, libcov_agent.a, libcov_proto.a
#     P/lib/cmake/covswarm/            covswarmConfig.cmake (+ Version, Targets):
#                                      find_package(covswarm) gives covswarm::agent,
#                                      covswarm::sim, covswarm::proto and
#                                      covswarm::common, one COMPONENT each
#     P/lib/pkgconfig/covswarm.pc      pkg-config --cflags --libs covswarm
#
# A project that takes the sources instead (add_subdirectory with
# COV_CORE_ONLY=ON) gets the same covswarm:: names from the aliases below.
# docs/porting.md, "Linking the cores from another project".
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(covswarm::common ALIAS cov_common)
add_library(covswarm::sim ALIAS cov_sim)
add_library(covswarm::agent ALIAS cov_agent)
add_library(covswarm::proto ALIAS cov_proto)
set_target_properties(cov_common PROPERTIES EXPORT_NAME common)
set_target_properties(cov_sim PROPERTIES EXPORT_NAME sim)
set_target_properties(cov_agent PROPERTIES EXPORT_NAME agent)
set_target_properties(cov_proto PROPERTIES EXPORT_NAME proto)

set(COV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/covswarm)
install(TARGETS cov_common cov_sim cov_agent cov_proto EXPORT covswarmTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# every public header of the cores (their include/ folders; the core/
# folders' headers are private)
install(DIRECTORY common/include/ sim/include/ agent/include/ proto/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${COV_GENERATED_DIR}/cov/cov_config.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cov)
install(EXPORT covswarmTargets NAMESPACE covswarm:: FILE covswarmTargets.cmake
        DESTINATION ${COV_CMAKE_DIR})

configure_package_config_file(cmake/covswarmConfig.cmake.in
  ${CMAKE_BINARY_DIR}/package/covswarmConfig.cmake INSTALL_DESTINATION ${COV_CMAKE_DIR})
# 0.x: a new minor version may change the API, so only the same minor matches
write_basic_package_version_file(${CMAKE_BINARY_DIR}/package/covswarmConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/package/covswarmConfig.cmake
              ${CMAKE_BINARY_DIR}/package/covswarmConfigVersion.cmake
        DESTINATION ${COV_CMAKE_DIR})

# pkg-config: relocatable (the prefix is found from the .pc file's place, so
# cmake --install --prefix P works whatever CMAKE_INSTALL_PREFIX was)
set(COV_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH COV_PC_TO_PREFIX /root/${COV_PC_DIR} /root)
string(REGEX REPLACE "/$" "" COV_PC_TO_PREFIX "${COV_PC_TO_PREFIX}")
if(COV_CORE_ONLY AND CMAKE_CROSSCOMPILING) # as sim/CMakeLists.txt links libm
  set(COV_PC_LIBM "")
else()
  set(COV_PC_LIBM " -lm")
endif()
configure_file(cmake/covswarm.pc.in ${CMAKE_BINARY_DIR}/package/covswarm.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/package/covswarm.pc DESTINATION ${COV_PC_DIR})
