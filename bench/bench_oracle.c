/* covbench oracle: what the optimal-length oracle (cov/optimal.h) costs per
 * world: its mode, its set-up, its cost per start, how many starts are exact,
 * the lower bound's cost and how close it comes to the exact value, and the
 * oracle's share of a whole covtrain run of the world (set-up plus every
 * training and evaluation start, over the run's wall time). Worlds: the
 * paper's (2 drones on 7x7x4), 3 drones on 7x7x4 and 7x7x3, 3 and 4 drones on
 * 6x6x3 (experiments 6 and 7), and bigger ones under bench/worlds/ (8 drones
 * on 32x32x4 at 45 degrees, 16 on 64x64x8; a build whose maxima do not hold
 * a world says so and skips it; no run of those: the oracle alone). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "cov/cli.h"
#include "cov/trainer.h"

typedef struct oracle_world {
    const char *name;
    const char *ini;            /* under COV_SOURCE_DIR */
    const char *const *over;    /* key, value, ..., NULL */
    int run;                    /* time a covtrain run of it */
    int bfs;                    /* time the per-start BFS (what the oracle did before) */
} oracle_world;

static const char *const none[] = {NULL};
static const char *const d3_744[] = {"world.drones", "3", "experiment.episodes", "2000", NULL};
static const char *const d3_743[] = {"world.size_x", "7", "world.size_y", "7", "world.size_z", "3",
                                     NULL};
static const oracle_world WORLDS[] = {
    {"exp1", "experiments/exp1-baseline.ini", none, 1, 0},
    {"d3_7x7x4", "experiments/exp1-baseline.ini", d3_744, 1, 1},
    {"d3_7x7x3", "experiments/exp6-three-drones.ini", d3_743, 1, 1},
    {"exp6", "experiments/exp6-three-drones.ini", none, 1, 0},
    {"exp7", "experiments/exp7-four-drones.ini", none, 1, 0},
    {"d3_hotspots_16x16x4", "bench/worlds/d3-hotspots.ini", none, 0, 0},
    {"d8_spill_32x32x4", "bench/worlds/d8-spill.ini", none, 0, 0},
    {"d8_hotspots_32x32x4", "bench/worlds/d8-hotspots.ini", none, 0, 0},
    {"d16_spill_64x64x8", "bench/worlds/d16-spill.ini", none, 0, 0},
    {"d16_hotspots_64x64x8", "bench/worlds/d16-hotspots.ini", none, 0, 0},
};

typedef struct bench_opts {
    int starts, runs, bfs, inits;
    const char *only;
} bench_opts;

static double ms_since(int64_t t0)
{
    return (double)(cov_bench_now_ns() - t0) * 1e-6;
}

/* The evaluation starts of a run of c (every evaluation's c->eval_starts). */
static long eval_starts(const cov_config *c)
{
    long n = 0;
    for (int k = 1; k <= c->episodes; k++)
        n += cov_eval_due(c, k);
    return n * c->eval_starts;
}

/* Median wall time of o->runs covtrain runs, with the oracle's table cache
 * in cache (a folder) or none ("": the table is built in each); -1 on a
 * failure. */
static double run_seconds(const cov_config *c, const bench_opts *o, const char *cache)
{
    double *t = malloc((size_t)o->runs * sizeof *t);
    if (!t)
        return -1;
    int ok = 1;
    for (int r = 0; r < o->runs && ok; r++) {
        cov_train_result res;
        cov_error e;
        if (cov_bench_train(c, cache, &res, &e)) {
            fprintf(stderr, "covbench oracle: %s\n", e.msg);
            ok = 0;
        } else {
            t[r] = res.wall_s;
        }
    }
    double m = ok ? cov_median(t, (size_t)o->runs) : -1;
    free(t);
    return m;
}

