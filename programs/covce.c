/* covce: one stage game on stdin, its utilitarian correlated equilibrium on
 * stdout (the project's own LP, cov/ce.h). See usage() for the formats. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ce.h"
#include "cov/cli.h"

#define COV_STR_(x) #x
#define COV_STR(x) COV_STR_(x)
#include "covce_game.h"

enum { EXIT_BAD_INPUT = 2, EXIT_NOT_OPTIMAL = 1 };

enum { OPT_MAX_PIVOTS = 1, OPT_BLAND_AFTER };

static const cov_cli_opt opts[] = {
    {"max-pivots", COV_CLI_VALUE, OPT_MAX_PIVOTS, "N", "cap on simplex pivots (default 2000)"},
    {"bland-after", COV_CLI_VALUE, OPT_BLAND_AFTER, "N",
     "degenerate pivots before Bland's rule (default 50)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covce",
    .synopsis = "covce [--max-pivots N] [--bland-after N] < game",
    .about = "Reads one stage game on stdin: whitespace-separated numbers, first the\n"
             "number of drones n (1.." COV_STR(COV_LP_MAX_DRONES) ": the LP's team), then n*6^n payoffs: Q_0 for every joint\n"
             "action, then Q_1, ... Joint action A = sum_i a_i 6^i (drone 0 fastest).\n"
             "Prints the utilitarian correlated equilibrium: the optimal welfare on the\n"
             "first line, then the 6^n probabilities P(A), one per line, in %.17g.\n",
    .opts = opts,
    .footer = "Exit status: 0 optimal, 1 solver did not reach a checked optimum or\n"
              "output failed, 2 bad input or usage.\n",
};

/* The whole of stdin, NUL-terminated (a NUL inside is then caught as a bad
 * token). NULL on a read error or out of memory, with the reason printed. */
static char *read_all(FILE *in, size_t *len)
{
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fprintf(stderr, "covce: out of memory\n");
        return NULL;
    }
    for (;;) {
        if (n + 1 >= cap) {
            char *grown = cap > ((size_t)-1) / 2 ? NULL : realloc(buf, cap * 2);
            if (!grown) {
                free(buf);
                fprintf(stderr, "covce: stdin: input too large\n");
                return NULL;
            }
            buf = grown;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, in);
        n += got;
        if (got == 0) {
            if (ferror(in)) {
                fprintf(stderr, "covce: stdin: read error: %s\n", strerror(errno));
                free(buf);
                return NULL;
            }
            break;
        }
    }
    buf[n] = '\0';
    *len = n;
    return buf;
}

static int parse_option(cov_cli *cli, const char *flag, const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno || v < 0 || v > 100000000) {
        cov_cli_error(cli, "%s: expected a non-negative integer, got '%s'", flag, s);
        return 0;
    }
    *out = (int)v;
    return 1;
}

int main(int argc, char **argv)
{
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    char *arg;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            return cov_cli_usage_error(&cli, "unexpected argument '%s': the game comes on stdin",
                                       arg);
        case OPT_MAX_PIVOTS:
            if (!parse_option(&cli, "--max-pivots", arg, &opt.max_pivots))
                return EXIT_BAD_INPUT;
            break;
        case OPT_BLAND_AFTER:
            if (!parse_option(&cli, "--bland-after", arg, &opt.bland_after))
                return EXIT_BAD_INPUT;
            break;
        }
    }

    size_t len = 0;
    char *text = read_all(stdin, &len);
    if (!text)
        return EXIT_BAD_INPUT;
    int status = EXIT_BAD_INPUT, n = 0;
    long need = 0;
    double *payoff = NULL, *prob = NULL;
    cov_ce_ws *ws = NULL;
    if (covce_parse_game(text, len, stderr, &n, &need, &payoff))
        goto done;

    ws = malloc(sizeof *ws);
    prob = malloc((size_t)(need / n) * sizeof *prob);
    if (!ws || !prob) {
        fprintf(stderr, "covce: out of memory\n");
        goto done;
    }
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve(ws, n, payoff, &opt, prob, &info);
    if (st != COV_LP_OPTIMAL) {
        fprintf(stderr,
                "covce: solver status: %s (pivots taken: %d, max incentive violation %.3g)\n",
                cov_lp_status_str(st), info.pivots, info.max_violation);
        status = st == COV_LP_BAD_INPUT ? EXIT_BAD_INPUT : EXIT_NOT_OPTIMAL;
        goto done;
    }
    printf("%.17g\n", info.objective);
    for (long A = 0; A < need / n; A++)
        printf("%.17g\n", prob[A]);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "covce: stdout: write error: %s\n", strerror(errno));
        status = EXIT_NOT_OPTIMAL;
        goto done;
    }
    status = 0;
done:
    free(text);
    free(payoff);
    free(prob);
    free(ws);
    return status;
}
