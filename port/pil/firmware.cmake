# The host build's copy of the PIL firmware (included from
# programs/CMakeLists.txt): covpil-m4.elf next to covrun, so that
# `covrun CONFIG --pil 1` works from the host build (and covuart-m4.elf, for
# bench/pil-uart.py). It is the port's own
# cross build (the cortex-m4 preset's settings: arm-none-eabi-gcc, 7 x 7 x 4,
# 2 drones; the host build's LP, COV_LP_FLOAT) run as an external project in
# <build>/pil-m4. Without
# arm-none-eabi-gcc there is no firmware (scripts/setup.sh installs it);
# covrun --pil then says so.
find_program(COV_PIL_ARM_GCC arm-none-eabi-gcc)
if(NOT COV_PIL_ARM_GCC)
  message(STATUS "arm-none-eabi-gcc not found: no PIL firmware (covrun --pil)")
  return()
endif()
if(COV_REAL_DOUBLE)
  # the firmware's theta is float (the M4F's FPU): a double build's runs
  # could not be bit-identical to it
  message(STATUS "COV_REAL_DOUBLE: no PIL firmware (its theta is float)")
  return()
endif()
include(ExternalProject)
set(COV_PIL_FIRMWARE ${CMAKE_BINARY_DIR}/bin/covpil-m4.elf CACHE INTERNAL "")
ExternalProject_Add(covpil_firmware
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${CMAKE_BINARY_DIR}/pil-m4
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchain-arm-none-eabi.cmake
             -DCMAKE_BUILD_TYPE=Release -DCOV_WERROR=${COV_WERROR} -DCOV_CORE_ONLY=ON
             -DCOV_REAL_DOUBLE=OFF -DCOV_MAX_X=7 -DCOV_MAX_Y=7 -DCOV_MAX_Z=4
             -DCOV_MAX_DRONES=2 -DCOV_IMPROVED_MAX=OFF -DCOV_LP_FLOAT=${COV_LP_FLOAT}
  BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target covpil-m4 covuart-m4
  INSTALL_COMMAND ${CMAKE_COMMAND} -E copy <BINARY_DIR>/bin/covpil-m4.elf ${COV_PIL_FIRMWARE}
          COMMAND ${CMAKE_COMMAND} -E copy <BINARY_DIR>/bin/covuart-m4.elf
                  ${CMAKE_BINARY_DIR}/bin/covuart-m4.elf
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${COV_PIL_FIRMWARE} ${CMAKE_BINARY_DIR}/bin/covuart-m4.elf
  USES_TERMINAL_BUILD ON)
