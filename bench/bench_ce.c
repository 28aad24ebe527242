/* covbench ce: the project's uCE LP against GLPK on the same random
 * general-sum stage games (uniform payoffs in [0, 1), PCG32-seeded), in the
 * same run, interleaved instance by instance so that load on the machine hits
 * both alike. Prints per-solve medians in microseconds, the speedup
 * glpk/own, pivot statistics, how often the pure shortcut applied, and the
 * worst objective disagreement (a benchmark that disagrees with its oracle
 * exits 1). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "cov/ce.h"
#include "cov/cli.h"
#include "cov/glpk_ce.h"
#include "cov/moves.h"
#include "cov/rng.h"

#define BENCH_OBJ_TOL 1e-6 /* relative to max(|objective|, 1): payoffs are in [0, 1) */

typedef struct bench_args {
    int instances[2]; /* 2 and 3 drones */
    int repeats;      /* own solves timed per instance (GLPK: once) */
    uint64_t seed;
} bench_args;

static int parse_count(cov_cli *cli, const char *flag, const char *s, int lo, int *out)
{
    long v;
    if (cov_parse_int(s, lo, 1000000, &v)) {
        cov_cli_error(cli, "%s: expected an integer in %d .. 1000000, got '%s'", flag, lo, s);
        return 0;
    }
    *out = (int)v;
    return 1;
}

static int bench_one(int n, int instances, const bench_args *args,
                     cov_ce_ws *ws)
{
    int nj = (int)cov_joint_count(n);
    double *q = malloc((size_t)n * nj * sizeof *q);
    double *p = malloc((size_t)nj * sizeof *p);
    double *own = malloc((size_t)instances * args->repeats * sizeof *own);
    double *glpk = malloc((size_t)instances * sizeof *glpk);
    double *piv = malloc((size_t)instances * sizeof *piv);
    /* The same figures restricted to the instances that need pivots (the
     * pure shortcut makes the others nearly free). */
    double *own_lp = malloc((size_t)instances * sizeof *own_lp);
    double *glpk_lp = malloc((size_t)instances * sizeof *glpk_lp);
    if (!q || !p || !own || !glpk || !piv || !own_lp || !glpk_lp) {
        fprintf(stderr, "covbench ce: out of memory\n");
        free(q); free(p); free(own); free(glpk); free(piv); free(own_lp); free(glpk_lp);
        return 0;
    }
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    cov_rng rng;
    cov_rng_seed(&rng, args->seed + (uint64_t)n, COV_STREAM_EVAL);
    int bad = 0, shortcut = 0, bland = 0, nlp = 0;
    double worst = 0.0, piv_max = 0.0, deg_sum = 0.0;
    for (int t = 0; t < instances; t++) {
        for (int k = 0; k < n * nj; k++)
            q[k] = cov_rng_uniform(&rng);
        cov_lp_info info;
        cov_lp_status st = COV_LP_OPTIMAL;
        for (int r = 0; r < args->repeats; r++) {
            int64_t t0 = cov_bench_now_ns();
            st = cov_ce_solve(ws, n, q, &opt, p, &info);
            int64_t t1 = cov_bench_now_ns();
            own[t * args->repeats + r] = (double)(t1 - t0) * 1e-3;
        }
        double ref = 0.0;
        int64_t t0 = cov_bench_now_ns();
        int rc = cov_glpk_ce_solve(n, q, NULL, &ref, NULL);
        int64_t t1 = cov_bench_now_ns();
        glpk[t] = (double)(t1 - t0) * 1e-3;
        if (st != COV_LP_OPTIMAL || rc != 0) {
            fprintf(stderr, "covbench ce: %d drones, instance %d: own %s, glpk rc %d\n",
                    n, t, cov_lp_status_str(st), rc);
            bad++;
            piv[t] = 0.0;
            continue;
        }
        double scale = fabs(ref) > 1.0 ? fabs(ref) : 1.0;
        double diff = fabs(info.objective - ref) / scale;
        if (diff > worst)
            worst = diff;
        piv[t] = info.pivots;
        if (info.pivots > piv_max)
            piv_max = info.pivots;
        deg_sum += info.degenerate;
        shortcut += info.pivots == 0;
        if (info.pivots > 0) {
            own_lp[nlp] = cov_median(own + t * args->repeats, (size_t)args->repeats);
            glpk_lp[nlp++] = glpk[t];
        }
        bland += info.bland;
    }
    double own_us = cov_median(own, (size_t)instances * args->repeats);
    double glpk_us = cov_median(glpk, (size_t)instances);
    printf("ce%d_instances: %d\n", n, instances);
    printf("ce%d_own_us: %.2f\n", n, own_us);
    printf("ce%d_glpk_us: %.2f\n", n, glpk_us);
    printf("ce%d_speedup: %.1f\n", n, glpk_us / own_us);
    if (nlp > 0) {
        double o = cov_median(own_lp, (size_t)nlp), g = cov_median(glpk_lp, (size_t)nlp);
        printf("ce%d_pivoting_instances: %d\n", n, nlp);
        printf("ce%d_pivoting_own_us: %.2f\n", n, o);
        printf("ce%d_pivoting_glpk_us: %.2f\n", n, g);
        printf("ce%d_pivoting_speedup: %.1f\n", n, g / o);
    }
    printf("ce%d_pivots_median: %.0f\n", n, cov_median(piv, (size_t)instances));
    printf("ce%d_pivots_max: %.0f\n", n, piv_max);
    printf("ce%d_degenerate_mean: %.2f\n", n, deg_sum / instances);
    printf("ce%d_bland_switches: %d\n", n, bland);
    printf("ce%d_pure_shortcut_pct: %.1f\n", n, 100.0 * shortcut / instances);
    printf("ce%d_max_rel_obj_diff: %.3g\n", n, worst);
    printf("ce%d_not_optimal: %d\n", n, bad);
    free(q); free(p); free(own); free(glpk); free(piv); free(own_lp); free(glpk_lp);
    return bad == 0 && worst <= BENCH_OBJ_TOL;
}

