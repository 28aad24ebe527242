/* covbench fields: what field = random costs on 2 drones on 7 x 7 x 4 at 30
 * degrees (experiment 1's world, method = improved): one field's draw, its
 * oracle (cov_optimal_init_field: the exact table), and the share of a whole
 * covtrain run that goes to them (every training episode's field and every
 * evaluation pair's, against the run's wall time). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "cov/cli.h"
#include "cov/fieldgen.h"
#include "cov/trainer.h"

static const cov_cli_opt opts[] = {
    {"fields", COV_CLI_VALUE, 1, "N", "fields drawn and timed (default 500)"},
    {"episodes", COV_CLI_VALUE, 2, "N", "episodes of the timed covtrain run (default 5000)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covbench fields",
    .synopsis = "covbench fields [--fields N] [--episodes N]",
    .about = "field = random on 2 drones on 7 x 7 x 4 at 30 degrees: a field's draw and\n"
             "its oracle (medians and worst over N fields), and their share of a covtrain\n"
             "run of experiment 1 with --field random --method improved.\n",
    .opts = opts,
};

static int cmp_d(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int cov_bench_fields(int argc, char **argv)
{
    long nf = 500, episodes = 5000;
    char *v;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        if (id == COV_CLI_ARG)
            return cov_cli_error(&cli, "unexpected argument '%s'", v);
        if (cov_cli_int(&cli, id == 1 ? "--fields" : "--episodes", v, 1, 100000000, NULL,
                        id == 1 ? &nf : &episodes))
            return 2;
    }
    static cov_config c;
    static cov_world w;
    cov_overrides ov = {0};
    cov_error e;
    char path[1024];
    snprintf(path, sizeof path, "%s/experiments/exp1-baseline.ini", COV_SOURCE_DIR);
    char eps[32];
    snprintf(eps, sizeof eps, "%ld", episodes);
    if (cov_overrides_add(&ov, "world.field", "random", &e) ||
        cov_overrides_add(&ov, "learning.method", "improved", &e) ||
        cov_overrides_add(&ov, "experiment.episodes", eps, &e) ||
        cov_config_load(&c, path, &ov, &e) || cov_config_world(&c, 0, &w, &e)) {
        fprintf(stderr, "covbench fields: %s\n", e.msg);
        return 1;
    }
    double *draw = malloc((size_t)nf * sizeof *draw), *orc = malloc((size_t)nf * sizeof *orc);
    double *bfs = malloc((size_t)nf * sizeof *bfs);
    if (!draw || !orc) {
        free(draw);
        free(orc);
        return 1;
    }
    cov_rng rng;
    cov_rng_seed(&rng, 1, COV_STREAM_STARTS);
    long tables = 0;
    for (long k = 0; k < nf; k++) {
        cov_fieldgen_out f;
        int64_t t0 = cov_bench_now_ns();
        (void)cov_fieldgen_draw(&w, &c.fields, &rng, &f);
        (void)cov_world_set_foi(&w, f.cell);
        int64_t t1 = cov_bench_now_ns();
        cov_optimal o;
        if (cov_optimal_init_field(&o, &w, &e)) {
            fprintf(stderr, "covbench fields: %s\n", e.msg);
            return 1;
        }
        int64_t t2 = cov_bench_now_ns();
        tables += o.mode == COV_OPTIMAL_TABLE;
        cov_state st;
        cov_reset(&w, &st, &rng);
        const int want = cov_optimal_of(&o, &st);
        cov_optimal_free(&o);
        int64_t t3 = cov_bench_now_ns();
        const uint64_t ns = cov_oracle_states(&w, COV_OPTIMAL_FIELD_STATES);
        uint32_t *q = malloc(ns * sizeof *q);
        uint64_t *seen = malloc((ns + 63) / 64 * 8);
        const int got = cov_oracle_bfs(&w, &st, q, seen, ns);
        free(q);
        free(seen);
        bfs[k] = (double)(cov_bench_now_ns() - t3) * 1e-3;
        if (got != want) {
            fprintf(stderr, "covbench fields: the BFS says %d, the table %d\n", got, want);
            return 1;
        }
        draw[k] = (double)(t1 - t0) * 1e-3;
        orc[k] = (double)(t2 - t1) * 1e-3;
    }
    qsort(draw, (size_t)nf, sizeof *draw, cmp_d);
    qsort(orc, (size_t)nf, sizeof *orc, cmp_d);
    qsort(bfs, (size_t)nf, sizeof *bfs, cmp_d);
    const double draw_med = draw[nf / 2], orc_med = orc[nf / 2];
    printf("fields_world: 2 drones, 7 x 7 x 4, 30 degrees, parts %d .. %d, altitudes %d .. %d\n",
           c.fields.parts_min, c.fields.parts_max, c.fields.alt_min, c.fields.alt_max);
    printf("fields_draw_us: %.1f (worst %.1f, %ld fields)\n", draw_med, draw[nf - 1], nf);
    printf("fields_oracle_us: %.1f (worst %.1f; exact tables: %ld of %ld)\n", orc_med,
           orc[nf - 1], tables, nf);
    /* what a forward search from the one start would cost instead (the same values) */
    printf("fields_bfs_us: %.1f (worst %.1f; a forward BFS from one start)\n", bfs[nf / 2],
           bfs[nf - 1]);
    free(draw);
    free(orc);
    free(bfs);
    /* a whole run: its fields are the training episodes' and the evaluation's
     * pairs (the same every evaluation: their oracles built once) */
    long evals = 0;
    for (int k = 1; k <= c.episodes; k++)
        evals += cov_eval_due(&c, k);
    const long fields = c.episodes + c.eval_starts;
    cov_train_result res;
    if (cov_bench_train(&c, NULL, &res, &e)) {
        fprintf(stderr, "covbench fields: %s\n", e.msg);
        return 1;
    }
    /* the run's own fields again, as its episodes drew them (the cache of
     * recent fields' tables included), and the evaluation's pairs once */
    static cov_phases P;
    if (cov_phases_init(&P, &c, 1, &e)) {
        fprintf(stderr, "covbench fields: %s\n", e.msg);
        return 1;
    }
    cov_rng starts;
    cov_rng_seed(&starts, c.seed, COV_STREAM_STARTS);
    int64_t t0 = cov_bench_now_ns();
    for (int k = 0; k < c.episodes; k++) {
        cov_fieldgen_out f;
        cov_state s;
        if (cov_phases_draw(&P, &c, 0, &starts, &f, &e)) {
            fprintf(stderr, "covbench fields: %s\n", e.msg);
            return 1;
        }
        cov_reset(P.world[0], &s, &starts);
    }
    const double spent = (double)(cov_bench_now_ns() - t0) * 1e-9 +
                         (double)c.eval_starts * (draw_med + orc_med) * 1e-6;
    cov_phases_fini(&P);
    printf("fields_run_wall_s: %.2f (%d episodes, %.0f%% greedy success at the end)\n",
           res.wall_s, c.episodes, 100.0 * res.eval_rate[1]);
    printf("fields_run_fields: %ld (%d training episodes, %d evaluation pairs; %ld "
           "evaluations)\n", fields, c.episodes, c.eval_starts, evals);
    printf("fields_run_share: %.1f%% (%.2f s: the run's fields drawn and solved again)\n",
           res.wall_s > 0 ? 100.0 * spent / res.wall_s : 0.0, spent);
    return 0;
}
