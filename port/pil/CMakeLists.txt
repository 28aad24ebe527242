# Processor-in-the-loop: covpil-m4, a whole drone on the Cortex-M4F (the
# agent core and the drone's side of the protocol, host/dronecore/, over
# UART0), run by covbridge under QEMU (covrun --pil I). Added from
# port/CMakeLists.txt; the host build builds it too (tests/pil/).
set(COV_DC_DIR ${PROJECT_SOURCE_DIR}/host/dronecore)
add_library(cov_dronecore_m4 STATIC ${COV_DC_DIR}/dronecore.c ${COV_DC_DIR}/msgs.c
                                    ${COV_DC_DIR}/frame.c ${COV_DC_DIR}/pilboot.c)
target_include_directories(cov_dronecore_m4 PUBLIC ${COV_DC_DIR}/include)
target_link_libraries(cov_dronecore_m4 PUBLIC cov_agent cov_sim)

cov_firmware(covpil-m4 SOURCES fw_pil.c uart.c LIBS cov_dronecore_m4)

# The portable protocol is held to the agent core's rules: no malloc, no
# stdio, no writable globals in its archive, only allowlisted references.
add_test(NAME target_pil_symbols
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
                 "-DIMAGES=$<TARGET_FILE:covpil-m4>"
                 "-DARCHIVES=$<TARGET_FILE:cov_dronecore_m4>;$<TARGET_FILE:cov_agent>;$<TARGET_FILE:cov_sim>"
                 -P ${PROJECT_SOURCE_DIR}/port/check_symbols.cmake)
set_tests_properties(target_pil_symbols PROPERTIES LABELS target TIMEOUT 60)
