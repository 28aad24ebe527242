/* covsim: the simulator's command-line front end.
 *   covsim check CONFIG [options]   validate a configuration, print the world
 *   covsim run CONFIG [options]     the simulator node of a multi-process run
 *   covsim fields CONFIG [options]  write a random-field run's fields as CSV files
 * Exit status: 0 ok, 1 a field cannot be covered / the run failed, 2 bad input. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "cov/cli.h"
#include "cov/config.h"
#include "cov/learn.h"
#include "cov/node.h"
#include "cov/sim.h"

static const cov_cli_spec top_spec = {
    .prog = "covsim",
    .synopsis = "covsim check CONFIG [overrides] [--starts N]\n"
                "covsim run CONFIG [overrides] [--lcm-url URL] [node options]\n"
                "covsim fields CONFIG [overrides] --count N --out DIR",
    .about = "check  validates CONFIG and prints the world of each phase (before and\n"
             "       after the change): the grid, the field of interest, the camera\n"
             "       footprint per altitude, whether the field can be covered with no\n"
             "       overlap, the oracle (an exact table, a search per start, or a\n"
             "       lower bound) and the distribution of optimal episode lengths over\n"
             "       N random starts (default 1000).\n"
             "\n"
             "run    the simulator node: publishes the state on COV_STATE, waits for\n"
             "       every drone's action (covagent --id I), applies them with the\n"
             "       priority rule and publishes COV_EPISODE summaries.\n"
             "\n"
             "fields writes the random fields (field = random) of a training run's\n"
             "       first N episodes as CSV field files.\n"
             "\n"
             "The options of each: covsim check --help, covsim run --help,\n"
             "covsim fields --help.\n",
    .footer = "Exit status: 0 ok, 1 a field cannot be covered or the run failed, 2 bad\n"
              "input, 130 interrupted.\n",
};

enum { OPT_STARTS = 1 };

static const cov_cli_opt check_opts[] = {
    {"starts", COV_CLI_VALUE, OPT_STARTS, "N",
     "random starts for the optimal lengths (default 1000)"},
    {0},
};

static const cov_cli_spec check_spec = {
    .prog = "covsim check",
    .synopsis = "covsim check CONFIG [overrides] [--starts N]",
    .about = "Validates CONFIG and prints the world of each phase (before and after the\n"
             "change): the grid, the field of interest, the camera footprint per\n"
             "altitude, whether the field can be covered with no overlap, the oracle (an\n"
             "exact table, a search per start exact within its budget, or a lower bound\n"
             "for every start) and the distribution of optimal episode lengths over N\n"
             "random starts (how many exact, how many lower bounds).\n",
    .opts = check_opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 a field cannot be covered, 2 bad input.\n",
};

enum { OPT_COUNT = 1, OPT_OUT };

static const cov_cli_opt fields_opts[] = {
    {"count", COV_CLI_VALUE, OPT_COUNT, "N", "fields to write, 1 .. 1000000 (required)"},
    {"out", COV_CLI_VALUE, OPT_OUT, "DIR",
     "where field-0001.csv .. go (made if missing; an\nexisting file is never replaced)"},
    {0},
};

static const cov_cli_spec fields_spec = {
    .prog = "covsim fields",
    .synopsis = "covsim fields CONFIG [overrides] --count N --out DIR",
    .about = "Writes the fields of interest a training run of CONFIG draws (field =\n"
             "random, docs/config.md): DIR/field-0001.csv is the field of the run's\n"
             "first episode with a random field (episode 0 with [world] field = random),\n"
             "field-0002.csv the next one's, and so on: the start stream (seed\n"
             "experiment.seed, --seed S) replayed as covtrain and covsim draw it, each\n"
             "episode's field and then its start. Each file is a field file (--field\n"
             "DIR/field-0001.csv reads it), its first line a comment naming the episode\n"
             "and the CRC-32 that episode's log message names (random-CRC).\n",
    .opts = fields_opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 a file could not be written, 2 bad input (a file\n"
              "already there included).\n",
};

enum { OPT_JOURNAL = 1, OPT_CHECKPOINT_EVERY };

static const cov_cli_opt run_opts[] = {
    {"journal", COV_CLI_VALUE, OPT_JOURNAL, "FILE",
     "append every episode summary to the LCM log FILE before\npublishing it (covrun: "
     "DIR/episodes.lcm, from which\ncovrun --resume publishes again what its log lacks)"},
    {"checkpoint-every", COV_CLI_VALUE, OPT_CHECKPOINT_EVERY, "N",
     "drone 0's checkpoint period: the journal is made\ndurable (fsync) at those boundaries "
     "and at the end\n(default 50; 0: at the end only)"},
    {0},
};

static const cov_cli_spec run_spec = {
    .prog = "covsim run",
    .synopsis = "covsim run CONFIG [overrides] [--journal FILE [--checkpoint-every N]]\n"
                "       [--lcm-url URL] [node options]",
    .about = "The simulator node of a multi-process run (covrun starts it): publishes the\n"
             "state on COV_STATE, waits for every drone's action (covagent --id I),\n"
             "applies them with the priority rule and publishes COV_EPISODE summaries.\n"
             "Every process of a run needs the same CONFIG and overrides.\n",
    .opts = run_opts,
    .shared = cov_node_cli_opts,
    .shared_title = "node options",
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 the run failed, 2 bad input, 130 interrupted.\n",
};

static void print_field(const cov_world *w)
{
    printf("  field (rows x, columns y; # = cell of interest):\n");
    printf("      y ");
    for (int y = 0; y < w->ny; y++)
        printf("%d", y % 10);
    printf("\n");
    for (int x = 0; x < w->nx; x++) {
        printf("   x %2d ", x);
        for (int y = 0; y < w->ny; y++) {
            int i = x * w->ny + y;
            printf("%c", (w->foi.w[i >> 6] >> (i & 63)) & 1 ? '#' : '.');
        }
        printf("\n");
    }
}

static int cmp_int(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}

/* Prints the phase; returns 1 if its field can be covered. */
static int check_phase(const cov_config *c, int p, int starts, cov_error *e, int *bad)
{
    static cov_world w;
    if (cov_config_world(c, p, &w, e)) {
        *bad = 1;
        return 0;
    }
    const cov_phase *ph = &c->phase[p];
    if (ph->random) {
        printf("phase %d: field: random, a new one every episode: %d .. %d disjoint "
               "footprints at altitudes %d .. %d, the other drones clear of them (covsim "
               "fields writes them)\n", p, c->fields.parts_min, c->fields.parts_max,
               c->fields.alt_min, c->fields.alt_max);
        printf("  camera half-angle: %g deg\n", w.fov_deg);
        printf("  footprint by altitude:");
        for (int z = 1; z < w.nz; z++)
            printf(" z=%d: %dx%d", z, 2 * w.half[z] + 1, 2 * w.half[z] + 1);
        printf("\n  oracle: per field, %s\n",
               cov_oracle_states(&w, COV_OPTIMAL_FIELD_STATES)
                   ? "an exact distance table"
                   : "an admissible LOWER BOUND (not exact) for every start");
        return 1; /* every drawn field is coverable (cov_fieldgen_check passed) */
    }
    if (c->change_episode < 0)
        printf("phase 0 (all %d episodes)\n", c->episodes);
    else if (p == 0)
        printf("phase 0 (episodes 0 .. %d)\n", c->change_episode - 1);
    else if (c->change_episode < c->episodes)
        printf("phase 1 (episodes %d .. %d, after the change)\n", c->change_episode,
               c->episodes - 1);
    else
        printf("phase 1 (from episode %d, after the change: beyond this run's %d episodes)\n",
               c->change_episode, c->episodes);
    printf("  field: %s (%s, %d x %d CSV), %d cells of interest\n", ph->field.name,
           ph->field.path, ph->field.rows, ph->field.cols, w.foi_cells);
    printf("  camera half-angle: %g deg\n", w.fov_deg);
    print_field(&w);
    printf("  footprint by altitude:");
    for (int z = 1; z < w.nz; z++)
        printf(" z=%d: %dx%d", z, 2 * w.half[z] + 1, 2 * w.half[z] + 1);
    printf(" (clipped at the grid's edge)\n");

    cov_optimal o;
    if (cov_optimal_init(&o, &w, e)) {
        *bad = 1;
        return 0;
    }
    int coverable = 1;
    if (o.status == COV_ORACLE_NO_SUCCESS) {
        printf("  coverable: NO: no placement of %d drones sees every cell of interest "
               "without overlap\n", w.n);
        coverable = 0;
    } else {
        if (o.mode == COV_OPTIMAL_TABLE || o.nsets > 0)
            printf("  coverable: yes\n");
        else
            printf("  coverable: unknown (the search for a success state gave up after %lld "
                   "steps)\n", (long long)COV_OPTIMAL_SETS_BUDGET);
        if (o.mode == COV_OPTIMAL_TABLE)
            printf("  oracle: exact: distance table of %llu joint states, largest distance %d\n",
                   (unsigned long long)o.nstates, o.status);
        else if (o.mode == COV_OPTIMAL_SEARCH)
            printf("  oracle: A* per start over the move rule, at most %d expansions (%lld "
                   "success sets): exact within them, else an admissible LOWER BOUND\n",
                   COV_OPTIMAL_EXPANSIONS, (long long)o.nsets);
        else if (o.sets_status == COV_SETS_MORE)
            printf("  oracle: LOWER BOUND (not exact) for every start: more than %d success "
                   "sets, so no search per start; the drones' reach of every field cell and "
                   "of %d cells that need drones of their own\n", COV_OPTIMAL_SETS_MAX,
                   o.lb->nkeys);
        else
            printf("  oracle: LOWER BOUND (not exact) for every start: the success sets not "
                   "listed within %lld steps, so no search per start; the drones' reach of "
                   "every field cell and of %d cells that need drones of their own\n",
                   (long long)COV_OPTIMAL_SETS_BUDGET, o.lb->nkeys);
        int *d = malloc((size_t)starts * sizeof *d);
        cov_rng rng;
        cov_rng_seed(&rng, c->seed, COV_STREAM_STARTS);
        int unreachable = 0, nd = 0, bounds = 0;
        for (int k = 0; k < starts; k++) {
            cov_state s;
            cov_reset(&w, &s, &rng);
            int exact;
            int v = cov_optimal_get(&o, &s, &exact);
            if (v < 0) {
                unreachable++;
            } else {
                d[nd++] = v;
                bounds += !exact;
            }
        }
        if (nd > 0) {
            qsort(d, (size_t)nd, sizeof *d, cmp_int);
            double mean = 0;
            for (int k = 0; k < nd; k++)
                mean += d[k];
            mean /= nd;
            printf("  optimal episode length over %d random starts (seed %llu): min %d, "
                   "median %d, mean %.2f, max %d\n", starts,
                   (unsigned long long)c->seed, d[0], d[nd / 2], mean, d[nd - 1]);
            printf("  histogram (steps: starts):");
            for (int k = 0; k < nd;) {
                int j = k;
                while (j < nd && d[j] == d[k])
                    j++;
                printf(" %d: %d", d[k], j - k);
                k = j;
            }
            printf("\n");
            if (o.mode != COV_OPTIMAL_TABLE)
                printf("  of which exact: %d, lower bounds: %d\n", nd - bounds, bounds);
        }
        if (unreachable)
            printf("  starts from which no success state is reachable: %d\n", unreachable);
        free(d);
    }
    cov_optimal_free(&o);
    return coverable;
}

