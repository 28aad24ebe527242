/* covvectors: test vectors of the agent core for the target (Cortex-M4F).
 *
 * Trains an experiment from scratch with the simulator core and n agent
 * cores in the trainer's order of events (host/learn/trainer.c: decide on
 * every drone, step the world, rewards, every drone's TD error from its own
 * theta, every drone applies every TD error to its copies, end the step),
 * and records a window
 * of steps as a C header (format: port/include/cov/vectors.h): theta and the
 * correlation device at the window's start, then per step the states,
 * rewards, epsilon, the decision, the correlation device after it, the TD
 * errors and the theta digests after the updates; theta in full at the end.
 * The firmware replays the window with the agent core alone and must match
 * every bit.
 *
 *   covvectors CONFIG --name NAME --skip K --steps W [overrides]
 *              [--out FILE] [--check-trainer TMPDIR]
 *
 * --check-trainer also runs the real trainer (cov_train) for as many
 * episodes as this loop ran, in TMPDIR, and requires its checkpoint (every
 * theta, step count, both random streams) to equal this loop's state bit for
 * bit: the vectors then come from the trainer's own sequence of events. */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/cli.h"
#include "cov/trainer.h"
#include "cov/vectors.h"
#include "vecout.h"

#if COV_REAL_DOUBLE
#error "the target vectors are for IEEE single theta: configure with COV_REAL_DOUBLE=OFF"
#endif


typedef struct gen {
    const cov_config *c;
    cov_episodes E;          /* the world side, as the trainer plays it */
    cov_agent *ag;
    uint64_t skip, want;
    cov_vec_step *rec;
    uint64_t nrec;
    uint32_t *theta0, *theta_end;
    uint64_t digest0[COV_VEC_MAX_DRONES];
    uint64_t k0, rng_state0, rng_inc0;
    uint32_t lp0, lp_end;
    int episodes;            /* episodes run (the last one completed) */
    int explored, pure, lp, lp_not_optimal, pivots_max;
} gen;

static void snapshot(const gen *g, uint32_t *dst)
{
    int n = g->c->drones, len = cov_agent_theta_len(&g->ag[0]);
    for (int j = 0; j < n; j++)
        for (int k = 0; k < len; k++)
            dst[(size_t)j * len + k] = cov_vec_bits32(cov_agent_theta(&g->ag[j], j)[k]);
}

static int fail(const char *msg, uint64_t step)
{
    fprintf(stderr, "covvectors: internal error at step %" PRIu64 ": %s\n", step, msg);
    return -1;
}

/* Runs training until the window has been recorded and its episode ended. */
static int run(gen *g)
{
    const cov_config *c = g->c;
    const int n = c->drones;
    uint64_t k = 0; /* global step index */
    for (int ep = 0;; ep++) {
        cov_error err;
        if (cov_episodes_begin(&g->E, &err))
            return fail(err.msg, k);
        while (!cov_episodes_over(&g->E)) {
            const cov_state s = g->E.s;
            int rec = k >= g->skip && k < g->skip + g->want;
            if (k == g->skip) {
                snapshot(g, g->theta0);
                for (int j = 0; j < n; j++)
                    g->digest0[j] = cov_agent_digest(&g->ag[0], j);
            }
            /* the trainer's own step (host/learn/episode.c), recorded */
            cov_team_step ts;
            if (cov_team_step_run(&g->E, g->ag, &ts, &err))
                return fail(err.msg, k);
            if (k == g->skip) {
                /* the learning state before the window's first decision */
                g->k0 = ts.before.steps;
                g->rng_state0 = ts.before.shared.state;
                g->rng_inc0 = ts.before.shared.inc;
                g->lp0 = ts.before.lp_solves;
            }
            const double eps = ts.eps;
            const cov_decision d = ts.d;
            const cov_state s2 = g->E.s;
            const double *r = g->E.r, *delta = ts.delta;
            const int success = g->E.success;
            if (rec) {
                cov_vec_step *v = &g->rec[g->nrec++];
                memset(v, 0, sizeof *v);
                for (int i = 0; i < n; i++) {
                    v->s[i][0] = s.p[i].x;
                    v->s[i][1] = s.p[i].y;
                    v->s[i][2] = s.p[i].z;
                    v->s2[i][0] = s2.p[i].x;
                    v->s2[i][1] = s2.p[i].y;
                    v->s2[i][2] = s2.p[i].z;
                    v->reward[i] = cov_vec_bits64(r[i]);
                    v->delta[i] = cov_vec_bits64(delta[i]);
                }
                v->terminal = (uint8_t)success;
                v->explored = d.explored;
                v->used_lp = d.used_lp;
                v->lp_status = d.lp_status;
                v->joint = (int16_t)d.joint;
                v->ties = (int16_t)d.ties;
                v->eps = cov_vec_bits64(eps);
                v->rng_after = ts.after.shared.state; /* the TD updates draw nothing */
                for (int j = 0; j < n; j++) {
                    uint64_t h = cov_agent_digest(&g->ag[0], j);
                    for (int i = 1; i < n; i++)
                        if (cov_agent_digest(&g->ag[i], j) != h)
                            return fail("a replica differs from its original", k);
                    v->digest[j] = h;
                }
                g->explored += d.explored;
                g->pure += !d.explored && !d.used_lp;
                g->lp += d.used_lp;
                g->lp_not_optimal += d.used_lp && d.lp_status != COV_LP_OPTIMAL;
            }
            k++;
            if (k == g->skip + g->want) {
                snapshot(g, g->theta_end);
                g->lp_end = ts.after.lp_solves;
            }
        }
        cov_episode_info info;
        cov_episodes_end(&g->E, &info);
        if (k >= g->skip + g->want) {
            g->episodes = ep + 1;
            return 0;
        }
        if (ep + 1 >= c->episodes) {
            fprintf(stderr, "covvectors: the experiment ends (%d episodes, %" PRIu64
                    " steps) before step %" PRIu64 ": lower --skip or --steps\n",
                    c->episodes, k, g->skip + g->want);
            return -1;
        }
    }
}

