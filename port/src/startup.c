/* Reset and vector table for the Cortex-M4F on QEMU's MPS2 AN386.
 *
 * Reset: enable the FPU (CPACR CP10/CP11 full access) before any floating-
 * point instruction can run, copy .data from flash, zero .bss, paint the
 * stack for the high-water mark, call main() and hand its return value to
 * the emulator through semihosting SYS_EXIT_EXTENDED. A fault prints its name
 * and exits with status 3, so a crashing target test fails in ctest. */
#include <stdint.h>

#include "cov/port.h"

int main(void);

extern uint32_t __data_start__, __data_end__, __data_load__;
extern uint32_t __bss_start__, __bss_end__;
extern uint32_t __stack_limit__, __stack_top__;

void cov_reset_handler(void) __attribute__((noreturn));
void cov_systick_handler(void); /* board.c */
static void fault_nmi(void);
static void fault_hard(void);
static void fault_mem(void);
static void fault_bus(void);
static void fault_usage(void);
static void fault_other(void);

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)

/* GCC must not turn the copy loops into memcpy/memset calls: they run before
 * anything else is set up. */
__attribute__((optimize("no-tree-loop-distribute-patterns")))
void cov_reset_handler(void)
{
    SCB_CPACR |= (0xFu << 20); /* CP10, CP11: full access */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    const uint32_t *src = &__data_load__;
    for (uint32_t *dst = &__data_start__; dst < &__data_end__;)
        *dst++ = *src++;
    for (uint32_t *dst = &__bss_start__; dst < &__bss_end__;)
        *dst++ = 0u;
    cov_stack_paint();
    cov_sh_exit(main());
}

static void fault(const char *what)
{
    cov_sh_puts("FAULT: ");
    cov_sh_puts(what);
    cov_sh_puts("\n");
    cov_sh_exit(3);
}

static void fault_nmi(void) { fault("NMI"); }
static void fault_hard(void) { fault("HardFault"); }
static void fault_mem(void) { fault("MemManage"); }
static void fault_bus(void) { fault("BusFault"); }
static void fault_usage(void) { fault("UsageFault"); }
static void fault_other(void) { fault("unexpected exception"); }

typedef void (*cov_vector)(void);

/* Initial stack pointer, then the 15 system exceptions, then the AN386's
 * external interrupts (none used: all go to fault_other). */
__attribute__((section(".vectors"), used))
const cov_vector cov_vector_table[16 + 32] = {
    (cov_vector)(uintptr_t)&__stack_top__,
    cov_reset_handler,
    fault_nmi,
    fault_hard,
    fault_mem,
    fault_bus,
    fault_usage,
    fault_other, fault_other, fault_other, fault_other, /* reserved */
    fault_other,    /* SVCall */
    fault_other,    /* DebugMonitor */
    fault_other,    /* reserved */
    fault_other,    /* PendSV */
    cov_systick_handler,
#define COV_X4 fault_other, fault_other, fault_other, fault_other
    COV_X4, COV_X4, COV_X4, COV_X4, COV_X4, COV_X4, COV_X4, COV_X4,
#undef COV_X4
};
