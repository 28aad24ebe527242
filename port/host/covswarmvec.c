/* covswarmvec: the swarm target's test vectors (cov/swarmvec.h): trains a
 * big team with method = improved and the global reward (identical tables)
 * as the trainer does (cov_team_step_run, host/learn/team.c) for --train K
 * episodes, then records a window of --arrivals states as they arrive at
 * drone 0 (cov_team_on_state), from the next episode's first state: what
 * the drone receives and what its step produced. The window runs twice,
 * on the trained agent and on a fresh one restored from the window's
 * learning state and theta (as the firmware starts), and both must agree
 * bit for bit.
 *
 * It also measures the coordination graph's pool: the most entries one
 * greedy decision used (white-box: the graph solver's bump allocator after
 * the decision), over every decision of the training and the window, and
 * the decisions that did not fit the build's COV_GRAPH_POOL (counted by the
 * core). Printed to stderr, and the peak into the header. */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/agents.h"
#include "cov/cli.h"
#include "cov/config.h"
#include "cov/episodes.h"
#include "cov/swarmvec.h"
#include "cov/team.h"
#include "cov/teamstep.h"
#include "cov/vectors.h"
#include "vecout.h"
#include "../../agent/core/agent_impl.h" /* white-box: the graph's pool */
#include "../../agent/core/graph.h"

#if COV_REAL_DOUBLE
#error "the target vectors are for IEEE single theta: configure with COV_REAL_DOUBLE=OFF"
#endif

static int64_t pool_peak;
static uint64_t pool_hist[40]; /* decisions by the pool they used: bucket b < 2^b entries */

static void pool_note(const cov_agent *a)
{
    const graph_ws *g = a->ws->gw;
    if (!g)
        return;
    if (g->pool_used > pool_peak)
        pool_peak = g->pool_used;
    int b = 0;
    while (b < 39 && ((int64_t)1 << b) <= g->pool_used)
        b++;
    pool_hist[b]++;
}

static void images(const cov_agent *a, const cov_world *w, const cov_state *s, uint64_t out[])
{
    cov_bits b;
    memset(&b, 0, sizeof b);
    if (a->view)
        cov_seen_foi(w, s, &b);
    memset(out, 0, COV_SWARM_VEC_SEEN * sizeof out[0]);
    for (int k = 0; k < COV_SWARM_VEC_SEEN && k < COV_MAP_WORDS; k++)
        out[k] = b.w[k];
}

/* One arrival at both agents: they must agree; recorded into v. */
static int arrive(cov_agent *a, cov_agent *f, const cov_team_in *in, cov_swarm_arrival *v,
                  cov_decision *d)
{
    cov_team_out o, of;
    cov_team_on_state(a, in, &o);
    pool_note(a);
    cov_team_on_state(f, in, &of);
    const int n = a->p.n;
    v->status = (uint8_t)o.status;
    v->explored = o.d.explored;
    v->used_lp = o.d.used_lp;
    v->ties = o.d.ties;
    v->joint = o.status == COV_TEAM_DECIDED ? (int64_t)o.d.joint : -1;
    v->eps = o.status == COV_TEAM_DECIDED ? cov_vec_bits64(o.eps) : 0;
    v->rng_after = a->shared.state;
    for (int j = 0; j < n; j++)
        v->delta[j] = in->first ? 0 : cov_vec_bits64(o.delta[j]);
    v->digest = cov_agent_digest(a, 0);
    int same = o.status == of.status && a->shared.state == f->shared.state &&
               v->digest == cov_agent_digest(f, 0);
    if (o.status == COV_TEAM_DECIDED)
        same &= o.d.joint == of.d.joint && o.d.ties == of.d.ties &&
                o.d.explored == of.d.explored && o.eps == of.eps;
    for (int j = 0; j < n && !in->first; j++)
        same &= cov_vec_bits64(o.delta[j]) == cov_vec_bits64(of.delta[j]);
    if (o.status == COV_TEAM_TD_NOT_FINITE) {
        fprintf(stderr, "covswarmvec: a TD error is not finite\n");
        return -1;
    }
    if (!same) {
        fprintf(stderr, "covswarmvec: the restored agent differs from the trained one\n");
        return -1;
    }
    *d = o.d;
    return 0;
}

