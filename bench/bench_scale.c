/* covbench scale: method = improved as the team grows. For each team size,
 * one env step of training (Algorithm 1's step: the team's decision on the
 * coordination graph, the world's step, every TD error and update) on a
 * 32 x 32 x 4 grid with a 45 degree camera, the greedy decision alone, the
 * coordination graph's size, and one drone's memory. The field is n
 * footprints of 5 x 5 cells (altitude 2) on a lattice 8 cells apart: it
 * needs every drone of the team. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"
#include "cov/agents.h"
#include "cov/cli.h"
#include "cov/config.h"
#include "cov/episodes.h"
#include "cov/teamstep.h"

enum { SCALE_NX = 32, SCALE_NY = 32, SCALE_NZ = 4, SCALE_MAX_TEAMS = 8 };

/* The field of n footprints (n <= 16) into dir/field-N.csv; 0 on success. */
static int write_field(const char *path, int n)
{
    static uint8_t f[SCALE_NX][SCALE_NY];
    memset(f, 0, sizeof f);
    /* lattice points 8 apart, centres at 3, 11, 19, 27; the order spreads
     * a small team over the grid (corners first) */
    static const int order[16][2] = {{0, 0}, {3, 3}, {0, 3}, {3, 0}, {1, 1}, {2, 2}, {1, 2}, {2, 1},
                                     {0, 1}, {0, 2}, {3, 1}, {3, 2}, {1, 0}, {2, 0}, {1, 3}, {2, 3}};
    for (int d = 0; d < n; d++) {
        const int cx = 3 + 8 * order[d][0], cy = 3 + 8 * order[d][1];
        for (int x = cx - 2; x <= cx + 2; x++)
            for (int y = cy - 2; y <= cy + 2; y++)
                f[x][y] = 1;
    }
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    fprintf(fp, "# covbench scale: %d footprints of 5 x 5 cells at 45 degrees, altitude 2\n", n);
    for (int x = 0; x < SCALE_NX; x++)
        for (int y = 0; y < SCALE_NY; y++)
            fprintf(fp, "%d%c", f[x][y], y + 1 < SCALE_NY ? ',' : '\n');
    return fclose(fp) ? -1 : 0;
}

static int write_ini(const char *path, const char *field, int n)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    fprintf(fp,
            "[experiment]\nname = scale-n%d\nepisodes = 1000000\nseed = 1\n"
            "[world]\nsize_x = %d\nsize_y = %d\nsize_z = %d\ndrones = %d\nfov_deg = 45\n"
            "field = %s\nmax_steps = 200\n"
            "[learning]\nmethod = improved\ngamma = 0.95\nreward = global\n"
            "[improved]\nalpha = 0.2\ntiles = %d\n",
            n, SCALE_NX, SCALE_NY, SCALE_NZ, n, field, COV_IMP_LEVELS - 1 < 3 ? COV_IMP_LEVELS - 1 : 3);
    return fclose(fp) ? -1 : 0;
}

typedef struct scale_result {
    double step_us, decide_us, edges, mem;
    int ok;
} scale_result;

/* One team under way: its configuration, world side and agents. */
typedef struct scale_team {
    int n;
    cov_config c;
    cov_episodes E;
    cov_agent *ag;
    cov_state *st; /* states training visited (the decisions' inputs) */
    int collected;
    double *t_step, *t_decide;
} scale_team;

static void team_fini(scale_team *T)
{
    for (int i = 0; T->ag && i < T->n; i++)
        cov_agent_free(&T->ag[i]);
    free(T->ag);
    free(T->st);
    free(T->t_step);
    free(T->t_decide);
    cov_phases_fini(&T->E.P);
}

/* Steps of training for team T; the states visited into T->st while it has
 * room. 0, or -1 after a message. */
static int team_steps(scale_team *T, int len, int keep)
{
    cov_error e;
    cov_episodes *E = &T->E;
    for (int k = 0; k < len; k++) {
        if (E->t == 0 || cov_episodes_over(E)) {
            if (E->t > 0) {
                cov_episode_info info;
                cov_episodes_end(E, &info);
            }
            if (cov_episodes_begin(E, &e)) {
                fprintf(stderr, "covbench scale: %s\n", e.msg);
                return -1;
            }
        }
        if (keep && T->collected < keep)
            T->st[T->collected++] = E->s;
        cov_team_step s1;
        if (cov_team_step_run(E, T->ag, &s1, &e)) {
            fprintf(stderr, "covbench scale: %s\n", e.msg);
            return -1;
        }
    }
    return 0;
}

