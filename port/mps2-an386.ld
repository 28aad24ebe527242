/* Linker script: QEMU's MPS2 AN386 board (Cortex-M4F).
 *
 * Memory map as QEMU 7.2 builds it (checked with the monitor's `info mtree`):
 *   0x00000000 .. 0x003fffff  mps.ssram1   4 MB  (mirrored at 0x00400000)
 *   0x20000000 .. 0x203fffff  mps.ssram23  4 MB  (mirrored at 0x20400000)
 *   0x21000000 .. 0x21ffffff  mps.ram     16 MB
 * SSRAM1 plays the flight computer's flash: the vector table at 0, code, read-only
 * data and the initial values of .data, which the reset handler copies into
 * SSRAM2/3 (the RAM), where .bss, the heap-free stack and nothing else live.
 * There is no heap: the port has no malloc and no _sbrk. */
ENTRY(cov_reset_handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Main stack, at the top of RAM, grows down. */
COV_STACK_SIZE = DEFINED(COV_STACK_SIZE) ? COV_STACK_SIZE : 32K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init))
        KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx :
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    .data : ALIGN(8)
    {
        __data_start__ = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(8)
    {
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM

    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_limit__ = .;
        . += COV_STACK_SIZE;
        . = ALIGN(8);
        __stack_top__ = .;
    } > RAM

    ASSERT(__stack_top__ <= ORIGIN(RAM) + LENGTH(RAM), "RAM overflow")
}
