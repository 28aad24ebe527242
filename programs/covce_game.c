/* covce's parser of one stage game (covce_game.h). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "cov/ce.h"
#include "cov/moves.h"
#include "covce_game.h"

enum { SHOW_MAX = 40 };

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* The token, shortened and with unprintable bytes as '?', for messages. */
static const char *shown(const char *tok, size_t len, char out[SHOW_MAX + 4])
{
    size_t k = 0;
    for (; k < len && k < SHOW_MAX; k++)
        out[k] = (tok[k] >= 0x20 && tok[k] < 0x7f) ? tok[k] : '?';
    if (len > SHOW_MAX)
        out[k++] = '.', out[k++] = '.', out[k++] = '.';
    out[k] = '\0';
    return out;
}

int covce_parse_game(char *text, size_t len, FILE *err, int *n_out, long *need_out,
                     double **payoff_out)
{
    int n = 0;
    long ntok = 0, need = -1, got = 0;
    double *payoff = NULL;
    char show[SHOW_MAX + 4];
    *payoff_out = NULL;
    for (size_t pos = 0;;) {
        while (pos < len && is_space(text[pos]))
            pos++;
        if (pos >= len)
            break;
        size_t start = pos;
        while (pos < len && !is_space(text[pos]))
            pos++;
        char *tok = text + start, saved = text[pos];
        size_t tlen = pos - start;
        text[pos] = '\0'; /* the buffer has room: the caller NUL-terminates */
        ntok++;
        char *end;
        errno = 0;
        if (ntok == 1) {
            long v = strtol(tok, &end, 10);
            if (end != tok + tlen || errno || v < 1 || v > COV_LP_MAX_DRONES) {
                fprintf(err,
                        "covce: stdin: token 1: expected the number of drones, an "
                        "integer from 1 to %d, got '%s'\n",
                        COV_LP_MAX_DRONES, shown(tok, tlen, show));
                goto bad;
            }
            n = (int)v;
            need = n * (long)cov_joint_count(n);
            payoff = malloc((size_t)need * sizeof *payoff);
            if (!payoff) {
                fprintf(err, "covce: out of memory\n");
                goto bad;
            }
        } else {
            double v = strtod(tok, &end);
            if (end == tok || end != tok + tlen) {
                fprintf(err, "covce: stdin: token %ld: expected a number, got '%s'\n", ntok,
                        shown(tok, tlen, show));
                goto bad;
            }
            if (!isfinite(v)) {
                fprintf(err, "covce: stdin: token %ld: payoffs must be finite, got '%s'\n",
                        ntok, shown(tok, tlen, show));
                goto bad;
            }
            if (got == need) {
                fprintf(err,
                        "covce: stdin: token %ld: extra number '%s' after the %ld payoffs "
                        "of a %d-drone game\n",
                        ntok, shown(tok, tlen, show), need, n);
                goto bad;
            }
            payoff[got++] = v;
        }
        text[pos] = saved;
    }
    if (ntok == 0) {
        fprintf(err, "covce: stdin: empty input: expected n, then n*6^n payoffs\n");
        goto bad;
    }
    if (got < need) {
        fprintf(err, "covce: stdin: a %d-drone game needs %ld payoffs after n, got %ld\n", n,
                need, got);
        goto bad;
    }
    *n_out = n;
    *need_out = need;
    *payoff_out = payoff;
    return 0;
bad:
    free(payoff);
    return -1;
}