static int team_init(scale_team *T, const char *dir, int n, int steps, int repeats,
                     scale_result *res)
{
    char field[1100], ini[1100];
    memset(T, 0, sizeof *T);
    T->n = n;
    snprintf(field, sizeof field, "%s/field-%d.csv", dir, n);
    snprintf(ini, sizeof ini, "%s/scale-%d.ini", dir, n);
    if (write_field(field, n) || write_ini(ini, field, n)) {
        fprintf(stderr, "covbench scale: cannot write %s\n", ini);
        return -1;
    }
    cov_error e;
    cov_overrides o;
    memset(&o, 0, sizeof o);
    if (cov_config_load(&T->c, ini, &o, &e)) {
        fprintf(stderr, "covbench scale: %s\n", e.msg);
        return -1;
    }
    T->E.c = &T->c;
    cov_rng_seed(&T->E.starts, T->c.seed, COV_STREAM_STARTS);
    if (cov_phases_init(&T->E.P, &T->c, 0, &e)) { /* no oracle: the step alone */
        fprintf(stderr, "covbench scale: %s\n", e.msg);
        return -1;
    }
    T->E.team = 1;
    T->ag = calloc((size_t)n, sizeof *T->ag);
    T->st = calloc((size_t)steps, sizeof *T->st);
    T->t_step = calloc((size_t)repeats, sizeof(double));
    T->t_decide = calloc((size_t)repeats, sizeof(double));
    if (!T->ag || !T->st || !T->t_step || !T->t_decide)
        return -1;
    cov_agent_params p;
    for (int i = 0; i < n; i++) {
        cov_agent_params_from(&T->c, i, &p);
        if (cov_agent_new(&T->ag[i], &p) != COV_AGENT_OK) {
            fprintf(stderr, "covbench scale: %d drones: agent parameters rejected\n", n);
            return -1;
        }
    }
    cov_agent_params_from(&T->c, 0, &p);
    res->mem = (double)cov_agent_mem_size(&p) + (double)sizeof(cov_agent);
    /* warm-up: exploration, the states the decisions are timed on */
    return team_steps(T, steps, steps);
}

/* One repeat of team T: `steps` env steps, then the greedy decision on
 * every state collected. */
static int team_repeat(scale_team *T, int r, int steps)
{
    int64_t t0 = cov_bench_now_ns();
    if (team_steps(T, steps, 0))
        return -1;
    T->t_step[r] = (double)(cov_bench_now_ns() - t0) * 1e-3 / steps;
    cov_rng rng;
    cov_rng_seed(&rng, 7, COV_STREAM_EVAL);
    t0 = cov_bench_now_ns();
    for (int k = 0; k < T->collected; k++) {
        cov_decision d;
        cov_agent_decide(&T->ag[0], &T->st[k], 0.0, &rng, &d);
    }
    T->t_decide[r] = (double)(cov_bench_now_ns() - t0) * 1e-3 / T->collected;
    return 0;
}

