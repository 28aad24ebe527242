/* What the firmware that replays the host's vectors shares (fw_vectors.c,
 * fw_swarm.c): its lines on the semihosting console, the comparison of one
 * field against the host's, a vector's positions as a state. Static: each
 * image holds its own copy, as when each file had it. */
#ifndef COV_FW_REPLAY_H
#define COV_FW_REPLAY_H

#include <stdint.h>
#include <string.h>

#include "cov/agent.h"
#include "cov/port.h"

/* One line: a, then b. */
static void fw_say(const char *a, const char *b)
{
    cov_line l;
    l.len = 0;
    cov_line_str(&l, a);
    cov_line_str(&l, b);
    cov_line_flush(&l);
}

/* "  MISMATCH at AT T: FIELD[WHO] target 0x... host 0x..." (no [WHO] when
 * who < 0) if got and want differ: 1, else 0. */
static int fw_diff64(const char *at, int t, const char *field, int who, uint64_t got,
                     uint64_t want)
{
    if (got == want)
        return 0;
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "  MISMATCH at ");
    cov_line_str(&l, at);
    cov_line_str(&l, " ");
    cov_line_i64(&l, t);
    cov_line_str(&l, ": ");
    cov_line_str(&l, field);
    if (who >= 0) {
        cov_line_str(&l, "[");
        cov_line_i64(&l, who);
        cov_line_str(&l, "]");
    }
    cov_line_str(&l, " target 0x");
    cov_line_hex(&l, got, 16);
    cov_line_str(&l, " host 0x");
    cov_line_hex(&l, want, 16);
    cov_line_flush(&l);
    return 1;
}

/* The state of a vector's n positions {x, y, z}. */
static void fw_set_state(cov_state *s, const uint8_t p[][3], int n)
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < n; i++) {
        s->p[i].x = p[i][0];
        s->p[i].y = p[i][1];
        s->p[i].z = p[i][2];
    }
}

/* "PROG: maxima XxYxZ, N drones" into l, for the caller to go on. */
static void fw_maxima(cov_line *l, const char *prog)
{
    l->len = 0;
    cov_line_str(l, prog);
    cov_line_str(l, ": maxima ");
    cov_line_i64(l, COV_MAX_X);
    cov_line_str(l, "x");
    cov_line_i64(l, COV_MAX_Y);
    cov_line_str(l, "x");
    cov_line_i64(l, COV_MAX_Z);
    cov_line_str(l, ", ");
    cov_line_i64(l, COV_MAX_DRONES);
    cov_line_str(l, " drones");
}

/* "stack high-water mark: U of S bytes; ticks per 2^20 instructions: T" */
static void fw_stack_line(void)
{
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "stack high-water mark: ");
    cov_line_u64(&l, cov_stack_used());
    cov_line_str(&l, " of ");
    cov_line_u64(&l, cov_stack_size());
    cov_line_str(&l, " bytes; ticks per 2^20 instructions: ");
    cov_line_u64(&l, cov_ticks_per_mi());
    cov_line_flush(&l);
}

#endif
