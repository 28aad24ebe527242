/* The in-process trainer: the simulator core and n agent cores in one
 * process, in Algorithm 1's order of events. It is the reference the
 * multi-process system must match bit for bit. */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "cov/outdir.h"
#include "cov/runlog.h"
#include "cov/trainer.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

typedef struct trainer {
    const cov_config *c;
    const cov_train_opts *o;
    cov_episodes E;        /* the world side: phases, oracles, the start stream */
    cov_agent *ag;         /* n agents, one per drone (room for either phase's team) */
    int n;                 /* the team now: the phase's of the next episode */
    cov_evlog *log;
    int64_t seq_episode;   /* COV_EPISODE: sender -1 (the simulator) */
    int64_t seq_eval;      /* COV_EVAL: sender 0 (drone 0 evaluates its copies) */
    uint64_t seed;         /* the experiment seed the streams came from */
    uint64_t run_steps;
    double *ratio;         /* steps / optimal per episode, NaN unknown */
    int *len;              /* steps per episode */
    signed char *kind;     /* its optimum: 0 exact, 1 a lower bound, -1 unknown */
    char log_path[COV_PATH_MAX + 32], ckpt_path[COV_PATH_MAX + 32];
    char part_path[COV_PATH_MAX + 48]; /* the joined log of a resumed run, until its rename */
    int in_place;          /* resumed in the folder of its checkpoint */
    int lock;              /* the output folder's lock (cov_out_lock), -1: none */
    int carried;           /* the earlier episodes were read from their log */
} trainer;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int log_sink(void *ctx, const char *channel, int64_t utime, const void *data, int len,
                    cov_error *e)
{
    if (!ctx) /* an evaluation without an output folder: printed, not logged */
        return 0;
    return cov_evlog_write(ctx, channel, utime, data, len, e);
}

/* Greedy evaluation after `episode` training episodes in world phase ph, by
 * drone 0 on its copies (as in the multi-process system). */
static int evaluate(trainer *t, int episode, int ph, double *rate, double *mean_ratio,
                    cov_error *e)
{
    cov_eval_result r;
    if (cov_evaluate_phase(t->c, &t->ag[0], &t->E.P, ph, &r, e))
        return -1;
    *rate = r.rate;
    *mean_ratio = r.mean_ratio;
    cov_sink k = {log_sink, t->log, t->o->run_id};
    return cov_emit_eval(&k, t->c, ph, t->E.P.world[ph], episode, t->ag[0].steps,
                         t->seq_eval++, &r, e);
}

/* Every drone's digest of every copy must agree. */
static int check_replicas(trainer *t, int episode, cov_error *e)
{
    const int n = t->n;
    uint64_t dg[COV_MAX_DRONES][COV_MAX_DRONES];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            dg[i][j] = cov_agent_digest(&t->ag[i], j);
    cov_error why;
    if (cov_check_digests(n, dg, episode, &why)) {
        cov_error_fail(e, "internal error: %.4000s", why.msg);
        return -1;
    }
    return 0;
}

/* One training episode in Algorithm 1's order. With check_replicas
 * (covtrain --check-replicas) every drone runs, every step compares their
 * joint actions and streams, and every drone's digest of every copy must
 * agree at the end of every episode; without, drone 0 alone runs (it holds
 * every theta: the same log and checkpoint, the replicas being the
 * multi-process system's, checked there and by the integration tests). */
static int train_episode(trainer *t, cov_error *e)
{
    cov_episodes *E = &t->E;
    const int episode = E->ep;
    if (cov_episodes_begin(E, e))
        return -1;
    while (!cov_episodes_over(E)) {
        cov_team_step st;
        if (cov_team_step_run(E, t->ag, &st, e))
            return -1;
    }
    t->run_steps += (uint64_t)E->t;
    t->len[episode] = E->t;
    /* an episode that did not reach the goal has no steps/optimal below any
     * threshold: +inf, so that it counts against convergence */
    t->ratio[episode] = !E->success ? INFINITY : E->optimal > 0 ? (double)E->t / E->optimal : NAN;
    t->kind[episode] = (signed char)(E->optimal >= 0 ? !E->optimal_exact : -1);
    if (t->o->check_replicas && check_replicas(t, episode, e))
        return -1;
    const cov_world *w = E->w;
    cov_episode_info info;
    cov_episodes_end(E, &info);
    cov_sink k = {log_sink, t->log, t->o->run_id};
    return cov_emit_episode(&k, t->c, w, &info, t->seq_episode++, e);
}