int cov_bench_scale(int argc, char **argv)
{
    enum { O_DRONES = 1, O_STEPS, O_REPEATS };
    static const cov_cli_opt opts[] = {
        {"drones", COV_CLI_VALUE, O_DRONES, "LIST", "team sizes, comma separated (default 2,4,8,16)"},
        {"steps", COV_CLI_VALUE, O_STEPS, "N", "env steps per repeat and team (default 2000)"},
        {"repeats", COV_CLI_VALUE, O_REPEATS, "R", "repeats, interleaved over the teams; figures are\ntheir medians (default 7)"},
        {0},
    };
    static const cov_cli_spec spec = {
        .prog = "covbench scale",
        .synopsis = "covbench scale [--drones LIST] [--steps N] [--repeats R]",
        .about = "method = improved as the team grows, on a 32 x 32 x 4 grid with a 45 degree\n"
                 "camera and a field of one 5 x 5 footprint per drone: one env step of\n"
                 "training (scale_step_us_nN: decision, world step, TD errors, updates), the\n"
                 "greedy decision alone (scale_decide_us_nN), the coordination graph's mean\n"
                 "edges (scale_graph_edges_nN), one drone's memory (scale_agent_bytes_nN:\n"
                 "sizeof(cov_agent) + cov_agent_mem_size), and the ratios to the smallest\n"
                 "team. One core; medians of the repeats.\n",
        .opts = opts,
        .footer = "Exit status: 0 ok, 1 the benchmark failed, 2 bad input.\n",
    };
    int teams[SCALE_MAX_TEAMS] = {2, 4, 8, 16}, nteams = 4, steps = 2000, repeats = 7;
    cov_cli cli;
    char *arg;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case O_DRONES: {
            nteams = 0;
            for (char *s = arg; *s;) {
                char *end;
                long v = strtol(s, &end, 10);
                if (end == s || v < 1 || v > COV_MAX_DRONES || v > 16 || nteams == SCALE_MAX_TEAMS ||
                    (*end != ',' && *end != '\0'))
                    return cov_cli_error(&cli, "--drones: '%s': team sizes 1 .. %d, at most %d, "
                                         "comma separated", arg,
                                         COV_MAX_DRONES < 16 ? COV_MAX_DRONES : 16,
                                         SCALE_MAX_TEAMS);
                teams[nteams++] = (int)v;
                s = *end ? end + 1 : end;
            }
            if (nteams == 0)
                return cov_cli_error(&cli, "--drones: empty list");
            break;
        }
        case O_STEPS:
        case O_REPEATS: {
            long v;
            if (id == O_STEPS ? cov_cli_int(&cli, "--steps", arg, 10, 10000000, NULL, &v)
                              : cov_cli_int(&cli, "--repeats", arg, 1, 101, NULL, &v))
                return cli.status;
            *(id == O_STEPS ? &steps : &repeats) = (int)v;
            break;
        }
        default:
            return cov_cli_error(&cli, "unexpected argument '%s'", arg);
        }
    }
    char dir[] = "/tmp/covbench-scale-XXXXXX";
    if (!mkdtemp(dir)) {
        fprintf(stderr, "covbench scale: cannot make a temporary folder\n");
        return 1;
    }
    const double load0 = cov_bench_load_avg();
    scale_result res[SCALE_MAX_TEAMS];
    static scale_team team[SCALE_MAX_TEAMS];
    memset(res, 0, sizeof res);
    int failed = 0;
    printf("scale_world: %d x %d x %d, 45 degrees, method improved (tiles %d)\n", SCALE_NX,
           SCALE_NY, SCALE_NZ, COV_IMP_LEVELS - 1 < 3 ? COV_IMP_LEVELS - 1 : 3);
    for (int i = 0; i < nteams; i++)
        if (team_init(&team[i], dir, teams[i], steps, repeats, &res[i]))
            failed = 1;
    /* the repeats interleaved over the teams: a slower moment of a shared
     * machine falls on every team alike */
    for (int r = 0; r < repeats && !failed; r++)
        for (int i = 0; i < nteams && !failed; i++)
            if (team_repeat(&team[i], r, steps))
                failed = 1;
    for (int i = 0; i < nteams && !failed; i++) {
        const int n = teams[i];
        scale_team *T = &team[i];
        res[i].step_us = cov_median(T->t_step, repeats);
        res[i].decide_us = cov_median(T->t_decide, repeats);
        long edges = 0;
        for (int k = 0; k < T->collected; k++)
            edges += cov_agent_graph_edges(&T->ag[0], &T->st[k]);
        res[i].edges = (double)edges / T->collected;
        res[i].ok = 1;
        printf("scale_step_us_n%d: %.1f\n", n, res[i].step_us);
        printf("scale_decide_us_n%d: %.1f\n", n, res[i].decide_us);
        printf("scale_graph_edges_n%d: %.2f\n", n, res[i].edges);
        printf("scale_agent_bytes_n%d: %.0f\n", n, res[i].mem);
    }
    for (int i = 0; i < nteams; i++)
        team_fini(&team[i]);
    for (int i = 1; i < nteams; i++)
        if (res[0].ok && res[i].ok)
            printf("scale_step_ratio_n%d_over_n%d: %.2f\n", teams[i], teams[0],
                   res[i].step_us / res[0].step_us);
    for (int i = 0; i < nteams; i++)
        for (int j = 0; j < nteams; j++)
            if (teams[i] == 4 && teams[j] == 16 && res[i].ok && res[j].ok)
                printf("scale_step_ratio_n16_over_n4: %.2f\n", res[j].step_us / res[i].step_us);
    printf("scale_steps_per_repeat: %d\nscale_repeats: %d\n", steps, repeats);
    printf("scale_load_avg: %.2f %.2f (before, after)\n", load0, cov_bench_load_avg());
    for (int i = 0; i < nteams; i++) {
        char p[1200];
        snprintf(p, sizeof p, "%s/field-%d.csv", dir, teams[i]);
        unlink(p);
        snprintf(p, sizeof p, "%s/scale-%d.ini", dir, teams[i]);
        unlink(p);
    }
    rmdir(dir);
    return failed;
}