static int cmd_check(int argc, char **argv)
{
    const char *path = NULL;
    char *v;
    static cov_overrides ov;
    cov_error e;
    long starts = 1000;
    cov_cli cli;
    cov_cli_init(&cli, &check_spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_STARTS:
            if (cov_cli_int(&cli, "--starts", v, 1, 1000000, NULL, &starts))
                return 2;
            break;
        }
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    static cov_config c;
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        return 2;
    }
    printf("config: %s (experiment %s)\n", c.path, c.name);
    printf("grid: %d x %d x %d (ground z = 0, altitudes 1 .. %d), drones: %d, "
           "max steps: %d, episodes: %d\n",
           c.nx, c.ny, c.nz, c.nz - 1, c.drones, c.max_steps, c.episodes);
    int ok = 1, bad = 0;
    int phases = c.change_episode >= 0 ? 2 : 1;
    for (int p = 0; p < phases && !bad; p++)
        ok &= check_phase(&c, p, (int)starts, &e, &bad);
    if (bad) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        return 2;
    }
    if (!ok) {
        fprintf(stderr, "covsim: %s: a field of interest cannot be covered\n", path);
        return 1;
    }
    return 0;
}

/* covsim fields: the files, each written new (never over an existing one) */
typedef struct fields_ctx {
    const cov_config *c;
    const char *dir;
    int count, written, failed;
} fields_ctx;