/* Reads a log of this run's earlier episodes (before `first`): their
 * ratios and lengths count for the convergence; with copy, its episodes and
 * evaluations up to `first` are written to t->log (a resumed run in place).
 * *run: 1 if the log had a run message (whose run's summaries are kept). A
 * torn last event ends the reading (the episodes after the checkpoint are run
 * again anyway). */
static int carry_log(trainer *t, const char *path, int first, int copy, int *run,
                     cov_error *e)
{
    lcm_eventlog_t *l = lcm_eventlog_create(path, "r");
    if (!l) {
        cov_error_set(e, "%s: cannot read the log of the earlier episodes", path);
        return -1;
    }
    int rc = 0;
    int64_t id = 0;
    *run = 0;
    lcm_eventlog_event_t *ev;
    while (rc == 0 && (ev = lcm_eventlog_read_next_event(l)) != NULL) {
        int keep = 0;
        if (!strcmp(ev->channel, "COV_RUN")) {
            cov_run_t m;
            if (!*run && cov_run_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                id = m.run; /* the run whose summaries are kept */
                *run = 1;
                cov_run_t_decode_cleanup(&m);
            }
        } else if (!strcmp(ev->channel, "COV_EPISODE")) {
            cov_episode_t m;
            if (cov_episode_msg_ok(ev->data, ev->datalen) &&
                cov_episode_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                if (m.episode >= 0 && m.episode < first && (!*run || m.run == id)) {
                    keep = 1;
                    t->carried = 1;
                    t->len[m.episode] = m.steps;
                    t->ratio[m.episode] =
                        m.optimal_steps > 0 ? (double)m.steps / m.optimal_steps : NAN;
                    /* whether its optimum is exact: the oracle's, again */
                    cov_state s0;
                    int ex;
                    t->kind[m.episode] = -1;
                    /* a random field's: its table, or the bound (cov_optimal_init_field) */
                    if (m.optimal_steps >= 0 && m.phase >= 0 && m.phase < 2 &&
                        t->c->phase[m.phase].random)
                        t->kind[m.episode] = (signed char)!cov_oracle_states(
                            t->E.P.world[m.phase], COV_OPTIMAL_FIELD_STATES);
                    else if (m.optimal_steps >= 0 && cov_episode_start(t->c, &m, &s0) &&
                        cov_optimal_get(&t->E.P.opt[m.phase], &s0, &ex) >= 0)
                        t->kind[m.episode] = (signed char)!ex;
                }
                cov_episode_t_decode_cleanup(&m);
            }
        } else if (!strcmp(ev->channel, "COV_EVAL")) {
            cov_eval_t m;
            if (cov_eval_msg_ok(ev->data, ev->datalen) &&
                cov_eval_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                keep = m.episode >= 0 && m.episode <= first && (!*run || m.run == id);
                cov_eval_t_decode_cleanup(&m);
            }
        }
        if (keep && copy)
            rc = cov_evlog_write(t->log, ev->channel, ev->timestamp, ev->data, ev->datalen, e);
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(l);
    return rc;
}

static int save_checkpoint(trainer *t, int episodes_done, cov_error *e)
{
    /* the joined log replaces the old one with the first new checkpoint */
    if (t->part_path[0]) {
        if (rename(t->part_path, t->log_path) != 0) {
            cov_error_storage(e, "%s: cannot replace %s: %s", t->part_path, t->log_path,
                              strerror(errno));
            return -1;
        }
        t->part_path[0] = '\0';
    }
    return cov_save_agent_ckpt(t->ckpt_path, t->c, &t->ag[0], episodes_done, &t->E.starts,
                               t->seed, e);
}

/* learn: 1 to continue training (every learning parameter must agree), 0 to
 * only run the theta greedily (the world must agree). */
static int load_checkpoint(trainer *t, const char *path, int learn, int *episodes_done,
                           cov_error *e)
{
    const cov_config *c = t->c;
    cov_ckpt_state st;
    /* into drone 0's agent, checked against the configuration; then every
     * other drone's copies from it */
    if (cov_ckpt_load_agent(path, c, &t->ag[0], learn, &st, e))
        return -1;
    if (st.n != t->n) {
        /* a team that changes: the checkpoint's is the other phase's */
        for (int i = 1; i < (st.n > t->n ? st.n : t->n); i++) {
            cov_agent_free(&t->ag[i]);
            cov_agent_params p;
            cov_agent_params_team(c, i, st.n, &p);
            if (i < st.n && cov_agent_new(&t->ag[i], &p) != COV_AGENT_OK) {
                cov_error_fail(e, "out of memory");
                return -1;
            }
        }
        t->n = st.n;
    }
    cov_agent_learning l;
    cov_agent_get_learning(&t->ag[0], &l);
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < t->n; j++)
        th[j] = cov_agent_theta(&t->ag[0], j);
    for (int i = 1; i < t->n; i++) {
        if (cov_agent_restore(&t->ag[i], &l, th) != COV_AGENT_OK) {
            cov_error_set(e, "%s: the learning state is not valid", path);
            return -1;
        }
    }
    t->E.starts = st.starts;
    t->seed = st.seed;
    *episodes_done = st.episodes_done;
    if (st.seed != c->seed)
        fprintf(stderr, "covtrain: note: %s was trained with seed %llu; continuing its "
                "streams (the configuration's seed %llu is not used)\n", path,
                (unsigned long long)st.seed, (unsigned long long)c->seed);
    return 0;
}

