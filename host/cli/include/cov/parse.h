/* Numbers from text, the one reader of the configuration's values and the
 * options' (a whole string, or -1). */
#ifndef COV_PARSE_H
#define COV_PARSE_H

#include <stdint.h>

/* Parses a whole string as a number; 0 on success. Decimal only: an
 * integer (cov_parse_int, cov_parse_u64: digits, a sign for the signed
 * one), or [+-] digits [. digits] [e [+-] digits] (cov_parse_double, finite);
 * no hexadecimal ("0x10"), no inf or nan, no spaces. */
int cov_parse_int(const char *s, long lo, long hi, long *out);
int cov_parse_double(const char *s, double *out);
int cov_parse_u64(const char *s, uint64_t *out);

#endif