/* The real trainer for g->episodes episodes must end in this loop's state. */
static int check_trainer(const gen *g, const char *tmpdir)
{
    cov_config c2 = *g->c;
    c2.episodes = g->episodes;
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = tmpdir;
    o.force = 1;
    o.quiet = 1;
    o.checkpoint_every = 0;
    cov_train_result res;
    cov_error e;
    if (cov_train(&c2, &o, &res, &e)) {
        fprintf(stderr, "covvectors: --check-trainer: %s\n", e.msg);
        return -1;
    }
    char path[COV_PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/theta.ckpt", tmpdir);
    static cov_real th[COV_MAX_DRONES][COV_THETA_MAX];
    cov_real *thp[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        thp[j] = th[j];
    cov_ckpt_state st;
    if (cov_ckpt_read(path, &st, thp, &e)) {
        fprintf(stderr, "covvectors: --check-trainer: %s\n", e.msg);
        return -1;
    }
    const cov_agent *a = &g->ag[0];
    int len = cov_agent_theta_len(a), ok = 1;
    ok &= st.theta_len == len && st.steps == a->steps && st.episodes_done == g->episodes;
    ok &= st.shared.state == a->shared.state && st.shared.inc == a->shared.inc;
    ok &= st.starts.state == g->E.starts.state && st.starts.inc == g->E.starts.inc;
    ok &= st.lp_solves == a->lp_solves;
    for (int j = 0; ok && j < g->c->drones; j++)
        ok &= memcmp(th[j], cov_agent_theta(&g->ag[j], j), (size_t)len * sizeof(cov_real)) == 0;
    if (!ok) {
        fprintf(stderr, "covvectors: --check-trainer: cov_train after %d episodes (%" PRIu64
                " steps) does not end in this program's state: its order of events changed; "
                "update covvectors to match host/learn/trainer.c\n", g->episodes, st.steps);
        return -1;
    }
    fprintf(stderr, "covvectors: trainer check: cov_train for %d episodes (%" PRIu64
            " steps) ends in the same theta, step count and random streams\n",
            g->episodes, st.steps);
    return 0;
}

static void write_header(FILE *f, const gen *g, const char *name, const char *ident,
                         const char *source)
{
    const cov_config *c = g->c;
    const cov_agent_params *p = &g->ag[0].p;
    int n = c->drones, len = cov_agent_theta_len(&g->ag[0]);
    fprintf(f, "/* Generated by covvectors (port/host/covvectors.c): do not edit.\n"
               " * Regenerate: port/vectors/regenerate.sh BUILD_DIR (a host build).\n"
               " * Source: %s\n"
               " * Window: %" PRIu64 " steps from step %" PRIu64 " (epsilon %.4f -> %.4f);\n"
               " * decisions: %d explored, %d pure equilibrium, %d LP (%d not optimal). */\n",
            source, g->nrec, g->k0, cov_vec_dbl(g->rec[0].eps), cov_vec_dbl(g->rec[g->nrec - 1].eps),
            g->explored, g->pure, g->lp, g->lp_not_optimal);
    char guard[64];
    size_t gl = 0;
    for (; ident[gl] && gl + 1 < sizeof guard; gl++)
        guard[gl] = (char)(ident[gl] >= 'a' && ident[gl] <= 'z' ? ident[gl] - 'a' + 'A' : ident[gl]);
    guard[gl] = '\0';
    fprintf(f, "#ifndef COV_VECTORS_%s_H\n#define COV_VECTORS_%s_H\n\n", guard, guard);
    fprintf(f, "#include \"cov/vectors.h\"\n\n");
    char sym[128];
    snprintf(sym, sizeof sym, "cov_vec_%s_theta0", ident);
    vec_put_theta(f, sym, g->theta0, (size_t)n * len);
    snprintf(sym, sizeof sym, "cov_vec_%s_theta_end", ident);
    vec_put_theta(f, sym, g->theta_end, (size_t)n * len);
    fprintf(f, "static const cov_vec_step cov_vec_%s_steps[%" PRIu64 "] = {\n", ident, g->nrec);
    for (uint64_t t = 0; t < g->nrec; t++) {
        const cov_vec_step *v = &g->rec[t];
        fprintf(f, "    {{");
        vec_put_positions(f, v->s, n);
        fprintf(f, "}, {");
        vec_put_positions(f, v->s2, n);
        fprintf(f, "}, %d, %d, %d, %d, %d, %d,\n     ", v->terminal, v->explored, v->used_lp,
                v->lp_status, v->joint, v->ties);
        vec_put_hex64(f, v->eps);
        fprintf(f, ", ");
        vec_put_hex64(f, v->rng_after);
        const uint64_t *arr[3] = {v->reward, v->delta, v->digest};
        for (int a = 0; a < 3; a++) {
            fprintf(f, a == 0 ? ", " : ",\n     ");
            vec_put_hex64s(f, arr[a], n);
        }
        fprintf(f, "}%s\n", t + 1 < g->nrec ? "," : "");
    }
    fprintf(f, "};\n\n");
    fprintf(f, "static const cov_vec_run cov_vec_%s = {\n", ident);
    fprintf(f, "    \"%s\", \"%s\", COV_VEC_FORMAT,\n", name, source);
    fprintf(f, "    %d, %d, %d, %d,\n", n, p->nx, p->ny, p->nz);
    fprintf(f, "    0x%" PRIx64 "u, 0x%" PRIx64 "u, /* gamma %.17g, alpha %.17g */\n",
            cov_vec_bits64(p->gamma), cov_vec_bits64(p->alpha), p->gamma, p->alpha);
    fprintf(f, "    0x%" PRIx64 "u, 0x%" PRIx64 "u, 0x%" PRIx64 "u, /* epsilon %.17g %.17g %.17g */\n",
            cov_vec_bits64(p->eps_max), cov_vec_bits64(p->eps_min), cov_vec_bits64(p->eps_decay), p->eps_max, p->eps_min,
            p->eps_decay);
    fprintf(f, "    %" PRIu64 "u,\n", p->shared_seed);
    fprintf(f, "    0x%" PRIx64 "u, 0x%" PRIx64 "u, %d, %d, /* LP options */\n",
            cov_vec_bits64(p->lp.abs_tol), cov_vec_bits64(p->lp.rel_tol), p->lp.max_pivots, p->lp.bland_after);
    fprintf(f, "    %d, %" PRIu64 "u, 0x%" PRIx64 "u, 0x%" PRIx64 "u, %" PRIu32 "u, %" PRIu32 "u,\n",
            len, g->k0, g->rng_state0, g->rng_inc0, g->lp0, g->lp_end);
    fprintf(f, "    cov_vec_%s_theta0, cov_vec_%s_theta_end,\n    {", ident, ident);
    for (int j = 0; j < n; j++) {
        if (j)
            fprintf(f, ", ");
        vec_put_hex64(f, g->digest0[j]);
    }
    fprintf(f, "},\n    %" PRIu64 ", cov_vec_%s_steps\n};\n\n#endif\n", g->nrec, ident);
}

enum { OPT_NAME = 1, OPT_SKIP, OPT_STEPS, OPT_OUT, OPT_CHECK_TRAINER, OPT_LP };

static const cov_cli_opt opts[] = {
    {"name", COV_CLI_VALUE, OPT_NAME, "NAME", "the vectors' name: symbols cov_vec_NAME_* (required)"},
    {"skip", COV_CLI_VALUE, OPT_SKIP, "K", "training steps before the window (required)"},
    {"steps", COV_CLI_VALUE, OPT_STEPS, "W", "steps in the window, 1 .. 100000 (required)"},
    {"out", COV_CLI_VALUE, OPT_OUT, "FILE", "write the header there (default stdout)"},
    {"check-trainer", COV_CLI_VALUE, OPT_CHECK_TRAINER, "TMPDIR",
     "also run cov_train there for as many episodes and\n"
     "require its checkpoint to equal this program's state\n"
     "bit for bit"},
    {"lp", COV_CLI_FLAG, OPT_LP, NULL,
     "print this build's LP (double, or single with\n"
     "COV_LP_FLOAT) and exit: its vectors differ"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covvectors",
    .synopsis = "covvectors CONFIG --name NAME --skip K --steps W [overrides]\n"
                "           [--out FILE] [--check-trainer TMPDIR]",
    .about = "Writes the agent-core test vectors of a window of W training steps after the\n"
             "first K as a C header (port/include/cov/vectors.h) to FILE or stdout.\n",
    .opts = opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 the generation or the trainer check failed, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    const char *cfg = NULL, *name = NULL, *out = NULL, *tmpdir = NULL;
    char *v;
    long skip = -1, want = -1;
    char source[2048];
    int sl = 0;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (cfg)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            cfg = v;
            break;
        case OPT_NAME:
            if (!v[0])
                return cov_cli_error(&cli, "--name: empty name");
            name = v;
            break;
        case OPT_OUT:
            out = v;
            break;
        case OPT_CHECK_TRAINER:
            tmpdir = v;
            break;
        case OPT_LP:
            puts(COV_LP_FLOAT ? "single" : "double");
            return 0;
        case OPT_SKIP:
            if (cov_cli_int(&cli, "--skip", v, 0, 100000000, NULL, &skip))
                return 2;
            break;
        case OPT_STEPS:
            if (cov_cli_int(&cli, "--steps", v, 1, 100000, NULL, &want))
                return 2;
            break;
        }
    }
    if (!cfg)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    if (!name || skip < 0 || want < 0)
        return cov_cli_usage_error(&cli, "missing %s", !name ? "--name NAME"
                                                       : skip < 0 ? "--skip K" : "--steps W");
    int st;
    if (out && (st = cov_cli_out_file(&cli, "--out", out)))
        return st;
    if (tmpdir && (st = cov_cli_out_dir(&cli, "--check-trainer", tmpdir)))
        return st;
    /* the overrides as given, for the header's source line */
    for (int k = 0; k < ov.n && sl < (int)sizeof source; k++)
        sl += snprintf(source + sl, sizeof source - (size_t)sl, " %s", ov.item[k]);
    if (cov_config_load(&c, cfg, &ov, &e)) {
        fprintf(stderr, "covvectors: %s\n", e.msg);
        return 2;
    }
    if (c.drones > COV_VEC_MAX_DRONES) {
        fprintf(stderr, "covvectors: at most %d drones\n", COV_VEC_MAX_DRONES);
        return 2;
    }
    /* The source line names the configuration relative to the repository. */
    {
        const char *rel = strstr(cfg, "experiments/");
        char tmp[2048];
        snprintf(tmp, sizeof tmp, "%s%s", rel ? rel : cfg, sl ? source : "");
        snprintf(source, sizeof source, "%s", tmp);
    }
    char ident[64];
    size_t il = 0;
    for (const char *q = name; *q && il + 1 < sizeof ident; q++)
        ident[il++] = (char)((*q >= 'a' && *q <= 'z') || (*q >= '0' && *q <= '9') ? *q : '_');
    ident[il] = '\0';

    gen g;
    memset(&g, 0, sizeof g);
    g.c = &c;
    g.skip = (uint64_t)skip;
    g.want = (uint64_t)want;
    g.ag = calloc((size_t)c.drones, sizeof(cov_agent));
    g.rec = calloc((size_t)want, sizeof(cov_vec_step));
    g.theta0 = calloc((size_t)COV_MAX_DRONES * COV_THETA_MAX, sizeof(uint32_t));
    g.theta_end = calloc((size_t)COV_MAX_DRONES * COV_THETA_MAX, sizeof(uint32_t));
    if (!g.ag || !g.rec || !g.theta0 || !g.theta_end) {
        fprintf(stderr, "covvectors: out of memory\n");
        return 1;
    }
    if (cov_episodes_init(&g.E, &c, &e)) {
        fprintf(stderr, "covvectors: %s\n", e.msg);
        return 2;
    }
    for (int i = 0; i < c.drones; i++) {
        cov_agent_params p;
        cov_agent_params_from(&c, i, &p); /* as cov_train sets them */
        if (cov_agent_new(&g.ag[i], &p) != COV_AGENT_OK) {
            fprintf(stderr, "covvectors: agent parameters rejected\n");
            return 2;
        }
    }
    if (run(&g))
        return 1;
    if (tmpdir && check_trainer(&g, tmpdir))
        return 1;
    fprintf(stderr, "covvectors: %s: %" PRIu64 " steps from step %" PRIu64 ": %d explored, %d "
            "pure equilibrium, %d LP (%d not optimal)\n", name, g.nrec, g.k0, g.explored,
            g.pure, g.lp, g.lp_not_optimal);
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f) {
        perror(out);
        return 1;
    }
    write_header(f, &g, name, ident, source);
    if (out && fclose(f)) {
        perror(out);
        return 1;
    }
    return 0;
}