/* [change] drones: the team of the change, its agents made anew, each with
 * the old team's learning state and estimates in its own layout
 * (cov_agent_resize: drone 0 holds every copy) */
static int change_team(trainer *t, int n, cov_error *e)
{
    const cov_config *c = t->c;
    cov_agent *now = calloc((size_t)n, sizeof(cov_agent));
    if (!now) {
        cov_error_fail(e, "out of memory");
        return -1;
    }
    for (int i = 0; i < n; i++) {
        cov_agent_params p;
        cov_agent_params_team(c, i, n, &p);
        cov_agent_status st = cov_agent_new(&now[i], &p);
        if (st == COV_AGENT_OK)
            st = cov_agent_resize(&now[i], &t->ag[0]);
        if (st != COV_AGENT_OK) {
            cov_error_fail(e, "%s: [change] drones: the agents of %d drones: %s", c->path, n,
                           st == COV_AGENT_E_MEMORY ? "out of memory" : "parameters rejected");
            for (int k = 0; k <= i; k++)
                cov_agent_free(&now[k]);
            free(now);
            return -1;
        }
    }
    for (int i = 0; i < t->n; i++)
        cov_agent_free(&t->ag[i]);
    for (int i = 0; i < n; i++)
        t->ag[i] = now[i];
    free(now);
    t->n = n;
    return 0;
}

static int file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

/* The output folder deleted or moved under a running run: found at the next
 * episode, not at the next checkpoint hours later (the open log would go on
 * writing into a file nobody can reach). */