static void field_name(char *out, size_t size, const char *dir, int k)
{
    snprintf(out, size, "%s/field-%04d.csv", dir, k);
}

static int write_field(void *ctx, int ep, const cov_fieldgen_out *f)
{
    fields_ctx *x = ctx;
    const cov_config *c = x->c;
    if (x->written >= x->count)
        return 1; /* enough */
    char path[COV_PATH_MAX + 32];
    field_name(path, sizeof path, x->dir, x->written + 1);
    FILE *fp = fopen(path, "wx");
    if (!fp) {
        fprintf(stderr, "covsim fields: %s: %s\n", path,
                errno == EEXIST ? "already exists: not replaced" : strerror(errno));
        x->failed = errno == EEXIST ? 2 : 1;
        return 1;
    }
    fprintf(fp, "# episode %d of %s, seed %llu (random-%08x: %d part(s), %d cells)\n", ep,
            c->name, (unsigned long long)c->seed,
            (unsigned)cov_field_crc(f->cell, c->nx, c->ny), f->parts, f->cells);
    for (int xr = 0; xr < c->nx; xr++)
        for (int y = 0; y < c->ny; y++)
            fprintf(fp, "%d%c", f->cell[xr * c->ny + y], y + 1 < c->ny ? ',' : '\n');
    if (fclose(fp) != 0) {
        fprintf(stderr, "covsim fields: %s: write failed\n", path);
        x->failed = 1;
        return 1;
    }
    x->written++;
    return 0;
}

