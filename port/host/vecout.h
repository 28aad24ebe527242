/* What the two vector writers share (covvectors.c, covswarmvec.c): the C
 * text of a header's numbers, the way the firmware reads them back. */
#ifndef COV_VECOUT_H
#define COV_VECOUT_H

#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* 0x...u */
static void vec_put_hex64(FILE *f, uint64_t v)
{
    fprintf(f, "0x%" PRIx64 "u", v);
}

/* {0x...u,0x...u,...}: k of them */
static void vec_put_hex64s(FILE *f, const uint64_t *v, int k)
{
    fprintf(f, "{");
    for (int i = 0; i < k; i++) {
        if (i)
            fprintf(f, ",");
        vec_put_hex64(f, v[i]);
    }
    fprintf(f, "}");
}

/* {x,y,z},{x,y,z},...: n drones' positions (no braces around them) */
static void vec_put_positions(FILE *f, const uint8_t p[][3], int n)
{
    for (int i = 0; i < n; i++)
        fprintf(f, "%s{%d,%d,%d}", i ? "," : "", p[i][0], p[i][1], p[i][2]);
}

/* static const uint32_t SYM[COUNT] = {...}; ten a line (a theta's bits) */
static void vec_put_theta(FILE *f, const char *sym, const uint32_t *t, size_t count)
{
    fprintf(f, "static const uint32_t %s[%zu] = {", sym, count);
    for (size_t k = 0; k < count; k++)
        fprintf(f, "%s0x%" PRIx32 "%s", k % 10 == 0 ? "\n    " : "", t[k],
                k + 1 < count ? "," : "");
    fprintf(f, "\n};\n\n");
}

#endif