static int out_dir_gone(const trainer *t, cov_error *e)
{
    struct stat sb;
    if (stat(t->ckpt_path, &sb) == 0 || errno != ENOENT)
        return 0;
    char dir[COV_PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/.", t->o->out_dir);
    if (stat(dir, &sb) == 0)
        return 0;
    cov_error_storage(e, "%s: the output directory was deleted or moved: %s", t->o->out_dir,
                      strerror(errno));
    return -1;
}

static int prepare_out(trainer *t, cov_error *e)
{
    const char *dir = t->o->out_dir;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        cov_error_storage(e, "%s: cannot create output directory: %s", dir, strerror(errno));
        return -1;
    }
    /* no other run in this folder while this one lives (covrun, covtrain) */
    long stale;
    if (cov_out_lock(dir, "covtrain", &t->lock, &stale, e))
        return -1;
    if (stale)
        fprintf(stderr, "covtrain: note: %s/.lock named process %ld, which is gone: taking "
                "the folder over\n", dir, stale);
    snprintf(t->log_path, sizeof t->log_path, "%s/%s", dir,
             t->o->eval_ckpt ? "eval.lcm" : "log.lcm");
    snprintf(t->ckpt_path, sizeof t->ckpt_path, "%s/theta.ckpt", dir);
    if (t->o->resume && !t->o->eval_ckpt) {
        char a[PATH_MAX], b[PATH_MAX];
        t->in_place = realpath(t->o->resume, a) && realpath(t->ckpt_path, b) && !strcmp(a, b) &&
                      file_exists(t->log_path);
        if (t->in_place)
            return 0;
    }
    const char *p = file_exists(t->log_path) ? t->log_path
                    : (!t->o->eval_ckpt && file_exists(t->ckpt_path)) ? t->ckpt_path
                    : NULL;
    if (p && !(t->o->resume && !strcmp(p, t->ckpt_path))) {
        if (!t->o->force) {
            cov_error_set(e, "%s exists: choose another --out or pass --force to start again "
                          "(the files are kept aside)", p);
            return -1;
        }
        /* never delete a result: the previous run's files move aside (a
         * checkpoint being resumed stays where it is) */
        if (t->o->resume || t->o->eval_ckpt)
            return 0;
        char aside[COV_PATH_MAX + 64];
        if (cov_out_move_aside(dir, aside, sizeof aside, e) < 0)
            return -1;
        fprintf(stderr, "covtrain: --force: the previous run's files are now in %s\n", aside);
    }
    return 0;
}

static void progress(trainer *t, int ep, int last, double t0)
{
    static double last_print;
    const cov_config *c = t->c;
    int tty = isatty(2);
    double now = now_s();
    if (!last && (tty ? now - last_print < 0.25 : (ep + 1) % 50 != 0))
        return;
    last_print = now;
    int lo = (c->change_episode >= 0 && ep >= c->change_episode) ? c->change_episode : 0;
    double med = cov_rolling_median(t->ratio, lo, ep, COV_ROLLING_WINDOW);
    double lens[COV_ROLLING_WINDOW];
    size_t m = 0;
    for (int k = ep; k >= lo && k > ep - COV_ROLLING_WINDOW; k--)
        lens[m++] = t->len[k];
    fprintf(stderr, "%sepisode %d/%d  eps %.3f  median steps %.0f  steps/optimal %.2f  %.1f s%s",
            tty ? "\r" : "", ep + 1, c->episodes, cov_agent_epsilon(&t->ag[0]),
            m ? cov_median(lens, m) : 0.0, med, now - t0, tty ? (last ? "\n" : "   ") : "\n");
}

/* covtrain --eval: every greedy run is one COV_EPISODE of eval.lcm */
typedef struct eval_ctx {
    trainer *t;
    int ph;
    const cov_world *w;
} eval_ctx;

static int eval_episode(void *ctx, int k, const cov_state *start, const cov_state *final,
                        int steps, int opt, cov_error *e)
{
    const eval_ctx *x = ctx;
    trainer *t = x->t;
    const int ok = steps > 0;
    cov_episode_info info = {k, x->ph, ok ? steps : x->w->max_steps, opt, ok,
                             ok ? COV_REWARD_SUCCESS * x->w->n : 0.0, t->ag[0].steps, 0, 0,
                             *start, *final, -1, 0};
    if (t->c->phase[x->ph].random) /* the run's field, as a training episode names it */
        info.field_crc = cov_world_field_crc(x->w);
    cov_sink sk = {log_sink, t->log, t->o->run_id};
    return cov_emit_episode(&sk, t->c, x->w, &info, k, e);
}

