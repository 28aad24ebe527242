# Cross toolchain: arm-none-eabi-gcc (Debian's gcc-arm-none-eabi + newlib) for
# a Cortex-M4F with its single-precision FPU, hard-float ABI. Target programs
# run under QEMU's MPS2 AN386 board (a Cortex-M4 with FPU) with semihosting,
# so ctest runs the target tests through CMAKE_CROSSCOMPILING_EMULATOR.
#
#   cmake --preset cortex-m4   (or -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm-none-eabi.cmake)
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

find_program(COV_ARM_GCC arm-none-eabi-gcc REQUIRED)
set(CMAKE_C_COMPILER ${COV_ARM_GCC})
set(CMAKE_ASM_COMPILER ${COV_ARM_GCC})
find_program(CMAKE_OBJCOPY arm-none-eabi-objcopy)
find_program(CMAKE_SIZE arm-none-eabi-size)
find_program(COV_ARM_NM arm-none-eabi-nm)
set(CMAKE_NM ${COV_ARM_NM})

# No host libraries or headers are ever found for the target.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The compiler checks cannot run a program without our startup code.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Cortex-M4F: Thumb-2, FPv4-SP (single precision only: double is done by
# libgcc's IEEE soft-float routines), hard-float calling convention.
set(COV_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${COV_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${COV_ARM_CPU_FLAGS}")
# Release: -O2. The host's Release uses -O3; on the target -O3 makes the
# agent core's code 60% larger for under 1% fewer instructions per decision
# (most of the time is in libgcc's soft-float double), -Os 20% smaller and
# 3-12% slower (measured with covbench-m4).
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Flags for Release builds")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${COV_ARM_CPU_FLAGS} -Wl,--gc-sections")

# QEMU: -M mps2-an386 (Cortex-M4F; 4 MB SSRAM1 at 0x0 for code, 4 MB SSRAM2/3
# at 0x20000000 for data). Semihosting (BKPT 0xAB) is handled by QEMU itself
# (target=native); the firmware ends with SYS_EXIT_EXTENDED, whose exit code
# QEMU returns as its own, so a failing target test fails in ctest. The
# firmware is given with -kernel (appended by ctest after these arguments).
find_program(COV_QEMU_ARM qemu-system-arm)
if(COV_QEMU_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR
      ${COV_QEMU_ARM} -M mps2-an386 -nographic -monitor none -serial null
      -semihosting-config enable=on,target=native
      # -icount shift=6: every instruction advances the virtual clock by
      # exactly 64 ns; SysTick (25 MHz in the model, 40 ns per tick) then
      # ticks 1.6 times per instruction, so the firmware counts instructions
      # exactly (shift=0 would give 1 tick per 40 instructions). See
      # docs/porting.md.
      -icount shift=6
      -kernel)
else()
  message(WARNING "qemu-system-arm not found: target tests cannot run "
                  "(apt-get install qemu-system-arm)")
endif()