static const cov_cli_opt opts[] = {
    {"train", COV_CLI_VALUE, 1, "K", "training episodes before the window (required)"},
    {"arrivals", COV_CLI_VALUE, 2, "W", "states in the window, 1 .. 100000 (required)"},
    {"out", COV_CLI_VALUE, 3, "FILE", "write the header there (default stdout)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covswarmvec",
    .synopsis = "covswarmvec CONFIG --train K --arrivals W [overrides] [--out FILE]",
    .about = "Writes the swarm target's test vectors (port/include/cov/swarmvec.h): W states\n"
             "as they arrive at drone 0 after K training episodes, as a C header, and\n"
             "prints the coordination graph pool's peak over the run.\n",
    .opts = opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 the generation failed, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    const char *cfg = NULL, *out = NULL;
    char *v;
    long episodes = -1, want = -1;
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
        case 1:
            if (cov_cli_int(&cli, "--train", v, 0, 10000000, NULL, &episodes))
                return 2;
            break;
        case 2:
            if (cov_cli_int(&cli, "--arrivals", v, 1, 100000, NULL, &want))
                return 2;
            break;
        case 3:
            out = v;
            break;
        }
    }
    if (!cfg || episodes < 0 || want < 0)
        return cov_cli_usage_error(&cli, "missing %s", !cfg ? "CONFIG" : episodes < 0
                                                              ? "--train K" : "--arrivals W");
    if (cov_config_load(&c, cfg, &ov, &e)) {
        fprintf(stderr, "covswarmvec: %s\n", e.msg);
        return 2;
    }
    if (c.drones > COV_SWARM_VEC_DRONES || c.nx * c.ny > 64 * COV_SWARM_VEC_SEEN ||
        c.method != COV_METHOD_IMPROVED || c.reward != COV_REWARD_GLOBAL || c.nz > 8) {
        fprintf(stderr, "covswarmvec: the vectors hold method = improved with the global reward, "
                "at most %d drones, %d ground cells, 8 levels\n", COV_SWARM_VEC_DRONES,
                64 * COV_SWARM_VEC_SEEN);
        return 2;
    }
    const int n = c.drones;
    cov_episodes E;
    if (cov_episodes_init(&E, &c, &e)) {
        fprintf(stderr, "covswarmvec: %s\n", e.msg);
        return 2;
    }
    E.team = 1; /* identical tables: drone 0 holds every theta, as covtrain's team */
    static cov_agent ag, fresh;
    cov_agent_params p;
    cov_agent_params_from(&c, 0, &p);
    if (cov_agent_new(&ag, &p) != COV_AGENT_OK || cov_agent_new(&fresh, &p) != COV_AGENT_OK) {
        fprintf(stderr, "covswarmvec: agent parameters rejected\n");
        return 2;
    }
    /* training, as cov_train steps it */
    uint64_t steps = 0;
    for (long ep = 0; ep < episodes; ep++) {
        if (cov_episodes_begin(&E, &e)) {
            fprintf(stderr, "covswarmvec: %s\n", e.msg);
            return 1;
        }
        while (!cov_episodes_over(&E)) {
            cov_team_step ts;
            if (cov_team_step_run(&E, &ag, &ts, &e)) {
                fprintf(stderr, "covswarmvec: %s\n", e.msg);
                return 1;
            }
            pool_note(&ag);
            steps++;
        }
        cov_episode_info info;
        cov_episodes_end(&E, &info);
    }
    const int64_t train_peak = pool_peak;
    uint64_t train_hist[40];
    memcpy(train_hist, pool_hist, sizeof train_hist);
    memset(pool_hist, 0, sizeof pool_hist);
    const uint32_t train_over = ag.ws->graph_overflows;
    /* the window: a fresh agent from the learning state and theta here */
    const int len = cov_agent_theta_len(&ag);
    uint32_t *theta0 = calloc((size_t)len, sizeof *theta0);
    cov_swarm_arrival *rec = calloc((size_t)want, sizeof *rec);
    if (!theta0 || !rec) {
        fprintf(stderr, "covswarmvec: out of memory\n");
        return 1;
    }
    for (int k = 0; k < len; k++)
        theta0[k] = cov_vec_bits32(cov_agent_theta(&ag, 0)[k]);
    cov_agent_learning l0;
    cov_agent_get_learning(&ag, &l0);
    {
        const cov_real *th[COV_MAX_DRONES] = {0};
        th[0] = cov_agent_theta(&ag, 0);
        if (cov_agent_restore(&fresh, &l0, th) != COV_AGENT_OK) {
            fprintf(stderr, "covswarmvec: cov_agent_restore rejected the learning state\n");
            return 1;
        }
    }
    const uint64_t digest0 = cov_agent_digest(&ag, 0);
    int nrec = 0, greedy = 0, explored = 0, ended = 0;
    int64_t window_peak = 0;
    while (nrec < want) {
        if (cov_episodes_begin(&E, &e)) {
            fprintf(stderr, "covswarmvec: %s\n", e.msg);
            return 1;
        }
        cov_team_in in;
        cov_decision d;
        memset(&in, 0, sizeof in);
        in.half = E.w->half;
        cov_swarm_arrival *a = &rec[nrec++];
        cov_state prev = E.s;
        images(&ag, E.w, &E.s, a->seen);
        in.s = &E.s;
        in.seen = a->seen;
        in.first = 1;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < 3; k++)
                a->s[i][k] = k == 0 ? E.s.p[i].x : k == 1 ? E.s.p[i].y : E.s.p[i].z;
        a->first = 1;
        pool_peak = 0;
        if (arrive(&ag, &fresh, &in, a, &d))
            return 1;
        if (pool_peak > window_peak)
            window_peak = pool_peak;
        while (nrec < want) {
            greedy += !d.explored;
            explored += d.explored;
            prev = E.s;
            cov_episodes_step(&E, d.joint, d.used_lp, d.lp_status);
            a = &rec[nrec++];
            images(&ag, E.w, &E.s, a->seen);
            for (int i = 0; i < n; i++) {
                a->s[i][0] = E.s.p[i].x;
                a->s[i][1] = E.s.p[i].y;
                a->s[i][2] = E.s.p[i].z;
                a->reward[i] = cov_vec_bits64(E.r[i]);
            }
            a->terminal = (uint8_t)E.success;
            a->over = (uint8_t)cov_episodes_over(&E);
            memset(&in, 0, sizeof in);
            in.half = E.w->half;
            in.s = &E.s;
            in.seen = a->seen;
            in.s_prev = &prev;
            in.joint_prev = d.joint;
            in.r = E.r;
            in.terminal = a->terminal;
            in.over = a->over;
            pool_peak = 0;
            if (arrive(&ag, &fresh, &in, a, &d))
                return 1;
            if (pool_peak > window_peak)
                window_peak = pool_peak;
            if (a->over)
                break;
        }
        ended += rec[nrec - 1].over;
        cov_episode_info info;
        cov_episodes_end(&E, &info); /* a window cut mid-episode ends it here */
    }
    const int64_t peak = train_peak > window_peak ? train_peak : window_peak;
    fprintf(stderr, "covswarmvec: %ld episodes (%" PRIu64 " steps) of training, then %d arrivals "
            "(%d greedy decisions, %d explored, %d episode ends); theta %d entries\n",
            episodes, steps, nrec, greedy, explored, ended, len);
    fprintf(stderr, "covswarmvec: graph pool peak %" PRId64 " entries (training %" PRId64
            ", window %" PRId64 "); COV_GRAPH_POOL %d; decisions that did not fit it: %" PRIu32
            " (training %" PRIu32 ")\n", peak, train_peak, window_peak, COV_GRAPH_POOL,
            ag.ws->graph_overflows, train_over);

    for (int w = 0; w < 2; w++) {
        const uint64_t *h = w ? pool_hist : train_hist;
        uint64_t all = 0;
        for (int b = 0; b < 40; b++)
            all += h[b];
        fprintf(stderr, "covswarmvec: %s: %" PRIu64 " steps by the graph pool their decision used "
                "(entries):", w ? "window" : "training", all);
        for (int b = 0; b < 40; b++)
            if (h[b])
                fprintf(stderr, " <%lld: %" PRIu64, 1LL << b, h[b]);
        fprintf(stderr, "\n");
    }

    FILE *fp = out ? fopen(out, "w") : stdout;
    if (!fp) {
        perror(out);
        return 1;
    }
    const char *rel = strstr(cfg, "port/");
    fprintf(fp, "/* Generated by covswarmvec (port/host/covswarmvec.c): do not edit.\n"
                " * Regenerate: port/vectors/regenerate-swarm.sh BUILD_DIR (a host build at the\n"
                " * cortex-m7-swarm preset's maxima, the host's graph pool).\n"
                " * Source: %s, %ld training episodes (%" PRIu64 " steps), then %d arrivals:\n"
                " * %d greedy decisions, %d explored, %d episode ends. Graph pool peak: %" PRId64
                " entries. */\n", rel ? rel : cfg, episodes, steps, nrec, greedy, explored, ended,
            peak);
    fprintf(fp, "#ifndef COV_VECTORS_SWARM8_H\n#define COV_VECTORS_SWARM8_H\n\n"
                "#include \"cov/swarmvec.h\"\n\n");
    vec_put_theta(fp, "cov_swarm8_theta0", theta0, (size_t)len);
    fprintf(fp, "static const cov_swarm_arrival cov_swarm8_arrivals[%d] = {\n", nrec);
    for (int t = 0; t < nrec; t++) {
        const cov_swarm_arrival *a = &rec[t];
        fprintf(fp, "    {{");
        vec_put_positions(fp, a->s, COV_SWARM_VEC_DRONES);
        fprintf(fp, "},\n     ");
        vec_put_hex64s(fp, a->seen, COV_SWARM_VEC_SEEN);
        fprintf(fp, ",\n     ");
        vec_put_hex64s(fp, a->reward, COV_SWARM_VEC_DRONES);
        fprintf(fp, ",\n     %d, %d, %d, %d, %d, %d, %" PRId32 ", %" PRId64 ", 0x%" PRIx64
                    "u, 0x%" PRIx64 "u,\n     ", a->first, a->terminal, a->over, a->status,
                a->explored, a->used_lp, a->ties, a->joint, a->eps, a->rng_after);
        vec_put_hex64s(fp, a->delta, COV_SWARM_VEC_DRONES);
        fprintf(fp, ", 0x%" PRIx64 "u}%s\n", a->digest, t + 1 < nrec ? "," : "");
    }
    fprintf(fp, "};\n\n");
    const cov_agent_params *q = &ag.p;
    fprintf(fp, "static const cov_swarm_run cov_swarm8 = {\n");
    fprintf(fp, "    \"swarm8\", \"%s\", COV_SWARM_VEC_FORMAT,\n", rel ? rel : cfg);
    fprintf(fp, "    {.id = 0, .n = %d, .nx = %d, .ny = %d, .nz = %d,\n", q->n, q->nx, q->ny, q->nz);
    fprintf(fp, "     .gamma = %a, .alpha = %a,\n", q->gamma, q->alpha);
    fprintf(fp, "     .eps_max = %a, .eps_min = %a, .eps_decay = %a,\n", q->eps_max, q->eps_min,
            q->eps_decay);
    fprintf(fp, "     .method = %d, .eps_decay_episodes = %a, .q_init = %a,\n", q->method,
            q->eps_decay_episodes, q->q_init);
    fprintf(fp, "     .share = %d, .avoid_stay = %d, .lambda = %a, .view = %d, .step_cost = %a,\n",
            q->share, q->avoid_stay, q->lambda, q->view, q->step_cost);
    fprintf(fp, "     .tiles = %d, .relative = %d, .cells = %d, .identical = %d,\n", q->tiles,
            q->relative, q->cells, q->identical);
    fprintf(fp, "     .success_reward = %a, .shared_seed = %" PRIu64 "u,\n", q->success_reward,
            q->shared_seed);
    fprintf(fp, "     .lp = {.abs_tol = %a, .rel_tol = %a, .max_pivots = %d, .bland_after = %d,\n"
                "            .single_abs_tol = %a, .single_rel_tol = %a}},\n",
            q->lp.abs_tol, q->lp.rel_tol, q->lp.max_pivots, q->lp.bland_after,
            q->lp.single_abs_tol, q->lp.single_rel_tol);
    fprintf(fp, "    {");
    for (int z = 0; z < 8; z++)
        fprintf(fp, "%s%d", z ? ", " : "", z < c.nz ? E.w->half[z] : 0);
    fprintf(fp, "},\n    %d,\n", len);
    fprintf(fp, "    {%" PRIu64 "u, {0x%" PRIx64 "u, 0x%" PRIx64 "u}, %" PRIu32 "u, %" PRIu32
                "u, %" PRIu64 "u},\n", l0.steps, l0.shared.state, l0.shared.inc, l0.lp_solves,
            l0.lp_failures, l0.episodes);
    fprintf(fp, "    cov_swarm8_theta0, 0x%" PRIx64 "u,\n    %d, cov_swarm8_arrivals,\n    %" PRId64
                "u\n};\n\n#endif\n", digest0, nrec, peak);
    if (out && fclose(fp)) {
        perror(out);
        return 1;
    }
    cov_agent_free(&ag);
    cov_agent_free(&fresh);
    cov_episodes_fini(&E);
    return 0;
}
