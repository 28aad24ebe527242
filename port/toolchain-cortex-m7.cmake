# Cross toolchain for a Cortex-M7 with double-precision FPU (FPv5-D16),
# hard-float ABI, run under QEMU's MPS2 AN500 board (Cortex-M7): the second
# target of port/ (preset cortex-m7). Everything else is the Cortex-M4F's
# toolchain file, included first; this one replaces the CPU flags and the
# board. AN500's memory map in QEMU 7.2 has the AN386's SSRAM1 at 0x0 and
# SSRAM2/3 at 0x20000000 (`info mtree`), so port/mps2-an386.ld serves both.
#
#   cmake --preset cortex-m7
include(${CMAKE_CURRENT_LIST_DIR}/../cmake/toolchain-arm-none-eabi.cmake)

set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
# FPv5-D16: IEEE double add, multiply, divide and conversions are FPU
# instructions, so the double LP needs no libgcc soft-float.
set(COV_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
set(CMAKE_C_FLAGS_INIT "${COV_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${COV_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${COV_ARM_CPU_FLAGS} -Wl,--gc-sections")
set(COV_PORT_BOARD mps2-an500)
if(COV_QEMU_ARM)
  # As the M4F's line (see there: semihosting, -icount shift=6), board AN500.
  set(CMAKE_CROSSCOMPILING_EMULATOR
      ${COV_QEMU_ARM} -M mps2-an500 -nographic -monitor none -serial null
      -semihosting-config enable=on,target=native
      -icount shift=6
      -kernel)
endif()
