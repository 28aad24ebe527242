/* libFuzzer target: covce's input, one stage game as text, through covce's
 * own parser (programs/covce_game.c) and, when it parses, the project's LP
 * on it as covce runs it (cov_ce_solve, default options). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ce.h"
#include "covce_game.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static FILE *devnull;
    static cov_ce_ws ws;
    static double prob[COV_MAX_JOINT];
    if (!devnull && !(devnull = fopen("/dev/null", "w")))
        abort();
    char *text = malloc(size + 1);
    if (!text)
        abort();
    memcpy(text, data, size);
    text[size] = '\0';
    int n;
    long need;
    double *payoff;
    if (covce_parse_game(text, size, devnull, &n, &need, &payoff) == 0) {
        if (memcmp(text, data, size)) {
            fprintf(stderr, "fuzz: the parser did not restore its input\n");
            abort();
        }
        cov_lp_options opt;
        cov_lp_default_options(&opt);
        cov_lp_info info;
        cov_ce_solve(&ws, n, payoff, &opt, prob, &info);
        free(payoff);
    }
    free(text);
    return 0;
}
