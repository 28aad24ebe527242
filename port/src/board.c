/* Semihosting, formatting, SysTick instruction counter, stack high-water
 * mark: the board side of the port (see cov/port.h). */
#include <stdint.h>

#include "cov/port.h"

/* ---- semihosting ---- */
int32_t cov_sh_call(int32_t op, const void *arg)
{
    register int32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void cov_sh_puts(const char *s)
{
    (void)cov_sh_call(COV_SH_SYS_WRITE0, s);
}

void cov_sh_exit(int code)
{
    /* SYS_EXIT_EXTENDED: { reason, subcode }; QEMU returns the subcode of an
     * application exit as its own exit status. Plain SYS_EXIT as a fallback
     * for hosts without the extension (status 0 / 1 only). */
    uint32_t block[2] = {COV_SH_ADP_STOPPED_APPLICATION_EXIT, (uint32_t)code};
    (void)cov_sh_call(COV_SH_SYS_EXIT_EXTENDED, block);
    (void)cov_sh_call(COV_SH_SYS_EXIT,
                      (const void *)(uintptr_t)(code == 0 ? COV_SH_ADP_STOPPED_APPLICATION_EXIT
                                                          : 0x20023u /* RunTimeErrorUnknown */));
    for (;;)
        __asm__ volatile("wfi");
}

/* ---- formatting ---- */
static void put_char(cov_line *l, char c)
{
    if (l->len < (int)sizeof l->buf - 2)
        l->buf[l->len++] = c;
}

void cov_line_str(cov_line *l, const char *s)
{
    while (*s)
        put_char(l, *s++);
}

void cov_line_u64(cov_line *l, uint64_t v)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    while (n)
        put_char(l, tmp[--n]);
}

void cov_line_i64(cov_line *l, int64_t v)
{
    if (v < 0) {
        put_char(l, '-');
        cov_line_u64(l, (uint64_t)0 - (uint64_t)v);
    } else {
        cov_line_u64(l, (uint64_t)v);
    }
}

void cov_line_hex(cov_line *l, uint64_t v, int digits)
{
    for (int k = digits - 1; k >= 0; k--)
        put_char(l, "0123456789abcdef"[(v >> (4 * k)) & 0xFu]);
}

void cov_line_fixed(cov_line *l, uint64_t v, int decimals)
{
    uint64_t p = 1;
    for (int k = 0; k < decimals; k++)
        p *= 10u;
    cov_line_u64(l, v / p);
    if (decimals > 0) {
        put_char(l, '.');
        uint64_t f = v % p;
        for (int k = decimals - 1; k >= 0; k--) {
            uint64_t d = f;
            for (int j = 0; j < k; j++)
                d /= 10u;
            put_char(l, (char)('0' + (int)(d % 10u)));
        }
    }
}

void cov_line_flush(cov_line *l)
{
    l->buf[l->len++] = '\n';
    l->buf[l->len] = '\0';
    cov_sh_puts(l->buf);
    l->len = 0;
}

/* ---- SysTick instruction counter ---- */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_RELOAD 0x00FFFFFFu

static volatile uint32_t systick_wraps;
static uint32_t ticks_per_mi;

void cov_systick_handler(void);
void cov_systick_handler(void)
{
    systick_wraps++;
}

uint64_t cov_ticks_now(void)
{
    for (;;) {
        uint32_t w = systick_wraps;
        uint32_t v = SYST_CVR;
        if (systick_wraps == w)
            return (uint64_t)w * (SYST_RELOAD + 1u) + (SYST_RELOAD - v);
    }
}

__attribute__((naked, noinline)) void cov_insn_spin(uint32_t iterations)
{
    (void)iterations;
    __asm__ volatile(
        "1: subs r0, r0, #1\n\t"
        "bne 1b\n\t"
        "bx lr\n\t");
}

