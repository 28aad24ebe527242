# Processor-in-the-loop: covpil-m4, a whole drone on the Cortex-M4F (the
# agent core and the drone protocol core, proto/, over UART0), run by
# covbridge under QEMU (covrun --pil I). Added from port/CMakeLists.txt; the
# host build builds it too (tests/pil/). It links no simulator.
cov_firmware(covpil-m4 SOURCES fw_pil.c uart.c LIBS cov_proto)
# what the serial line costs under QEMU (bench/pil-uart.py)
cov_firmware(covuart-m4 SOURCES fw_uartbench.c)

# The portable protocol is held to the agent core's rules: no malloc, no
# stdio, no writable globals in its archive, only allowlisted references.
add_test(NAME target_pil_symbols
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
                 "-DIMAGES=$<TARGET_FILE:covpil-m4>"
                 "-DARCHIVES=$<TARGET_FILE:cov_proto>;$<TARGET_FILE:cov_agent>;$<TARGET_FILE:cov_common>"
                 -P ${PROJECT_SOURCE_DIR}/port/check_symbols.cmake)
set_tests_properties(target_pil_symbols PROPERTIES LABELS target TIMEOUT 60)