static int run_eval_only(trainer *t, cov_train_result *res, cov_error *e)
{
    const cov_config *c = t->c;
    int done = 0;
    if (load_checkpoint(t, t->o->eval_ckpt, 0, &done, e))
        return -1;
    /* the log is opened (and truncated) only once the checkpoint is good;
     * without an output folder the evaluation is only printed */
    if (t->o->out_dir && !(t->log = cov_evlog_open(t->log_path, e)))
        return -1;
    cov_run_info ri = {"eval", t->o->eval_ckpt, 0, done, t->o->eval_episodes, t->seed};
    cov_sink rk = {log_sink, t->log, t->o->run_id};
    if (cov_emit_run(&rk, c, &ri, e)) /* the log's first event: what it is a log of */
        return -1;
    int ph = cov_config_phase_at(c, done > 0 ? done - 1 : 0);
    if (cov_config_team_changes(c))
        ph = cov_config_phase_at(c, done); /* the checkpoint's team: its next episode's */
    const cov_world *w = t->E.P.world[ph];
    eval_ctx ec = {t, ph, w};
    cov_eval_result r;
    if (c->phase[ph].random
            ? cov_greedy_runs_fields(c, &t->ag[0], t->E.P.world[ph], t->o->eval_episodes,
                                     w->max_steps, eval_episode, &ec, &r, e)
            : cov_greedy_runs(c, &t->ag[0], w, &t->E.P.opt[ph], t->o->eval_episodes,
                              w->max_steps, eval_episode, &ec, &r, e))
        return -1;
    res->episodes = t->o->eval_episodes;
    res->eval_rate[1] = r.rate;
    res->eval_ratio[1] = r.mean_ratio;
    res->eval_episode[1] = done;
    printf("eval: %s after %d training episodes, phase %d (%s, %g deg): %d greedy episodes, "
           "success %.1f%%, mean steps/optimal of successes %.3f, of every start (a failure "
           "at the cap of %d steps) %.3f\n",
           t->o->eval_ckpt, done, ph, c->phase[ph].field.name, w->fov_deg,
           t->o->eval_episodes, 100.0 * res->eval_rate[1], res->eval_ratio[1], w->max_steps,
           r.capped_ratio);
    return 0;
}