void cov_insn_init(void)
{
    SYST_CSR = 0u;
    SYST_RVR = SYST_RELOAD;
    SYST_CVR = 0u;
    systick_wraps = 0u;
    SYST_CSR = 7u; /* processor clock, wrap interrupt, enable */
    /* The first tick reloads CVR from 0 to the reload value: wait for it,
     * then count from there (the next wrap is 2^24 ticks away). */
    while (SYST_CVR == 0u) {
    }
    systick_wraps = 0u;
    /* Calibration: 2 * 2^19 + c instructions, minus the same with 2^10
     * iterations, is exactly 2^20 - 2^11 instructions. */
    uint64_t t0 = cov_ticks_now();
    cov_insn_spin(1u << 10);
    uint64_t t1 = cov_ticks_now();
    cov_insn_spin(1u << 19);
    uint64_t t2 = cov_ticks_now();
    uint64_t small = t1 - t0, big = t2 - t1;
    uint64_t d = big > small ? big - small : 0u; /* ticks of 2^20 - 2^11 instructions */
    const uint64_t insns = 1048576u - 2048u;
    ticks_per_mi = (uint32_t)((d * 1048576u + insns / 2u) / insns);
}

uint32_t cov_ticks_per_mi(void)
{
    return ticks_per_mi;
}

uint64_t cov_ticks_to_insn(uint64_t ticks)
{
    if (ticks_per_mi == 0u)
        return 0u;
    return (ticks * 1048576u + ticks_per_mi / 2u) / ticks_per_mi;
}

/* ---- stack high-water mark ---- */
extern uint32_t __stack_limit__, __stack_top__;
#define STACK_PATTERN 0xC0FFEE11u

__attribute__((noinline, optimize("no-tree-loop-distribute-patterns")))
void cov_stack_paint(void)
{
    uint32_t here;
    __asm__ volatile("mov %0, sp" : "=r"(here));
    /* leave 64 bytes below the current frame alone */
    for (volatile uint32_t *p = &__stack_limit__; (uintptr_t)p < here - 64u; p++)
        *p = STACK_PATTERN;
}

uint32_t cov_stack_used(void)
{
    const volatile uint32_t *p = &__stack_limit__;
    while (p < &__stack_top__ && *p == STACK_PATTERN)
        p++;
    return (uint32_t)((uintptr_t)&__stack_top__ - (uintptr_t)p);
}

uint32_t cov_stack_size(void)
{
    return (uint32_t)((uintptr_t)&__stack_top__ - (uintptr_t)&__stack_limit__);
}

/* ---- samples ---- */
void cov_samples_init(cov_samples *s, uint32_t *storage, int cap)
{
    s->v = storage;
    s->cap = cap;
    s->n = 0;
    s->sum = 0u;
    s->max = 0u;
    s->argmax = -1;
}

void cov_samples_add(cov_samples *s, uint32_t v, int tag)
{
    if (s->n < s->cap)
        s->v[s->n] = v;
    s->n++;
    s->sum += v;
    if (s->argmax < 0 || v > s->max) {
        s->max = v;
        s->argmax = tag;
    }
}

uint32_t cov_samples_median(cov_samples *s)
{
    int m = s->n < s->cap ? s->n : s->cap;
    if (m == 0)
        return 0u;
    for (int a = 1; a < m; a++) {
        uint32_t x = s->v[a];
        int b = a;
        for (; b > 0 && s->v[b - 1] > x; b--)
            s->v[b] = s->v[b - 1];
        s->v[b] = x;
    }
    return s->v[(m - 1) / 2];
}

void cov_samples_print(cov_samples *s, const char *label)
{
    cov_line l;
    l.len = 0;
    cov_line_str(&l, label);
    cov_line_str(&l, ": n=");
    cov_line_u64(&l, (uint64_t)s->n);
    if (s->n > 0) {
        cov_line_str(&l, " median=");
        cov_line_u64(&l, cov_samples_median(s));
        cov_line_str(&l, " mean=");
        cov_line_u64(&l, (s->sum + (uint64_t)s->n / 2u) / (uint64_t)s->n);
        cov_line_str(&l, " max=");
        cov_line_u64(&l, s->max);
    }
    cov_line_flush(&l);
}