static int bench_world(const oracle_world *ow, const bench_opts *o)
{
    const char *n = ow->name;
    static cov_config c;
    static cov_world w;
    cov_overrides ov = {0};
    cov_error e;
    for (int k = 0; ow->over[k]; k += 2)
        if (cov_overrides_add(&ov, ow->over[k], ow->over[k + 1], &e)) {
            fprintf(stderr, "covbench oracle: %s\n", e.msg);
            return 0;
        }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", COV_SOURCE_DIR, ow->ini);
    if (cov_config_load(&c, path, &ov, &e) || cov_config_world(&c, 0, &w, &e)) {
        /* a world past this build's maxima: said, not a failure */
        printf("oracle_%s: skipped (%s)\n", n, e.msg);
        return 1;
    }
    printf("oracle_%s_world: %d drones, %d x %d x %d, %g degrees, %d field cells\n", n, w.n,
           w.nx, w.ny, w.nz, w.fov_deg, w.foi_cells);
    /* set-up, median of o->inits */
    cov_optimal opt;
    double init[9];
    const int inits = o->inits < 9 ? o->inits : 9;
    for (int r = 0; r < inits; r++) {
        int64_t t0 = cov_bench_now_ns();
        if (cov_optimal_init(&opt, &w, &e)) {
            fprintf(stderr, "covbench oracle: %s\n", e.msg);
            return 0;
        }
        init[r] = ms_since(t0);
        if (r + 1 < inits)
            cov_optimal_free(&opt);
    }
    printf("oracle_%s_mode: %s\n", n, cov_optimal_mode_str(opt.mode));
    printf("oracle_%s_init_ms: %.3f\n", n, cov_median(init, (size_t)inits));
    if (opt.status < 0) {
        printf("oracle_%s_status: %d (no success state)\n", n, opt.status);
        cov_optimal_free(&opt);
        return 1;
    }
    /* the starts of a run (its start stream) */
    const int S = o->starts;
    double *us = malloc((size_t)S * sizeof *us), *lbus = malloc((size_t)S * sizeof *lbus);
    cov_state *st = malloc((size_t)S * sizeof *st);
    int *val = malloc((size_t)S * sizeof *val), *ex = malloc((size_t)S * sizeof *ex);
    if (!us || !lbus || !st || !val || !ex) {
        fprintf(stderr, "covbench oracle: out of memory\n");
        return 0;
    }
    cov_rng rng;
    cov_rng_seed(&rng, c.seed, COV_STREAM_STARTS);
    for (int k = 0; k < S; k++)
        cov_reset(&w, &st[k], &rng);
    double expansions = 0, total[3];
    int exact = 0;
    for (int k = 0; k < S; k++) {
        int64_t t0 = cov_bench_now_ns();
        val[k] = cov_optimal_get(&opt, &st[k], &ex[k]);
        us[k] = ms_since(t0) * 1e3;
        exact += ex[k] && val[k] >= 0;
        if (opt.mode == COV_OPTIMAL_SEARCH)
            expansions += (double)opt.search.expanded;
    }
    /* the mean: every start in a row, the median of 3 such totals (a
     * machine shared with other work stretches some of them) */
    for (int r = 0; r < 3; r++) {
        int64_t t0 = cov_bench_now_ns();
        for (int k = 0; k < S; k++) {
            int x;
            if (cov_optimal_get(&opt, &st[k], &x) != val[k] || x != ex[k]) {
                fprintf(stderr, "covbench oracle: %s: start %d: another value\n", n, k);
                return 0;
            }
        }
        total[r] = ms_since(t0) * 1e3;
    }
    const double mean_us = cov_median(total, 3) / S;
    printf("oracle_%s_us_per_start: %.2f\n", n, cov_median(us, (size_t)S));
    printf("oracle_%s_us_per_start_mean: %.2f\n", n, mean_us);
    printf("oracle_%s_exact_starts: %d of %d\n", n, exact, S);
    if (opt.mode == COV_OPTIMAL_SEARCH)
        printf("oracle_%s_expansions_mean: %.1f\n", n, expansions / S);
    /* the lower bound alone (cov_lb_eval), and how close it comes */
    cov_lb *lb = malloc(sizeof *lb);
    if (!lb)
        return 0;
    cov_lb_init(lb, &w);
    double ratio = 0, gratio = 0;
    int known = 0, tight = 0, gtight = 0;
    for (int k = 0; k < S; k++) {
        int64_t t0 = cov_bench_now_ns();
        volatile int h = cov_lb_eval(lb, st[k].p, 0);
        lbus[k] = ms_since(t0) * 1e3;
        if (ex[k] && val[k] > 0) {
            known++;
            ratio += (double)h / val[k];
            tight += h == val[k];
            if (opt.nsets > 0 && opt.sets_status == COV_SETS_ALL) {
                const int g = cov_goal_bound(&w, opt.sets, opt.nsets, st[k].p, 0);
                gratio += (double)g / val[k];
                gtight += g == val[k];
            }
        }
    }
    printf("oracle_%s_bound_us_per_start: %.2f\n", n, cov_median(lbus, (size_t)S));
    if (known) {
        printf("oracle_%s_bound_over_exact_mean: %.3f\n", n, ratio / known);
        printf("oracle_%s_bound_equal_exact: %.3f\n", n, (double)tight / known);
        if (opt.nsets > 0 && opt.sets_status == COV_SETS_ALL) {
            printf("oracle_%s_goal_bound_over_exact_mean: %.3f\n", n, gratio / known);
            printf("oracle_%s_goal_bound_equal_exact: %.3f\n", n, (double)gtight / known);
        }
    }
    free(lb);
    /* before: the per-start BFS of the sim core, which the oracle ran for
     * every start of a world past the old table's budget */
    if (ow->bfs && o->bfs > 0) {
        const uint64_t N = cov_oracle_states(&w, 1ull << 32);
        uint32_t *q = malloc(N * sizeof *q);
        uint64_t *seen = malloc(((N + 63) / 64) * sizeof *seen);
        double *b = malloc((size_t)o->bfs * sizeof *b);
        if (!q || !seen || !b)
            return 0;
        for (int k = 0; k < o->bfs && k < S; k++) {
            int64_t t0 = cov_bench_now_ns();
            const int v = cov_oracle_bfs(&w, &st[k], q, seen, N);
            b[k] = ms_since(t0) * 1e-3;
            if (v != val[k]) {
                fprintf(stderr, "covbench oracle: %s: start %d: BFS %d, oracle %d\n", n, k, v,
                        val[k]);
                return 0;
            }
        }
        const int nb = o->bfs < S ? o->bfs : S;
        printf("oracle_%s_bfs_before_s_per_start: %.3f (%d starts, the same values)\n", n,
               cov_median(b, (size_t)nb), nb);
        free(q);
        free(seen);
        free(b);
    }
    /* a whole run of the world: the oracle's set-up and every start of it
     * over the run's wall time */
    if (ow->run && o->runs > 0) {
        const double rs = run_seconds(&c, o, "");
        if (rs < 0)
            return 0;
        const long evs = eval_starts(&c);
        const double starts_s = mean_us * 1e-6 * (double)(c.episodes + evs);
        const double oracle_s = cov_median(init, (size_t)inits) * 1e-3 + starts_s;
        printf("oracle_%s_run_s: %.3f (%d episodes, %ld evaluation starts, median of %d)\n", n,
               rs, c.episodes, evs, o->runs);
        printf("oracle_%s_run_share: %.3f\n", n, oracle_s / rs);
        /* a table read back from its cache file (the runs after the first
         * of a world: covtrain keeps the costly ones next to its runs) */
        if (opt.mode == COV_OPTIMAL_TABLE) {
            char dir[] = "/tmp/covbench-oracle-cache-XXXXXX";
            if (!mkdtemp(dir))
                return 0;
            double rd[9];
            int got = 0;
            for (int r = 0; r <= inits; r++) {
                int64_t t0 = cov_bench_now_ns();
                cov_optimal oc;
                if (cov_optimal_init_cached(&oc, &w, dir, &got, &e)) {
                    fprintf(stderr, "covbench oracle: %s\n", e.msg);
                    return 0;
                }
                if (r > 0) /* the first writes it */
                    rd[r - 1] = ms_since(t0);
                cov_optimal_free(&oc);
                if (r > 0 && !got) {
                    fprintf(stderr, "covbench oracle: %s: the table was not read back\n", n);
                    return 0;
                }
            }
            const double cached_ms = cov_median(rd, (size_t)inits);
            const double rc = run_seconds(&c, o, dir);
            if (rc < 0 || cov_bench_rm_rf(dir) != 0)
                return 0;
            printf("oracle_%s_cached_init_ms: %.3f\n", n, cached_ms);
            printf("oracle_%s_cached_run_s: %.3f\n", n, rc);
            printf("oracle_%s_cached_run_share: %.3f\n", n, (cached_ms * 1e-3 + starts_s) / rc);
        }
    }
    cov_optimal_free(&opt);
    free(us);
    free(lbus);
    free(st);
    free(val);
    free(ex);
    return 1;
}

