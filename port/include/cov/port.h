/* Board support of the Cortex-M4F port on QEMU's MPS2 AN386: semihosting
 * output and exit, an instruction counter built on SysTick, a stack
 * high-water mark and small formatters that replace printf. Not part of the
 * agent core: a flight stack brings its own console and clock. No malloc, no
 * newlib stdio. */
#ifndef COV_PORT_H
#define COV_PORT_H

#include <stdint.h>

/* ---- semihosting (ARM semihosting v2: BKPT 0xAB on M-profile) ---- */
enum {
    COV_SH_SYS_WRITE0 = 0x04,        /* NUL-terminated string to the debug console */
    COV_SH_SYS_WRITE = 0x05,         /* buffer to an open handle */
    COV_SH_SYS_EXIT = 0x18,          /* stop; no status code on AArch32 */
    COV_SH_SYS_EXIT_EXTENDED = 0x20  /* stop with a status code (semihosting v2.0) */
};
#define COV_SH_ADP_STOPPED_APPLICATION_EXIT 0x20026u

int32_t cov_sh_call(int32_t op, const void *arg);
/* Writes a NUL-terminated string to the console. */
void cov_sh_puts(const char *s);
/* Ends the emulation; QEMU exits with status `code` (0 success). */
void cov_sh_exit(int code) __attribute__((noreturn));

/* ---- a line buffer and formatters (no printf) ---- */
typedef struct cov_line {
    char buf[240];
    int len;
} cov_line;
void cov_line_str(cov_line *l, const char *s);
void cov_line_u64(cov_line *l, uint64_t v);
void cov_line_i64(cov_line *l, int64_t v);
/* v in hexadecimal with exactly `digits` digits. */
void cov_line_hex(cov_line *l, uint64_t v, int digits);
/* v / 10^decimals with `decimals` digits after the point. */
void cov_line_fixed(cov_line *l, uint64_t v, int decimals);
/* Writes the line plus '\n' to the console and empties it. */
void cov_line_flush(cov_line *l);

/* ---- instruction counter ----
 * QEMU runs with -icount shift=S: every instruction advances the virtual
 * clock by exactly 2^S ns. SysTick, clocked by the processor clock of the
 * MPS2 model (25 MHz, 40 ns per tick), counts on that virtual clock, so an
 * interval of t ticks is t * 40 / 2^S instructions. cov_insn_init() starts
 * SysTick (reload 2^24 - 1, its wrap interrupt extends it to 64 bits) and
 * calibrates ticks per instruction on an assembly loop of a known number of
 * instructions. On silicon the same code counts core clock cycles. */
void cov_insn_init(void);
uint64_t cov_ticks_now(void);
/* Converts a tick interval to instructions with the calibrated ratio. */
uint64_t cov_ticks_to_insn(uint64_t ticks);
/* Calibration: ticks per 2^20 instructions (0 if SysTick does not run). */
uint32_t cov_ticks_per_mi(void);
/* Executes exactly 2 * iterations + 3 instructions (iterations >= 1) after
 * the call: a subs/bne loop plus the return sequence. */
void cov_insn_spin(uint32_t iterations);

/* ---- stack high-water mark ---- */
/* Fills the unused part of the main stack with a pattern. */
void cov_stack_paint(void);
/* Bytes of the main stack used since cov_stack_paint. */
uint32_t cov_stack_used(void);
uint32_t cov_stack_size(void);

/* ---- samples of instruction counts: median and maximum ---- */
typedef struct cov_samples {
    uint32_t *v;   /* caller-owned storage of cap entries */
    int cap, n;
    uint64_t sum;
    uint32_t max;
    int argmax;    /* caller's tag of the largest sample */
} cov_samples;
void cov_samples_init(cov_samples *s, uint32_t *storage, int cap);
void cov_samples_add(cov_samples *s, uint32_t v, int tag);
/* Sorts the stored samples (insertion sort) and returns the median (the
 * lower middle of an even count); 0 if empty. */
uint32_t cov_samples_median(cov_samples *s);
/* "label: n=N median=M mean=A max=X" on one line. */
void cov_samples_print(cov_samples *s, const char *label);

#endif