int cov_train(const cov_config *c, const cov_train_opts *o, cov_train_result *res,
              cov_error *e)
{
    trainer T;
    memset(&T, 0, sizeof T);
    T.lock = -1;
    memset(res, 0, sizeof *res);
    res->conv3 = res->conv5 = res->reconv3 = res->reconv5 = -1;
    res->eval_episode[0] = res->eval_episode[1] = -1;
    T.c = c;
    T.o = o;
    int rc = -1;
    double t0 = now_s();

    const int nmax = c->phase[1].drones > c->drones ? c->phase[1].drones : c->drones;
    T.n = c->drones;
    T.ag = calloc((size_t)nmax, sizeof(cov_agent));
    T.ratio = malloc((size_t)c->episodes * sizeof(double));
    T.len = calloc((size_t)c->episodes, sizeof(int));
    T.kind = malloc((size_t)c->episodes);
    if (!T.ag || !T.ratio || !T.len || !T.kind) {
        cov_error_fail(e, "out of memory");
        goto done;
    }
    for (int k = 0; k < c->episodes; k++) {
        T.ratio[k] = NAN;
        T.kind[k] = -1;
    }
    /* the oracle's cache: next to the other runs, when its table is costly */
    char cache[COV_PATH_MAX + 8];
    const char *cache_dir = NULL;
    {
        /* the table's states (0: no table) */
        uint64_t states = 1, P = (uint64_t)c->nx * (uint64_t)c->ny * (uint64_t)(c->nz - 1);
        /* (the larger team's, when the team changes) */
        for (int d = 0; d < nmax && states; d++)
            states = states <= COV_OPTIMAL_TABLE_STATES / P ? states * P : 0;
        if (states * (uint64_t)nmax > COV_ORACLE_CACHE_WORK &&
            !(o->oracle_cache && !o->oracle_cache[0])) {
            if (o->oracle_cache) {
                snprintf(cache, sizeof cache, "%s", o->oracle_cache);
            } else if (!o->out_dir) {
                cache[0] = '\0'; /* an evaluation without a folder: no cache file */
            } else {
                snprintf(cache, sizeof cache, "%s", o->out_dir);
                size_t len = strlen(cache);
                while (len > 1 && cache[len - 1] == '/')
                    cache[--len] = '\0';
                char *slash = strrchr(cache, '/');
                if (!slash)
                    snprintf(cache, sizeof cache, ".");
                else if (slash == cache)
                    cache[1] = '\0';
                else
                    *slash = '\0';
                /* never into the folder the command runs in (--out x): a
                 * file the user did not ask for; then inside DIR itself */
                char rp[PATH_MAX], cwd[PATH_MAX];
                if (realpath(cache, rp) && getcwd(cwd, sizeof cwd) && !strcmp(rp, cwd)) {
                    snprintf(cache, sizeof cache, "%s", o->out_dir);
                    (void)mkdir(o->out_dir, 0777); /* as prepare_out will, just before */
                }
            }
            cache_dir = cache[0] ? cache : NULL;
        }
    }
    int cached = 0;
    if (cov_episodes_init_cache(&T.E, c, cache_dir, &cached, e))
        goto done;
    T.E.team = o->check_replicas ? 0 : 1;
    for (int i = 0; i < c->drones; i++) {
        cov_agent_params p;
        cov_agent_params_from(c, i, &p);
        if (cov_agent_new(&T.ag[i], &p) != COV_AGENT_OK) {
            if (c->method == COV_METHOD_IMPROVED && !COV_IMPROVED_MAX)
                cov_error_set(e, "%s: [learning] method = improved does not fit this build's "
                              "theta (built with COV_IMPROVED_MAX=OFF)", c->path);
            else
                cov_error_set(e, "%s: agent parameters rejected", c->path);
            goto done;
        }
    }
    T.seed = c->seed;
    if (!o->out_dir && !o->eval_ckpt) {
        cov_error_set(e, "%s: no output folder for the run", c->path);
        goto done;
    }
    if (o->out_dir && prepare_out(&T, e))
        goto done;

    if (o->eval_ckpt) {
        rc = run_eval_only(&T, res, e);
        goto done;
    }

    int first = 0;
    if (o->resume && load_checkpoint(&T, o->resume, 1, &first, e))
        goto done;
    /* refused before anything is written: a retry finds the folder as it was */
    if (first < 0 || first >= c->episodes) {
        cov_error_set(e, "%s: already %d episodes trained; experiment.episodes is %d "
                      "(raise it with --episodes)", o->resume, first, c->episodes);
        goto done;
    }
    /* resumed in its own folder: the run goes on in the same log, written
     * anew (the earlier episodes copied) into log.lcm.part, which replaces
     * log.lcm only at the first checkpoint; resumed elsewhere: the earlier
     * episodes of the log next to the checkpoint count for the convergence */
    int carried_run = 0;
    if (T.in_place) {
        snprintf(T.part_path, sizeof T.part_path, "%s.part", T.log_path);
        T.log = cov_evlog_open(T.part_path, e);
        if (!T.log)
            goto done;
    } else {
        T.log = cov_evlog_open(T.log_path, e);
        if (!T.log)
            goto done;
        if (o->resume) {
            char prev[COV_PATH_MAX + 32];
            snprintf(prev, sizeof prev, "%s", o->resume);
            char *slash = strrchr(prev, '/');
            snprintf(slash ? slash + 1 : prev, sizeof prev - (size_t)(slash ? slash + 1 - prev : 0),
                     "log.lcm");
            if (file_exists(prev) && carry_log(&T, prev, first, 0, &carried_run, e))
                goto done;
        }
    }
    {
        /* the log's first event: the run it is a log of; the joined log of a
         * run resumed in place is the whole run, as if never interrupted */
        cov_run_info ri = {"train", o->resume, first, first, 0, T.seed};
        cov_run_info whole = {"train", NULL, 0, 0, 0, T.seed};
        cov_sink rk = {log_sink, T.log, T.o->run_id};
        if (cov_emit_run(&rk, c, T.in_place ? &whole : &ri, e))
            goto done;
    }
    /* then, in place, the earlier episodes and evaluations */
    if (T.in_place && carry_log(&T, T.log_path, first, 1, &carried_run, e))
        goto done;
    /* a resumed run continues the message sequence numbers */
    T.seq_episode = first;
    T.seq_eval = cov_evals_before(c, first);
    T.E.ep = first;
    T.E.total = T.ag[0].steps;
    for (int ep = first; ep < c->episodes; ep++) {
        if (train_episode(&T, e) || out_dir_gone(&T, e))
            goto done;
        int done_eps = ep + 1;
        int ph = cov_config_phase_at(c, ep);
        int at_change = c->change_episode >= 0 && done_eps == c->change_episode;
        if (cov_eval_due(c, done_eps)) {
            double rate, ratio;
            if (evaluate(&T, done_eps, ph, &rate, &ratio, e))
                goto done;
            int slot = done_eps == c->episodes ? 1 : at_change ? 0 : -1;
            if (slot >= 0) {
                res->eval_rate[slot] = rate;
                res->eval_ratio[slot] = ratio;
                res->eval_episode[slot] = done_eps;
            }
        }
        /* the team of the change, after the old one's evaluation: the
         * checkpoint at the change holds the new team */
        if (at_change && cov_config_team_changes(c) &&
            change_team(&T, c->phase[1].drones, e))
            goto done;
        if ((o->checkpoint_every > 0 && done_eps % o->checkpoint_every == 0 &&
             done_eps < c->episodes) && save_checkpoint(&T, done_eps, e))
            goto done;
        if (!o->quiet)
            progress(&T, ep, done_eps == c->episodes, t0);
    }
    if (save_checkpoint(&T, c->episodes, e))
        goto done;
    res->episodes = c->episodes - first;
    res->steps = T.run_steps;
    res->resumed_at = first;
    res->total_steps = T.E.total;
    res->lp_solves = T.ag[0].lp_solves;
    res->lp_failures = T.ag[0].lp_failures;
    res->oracle_cached = cached;
    res->oracle_tables = 1;
    for (int p = 0; p < T.E.P.count; p++)
        res->oracle_tables &= T.E.P.opt[p].mode == COV_OPTIMAL_TABLE;
    for (int k = 0; k < c->episodes; k++) {
        res->optimal_exact += T.kind[k] == 0;
        res->optimal_bounds += T.kind[k] == 1;
    }
    {
        int changes = c->change_episode >= 0 && c->change_episode < c->episodes;
        int hi0 = changes ? c->change_episode : c->episodes;
        /* over the whole run when the earlier episodes are known (the log
         * of the resumed run), else from the resume point */
        int lo = T.carried ? 0 : first;
        res->conv3 = cov_convergence(T.ratio, lo, hi0, COV_ROLLING_WINDOW, 3.0);
        res->conv5 = cov_convergence(T.ratio, lo, hi0, COV_ROLLING_WINDOW, 5.0);
        res->conv_from = lo;
        if (changes && (T.carried || first <= c->change_episode)) {
            int r3 = cov_convergence(T.ratio, c->change_episode, c->episodes,
                                     COV_ROLLING_WINDOW, 3.0);
            int r5 = cov_convergence(T.ratio, c->change_episode, c->episodes,
                                     COV_ROLLING_WINDOW, 5.0);
            res->reconv3 = r3 >= 0 ? r3 - c->change_episode : -1;
            res->reconv5 = r5 >= 0 ? r5 - c->change_episode : -1;
        }
    }
    rc = 0;
done:
    res->wall_s = now_s() - t0;
    res->seed = T.seed;
    if (T.log && cov_evlog_close(T.log, rc ? &(cov_error){{0}, 0} : e))
        rc = -1;
    cov_out_unlock(T.lock);
    cov_episodes_fini(&T.E);
    for (int i = 0; T.ag && i < nmax; i++)
        cov_agent_free(&T.ag[i]);
    free(T.ag);
    free(T.ratio);
    free(T.len);
    free(T.kind);
    return rc;
}