int cov_bench_oracle(int argc, char **argv)
{
    enum { O_STARTS = 1, O_RUNS, O_BFS, O_ONLY, O_INITS };
    static const cov_cli_opt opts[] = {
        {"starts", COV_CLI_VALUE, O_STARTS, "N", "random starts per world (default 1000)"},
        {"runs", COV_CLI_VALUE, O_RUNS, "N", "covtrain runs per world timed (default 3; 0: none)"},
        {"bfs", COV_CLI_VALUE, O_BFS, "N",
         "starts timed with the per-start BFS of before\n(default 3; 0: none)"},
        {"inits", COV_CLI_VALUE, O_INITS, "N", "set-ups timed per world (default 3, at most 9)"},
        {"only", COV_CLI_VALUE, O_ONLY, "NAME", "one world (exp1, d3_7x7x4, ..., d16_spill_64x64x8)"},
        {0},
    };
    static const cov_cli_spec spec = {
        .prog = "covbench oracle",
        .synopsis = "covbench oracle [--starts N] [--runs N] [--bfs N] [--inits N] [--only NAME]",
        .about = "The optimal-length oracle per world: its mode (table, search, bound), set-up,\n"
                 "cost per start (median and mean), exact starts, the lower bound's cost and\n"
                 "closeness to the exact values, and its share of a covtrain run's time.\n"
                 "Worlds past this build's maxima are skipped (said).\n",
        .opts = opts,
        .footer = "Exit status: 0 ok, 1 a benchmark failed, 2 bad input.\n",
    };
    bench_opts o = {1000, 3, 3, 3, NULL};
    cov_cli cli;
    char *arg;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        long v;
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case O_STARTS:
            if (cov_cli_int(&cli, "--starts", arg, 1, 1000000, NULL, &v))
                return 2;
            o.starts = (int)v;
            break;
        case O_RUNS:
            if (cov_cli_int(&cli, "--runs", arg, 0, 100, NULL, &v))
                return 2;
            o.runs = (int)v;
            break;
        case O_BFS:
            if (cov_cli_int(&cli, "--bfs", arg, 0, 1000, NULL, &v))
                return 2;
            o.bfs = (int)v;
            break;
        case O_INITS:
            if (cov_cli_int(&cli, "--inits", arg, 1, 9, NULL, &v))
                return 2;
            o.inits = (int)v;
            break;
        case O_ONLY:
            o.only = arg;
            break;
        default:
            return cov_cli_error(&cli, "unexpected argument '%s'", arg);
        }
    }
    int found = 0;
    for (size_t k = 0; k < sizeof WORLDS / sizeof WORLDS[0]; k++) {
        if (o.only && strcmp(o.only, WORLDS[k].name))
            continue;
        found = 1;
        if (!bench_world(&WORLDS[k], &o))
            return 1;
        fflush(stdout);
    }
    if (!found)
        return cov_cli_error(&cli, "--only %s: no such world", o.only);
    return 0;
}
