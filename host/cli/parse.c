/* Numbers from text (cov/parse.h): the configuration's values and the
 * options' alike. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "cov/parse.h"

int cov_parse_int(const char *s, long lo, long hi, long *out)
{
    if (*s == ' ' || *s == '\t')
        return -1;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* A decimal number: [+-] digits [. digits] [e [+-] digits], a digit in the
 * mantissa (no hexadecimal, no inf or nan, no spaces: strtod takes them) */
static int decimal(const char *s)
{
    int digits = 0;
    if (*s == '+' || *s == '-')
        s++;
    for (; *s >= '0' && *s <= '9'; s++)
        digits++;
    if (*s == '.')
        for (s++; *s >= '0' && *s <= '9'; s++)
            digits++;
    if (!digits)
        return 0;
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!(*s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    return *s == '\0';
}

int cov_parse_double(const char *s, double *out)
{
    if (!decimal(s))
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

int cov_parse_u64(const char *s, uint64_t *out)
{
    char *end;
    if (*s == '-' || *s == '\0')
        return -1;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE)
        return -1;
    *out = (uint64_t)v;
    return 0;
}