int cov_bench_ce(int argc, char **argv)
{
    bench_args args = {{400, 100}, 5, 20240601u};
    enum { OPT_INSTANCES = 1, OPT_INSTANCES3, OPT_REPEATS, OPT_SEED };
    static const cov_cli_opt opts[] = {
        {"instances", COV_CLI_VALUE, OPT_INSTANCES, "N", "random 2-drone games (default 400)"},
        {"instances3", COV_CLI_VALUE, OPT_INSTANCES3, "N",
         "random 3-drone games (default 100, 0: none)"},
        {"repeats", COV_CLI_VALUE, OPT_REPEATS, "R", "own solves timed per game (default 5)"},
        {"seed", COV_CLI_VALUE, OPT_SEED, "S", "seed of the games (default 20240601)"},
        {0},
    };
    static const cov_cli_spec spec = {
        .prog = "covbench ce",
        .synopsis = "covbench ce [--instances N] [--instances3 N] [--repeats R] [--seed S]",
        .about = "N random 2-drone and 3-drone general-sum games, uniform payoffs in [0, 1):\n"
                 "the own LP's solves timed R times each, GLPK's once each (its figure\n"
                 "includes building the problem); then a whole training decision.\n",
        .opts = opts,
        .footer = "Exit status: 0 ok, 1 a solve disagreed with GLPK or failed, 2 bad input.\n",
    };
    cov_cli cli;
    char *v;
    int seed;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            return cov_cli_error(&cli, "unexpected argument '%s'", v);
        case OPT_INSTANCES:
            if (!parse_count(&cli, "--instances", v, 1, &args.instances[0]))
                return 2;
            break;
        case OPT_INSTANCES3:
            if (!parse_count(&cli, "--instances3", v, 0, &args.instances[1]))
                return 2;
            break;
        case OPT_REPEATS:
            if (!parse_count(&cli, "--repeats", v, 1, &args.repeats))
                return 2;
            break;
        case OPT_SEED:
            if (!parse_count(&cli, "--seed", v, 0, &seed))
                return 2;
            args.seed = (uint64_t)seed;
            break;
        }
    }
    cov_ce_ws *ws = malloc(sizeof *ws);
    if (!ws) {
        fprintf(stderr, "covbench ce: out of memory\n");
        return 1;
    }
    printf("ce_seed: %llu\n", (unsigned long long)args.seed);
    int ok = bench_one(2, args.instances[0], &args, ws);
    if (args.instances[1] > 0 && COV_MAX_DRONES >= 3)
        ok &= bench_one(3, args.instances[1], &args, ws);
    free(ws);
    ok &= cov_bench_decision();
    return ok ? 0 : 1;
}