static int cmd_fields(int argc, char **argv)
{
    const char *path = NULL, *out = NULL;
    char *v;
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    long count = 0;
    cov_cli cli;
    cov_cli_init(&cli, &fields_spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_COUNT:
            if (cov_cli_int(&cli, "--count", v, 1, 1000000, NULL, &count))
                return 2;
            break;
        case OPT_OUT:
            out = v;
            break;
        }
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    if (!count)
        return cov_cli_usage_error(&cli, "missing --count N");
    if (!out || !out[0])
        return cov_cli_usage_error(&cli, "missing --out DIR");
    if (strlen(out) >= COV_PATH_MAX)
        return cov_cli_error(&cli, "--out: path too long");
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        return 2;
    }
    if (!c.field_random) {
        fprintf(stderr, "covsim fields: %s: no field is random: give [world] field = random "
                "(or --field random)\n", c.path);
        return 2;
    }
    struct stat sb;
    if (stat(out, &sb) == 0 && !S_ISDIR(sb.st_mode)) {
        fprintf(stderr, "covsim fields: %s: exists and is not a directory\n", out);
        return 2;
    }
    if (mkdir(out, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "covsim fields: %s: cannot make the directory: %s\n", out,
                strerror(errno));
        return 1;
    }
    /* refused whole before anything is written */
    for (int k = 1; k <= count; k++) {
        char f[COV_PATH_MAX + 32];
        field_name(f, sizeof f, out, k);
        if (access(f, F_OK) == 0) {
            fprintf(stderr, "covsim fields: %s: already exists: not replaced (choose another "
                    "--out)\n", f);
            return 2;
        }
    }
    static cov_phases P;
    if (cov_phases_init(&P, &c, 0, &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        cov_phases_fini(&P);
        return 2;
    }
    /* the episodes that draw count fields: from episode 0 with [world] field
     * = random, from the change with [change] field = random alone */
    const int two = c.change_episode >= 0;
    long upto = c.phase[0].random ? count : (long)c.change_episode + count;
    if (two && c.phase[0].random && !c.phase[1].random && count > c.change_episode) {
        fprintf(stderr, "covsim fields: %s: only the %d episodes before the change draw a "
                "field: --count %ld is more\n", c.path, c.change_episode, count);
        cov_phases_fini(&P);
        return 2;
    }
    if (upto > 100000000L) {
        fprintf(stderr, "covsim fields: --count %ld: too many episodes\n", count);
        cov_phases_fini(&P);
        return 2;
    }
    fields_ctx x = {&c, out, (int)count, 0, 0};
    int rc = cov_fields_each(&c, &P, (int)upto, write_field, &x);
    cov_phases_fini(&P);
    if (rc < 0) {
        fprintf(stderr, "covsim fields: out of memory\n");
        return 1;
    }
    if (x.failed)
        return x.failed;
    printf("covsim fields: %d fields of %s (seed %llu) in %s\n", x.written, c.name,
           (unsigned long long)c.seed, out);
    return 0;
}

static int cmd_run(int argc, char **argv)
{
    const char *path = NULL;
    char *v;
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    cov_node_opts o;
    cov_node_default_opts(&o);
    cov_cli cli;
    cov_cli_init(&cli, &run_spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_JOURNAL:
            o.journal = v;
            break;
        case OPT_CHECKPOINT_EVERY: {
            long l;
            if (cov_cli_int(&cli, "--checkpoint-every", v, 0, 100000000, "an integer >= 0", &l))
                return 2;
            o.checkpoint_every = (int)l;
            break;
        }
        default:
            if (cov_node_take_opt(&o, id, v, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            break;
        }
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        return 2;
    }
    return cov_simnode_run(&c, &o);
}

int main(int argc, char **argv)
{
    char *cmd;
    cov_cli cli;
    cov_cli_init(&cli, &top_spec, argc, argv, NULL);
    int id = cov_cli_next(&cli, &cmd);
    if (id == COV_CLI_EXIT)
        return cli.status;
    if (id == COV_CLI_END)
        return cov_cli_usage_error(&cli, "missing command: check, run or fields");
    int sub_argc;
    char **sub_argv;
    cov_cli_rest(&cli, &sub_argc, &sub_argv);
    if (!strcmp(cmd, "help")) {
        cov_cli_help(&top_spec, stdout);
        return 0;
    }
    if (!strcmp(cmd, "check"))
        return cmd_check(sub_argc, sub_argv);
    if (!strcmp(cmd, "run"))
        return cmd_run(sub_argc, sub_argv);
    if (!strcmp(cmd, "fields"))
        return cmd_fields(sub_argc, sub_argv);
    return cov_cli_usage_error(&cli, "unknown command '%s'", cmd);
}
