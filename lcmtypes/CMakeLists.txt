# LCM message types: lcm-gen runs at build time for C (the processes), Python
# (the tools) and Java (lcm-spy). Generated code is never committed.
# LCM_GEN and LCM_JAR: the patched LCM's (top-level CMakeLists.txt)
file(GLOB COV_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(COV_LCM_C_DIR ${CMAKE_CURRENT_BINARY_DIR}/c)
set(COV_LCM_PY_DIR ${CMAKE_BINARY_DIR}/python)
set(COV_LCM_JAVA_DIR ${CMAKE_CURRENT_BINARY_DIR}/java)
set(c_srcs)
set(py_srcs ${COV_LCM_PY_DIR}/cov/__init__.py)
set(java_srcs)
foreach(f ${COV_LCM_FILES})
  get_filename_component(base ${f} NAME_WE)
  list(APPEND c_srcs ${COV_LCM_C_DIR}/cov_${base}.c)
  list(APPEND py_srcs ${COV_LCM_PY_DIR}/cov/${base}.py)
  list(APPEND java_srcs ${COV_LCM_JAVA_DIR}/cov/${base}.java)
endforeach()

add_custom_command(OUTPUT ${c_srcs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${COV_LCM_C_DIR}
  COMMAND ${LCM_GEN} -c --c-cpath ${COV_LCM_C_DIR} --c-hpath ${COV_LCM_C_DIR} ${COV_LCM_FILES}
  DEPENDS ${COV_LCM_FILES} COMMENT "lcm-gen: C types")
add_library(cov_lcmtypes STATIC ${c_srcs})
target_include_directories(cov_lcmtypes SYSTEM PUBLIC ${COV_LCM_C_DIR})
target_link_libraries(cov_lcmtypes PUBLIC cov_lcm)
target_compile_options(cov_lcmtypes PRIVATE -w) # generated code

add_custom_command(OUTPUT ${py_srcs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${COV_LCM_PY_DIR}
  COMMAND ${LCM_GEN} -p --ppath ${COV_LCM_PY_DIR} ${COV_LCM_FILES}
  DEPENDS ${COV_LCM_FILES} COMMENT "lcm-gen: Python types")
add_custom_target(cov_lcmtypes_py ALL DEPENDS ${py_srcs})

find_package(Java COMPONENTS Runtime Development)
if(Java_FOUND AND EXISTS "${LCM_JAR}")
  set(COV_LCM_JAR ${CMAKE_BINARY_DIR}/share/java/lcmtypes_cov.jar CACHE INTERNAL "")
  add_custom_command(OUTPUT ${COV_LCM_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${COV_LCM_JAVA_DIR} ${COV_LCM_JAVA_DIR}-classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${COV_LCM_JAVA_DIR} ${COV_LCM_JAVA_DIR}-classes
      ${CMAKE_BINARY_DIR}/share/java
    COMMAND ${LCM_GEN} -j --jpath ${COV_LCM_JAVA_DIR} ${COV_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${COV_LCM_JAVA_DIR}-classes ${java_srcs}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${COV_LCM_JAR} -C ${COV_LCM_JAVA_DIR}-classes .
    DEPENDS ${COV_LCM_FILES} COMMENT "lcm-gen: Java types for lcm-spy")
  add_custom_target(cov_lcmtypes_java ALL DEPENDS ${COV_LCM_JAR})
else()
  message(STATUS "Java or lcm.jar not found: no lcm-spy jar")
endif()
