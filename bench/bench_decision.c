/* A whole training decision in the paper's setting: features, Q of every
 * drone for every joint action, the equilibrium (shortcut or LP) and the
 * draw, on theta trained by covtrain (experiment 1), over the states of
 * greedy episodes. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"
#include "cov/trainer.h"

/* Median microseconds per decision; -1 on failure. */
static double one(const char *reward, double *lp_share)
{
    static cov_config c;
    cov_error e;
    cov_overrides o = {0};
    char cfg[1200];
    snprintf(cfg, sizeof cfg, "%s/experiments/exp1-baseline.ini", COV_SOURCE_DIR);
    cov_overrides_add(&o, "learning.reward", reward, &e);
    if (cov_config_load(&c, cfg, &o, &e)) {
        fprintf(stderr, "covbench ce: %s\n", e.msg);
        return -1;
    }
    char dir[] = "/tmp/covbench-XXXXXX";
    if (!mkdtemp(dir))
        return -1;
    cov_train_opts to;
    memset(&to, 0, sizeof to);
    to.out_dir = dir;
    to.quiet = 1;
    cov_train_result tr;
    if (cov_train(&c, &to, &tr, &e)) {
        fprintf(stderr, "covbench ce: %s\n", e.msg);
        return -1;
    }
    cov_agent *a = calloc(1, sizeof *a);
    cov_agent_params p;
    cov_agent_params_from(&c, 0, &p);
    if (cov_agent_new(a, &p) != COV_AGENT_OK)
        return -1;
    char ck[1200];
    snprintf(ck, sizeof ck, "%s/theta.ckpt", dir);
    cov_ckpt_state st;
    cov_real *th[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        th[j] = a->theta[j];
    int rc = cov_ckpt_read(ck, &st, th, &e);
    if (cov_bench_rm_rf(dir) != 0 || rc) {
        cov_agent_free(a);
        cov_agent_free(a);
    free(a);
        return -1;
    }
    static cov_world w;
    cov_config_world(&c, 0, &w, &e);
    enum { STATES = 4096, REPEATS = 15 };
    cov_state *s = malloc(STATES * sizeof *s);
    cov_rng r;
    cov_rng_seed(&r, 99, COV_STREAM_EVAL);
    /* states visited by the greedy policy, restarted every 20 steps */
    cov_state cur;
    cov_reset(&w, &cur, &r);
    for (int k = 0; k < STATES; k++) {
        if (k % 20 == 0)
            cov_reset(&w, &cur, &r);
        s[k] = cur;
        cov_decision d;
        uint8_t act[COV_MAX_DRONES];
        cov_agent_decide(a, &cur, 0.0, &r, &d);
        cov_joint_decode(w.n, d.joint, act);
        cov_step(&w, &cur, act);
    }
    double t[REPEATS];
    uint32_t lp0 = a->lp_solves;
    long sink = 0;
    for (int rep = 0; rep < REPEATS; rep++) {
        int64_t t0 = cov_bench_now_ns();
        for (int k = 0; k < STATES; k++) {
            cov_decision d;
            cov_agent_decide(a, &s[k], 0.0, &a->shared, &d);
            sink += d.joint;
        }
        t[rep] = (double)(cov_bench_now_ns() - t0) * 1e-3 / STATES;
    }
    *lp_share = (double)(a->lp_solves - lp0) / ((double)STATES * REPEATS);
    free(s);
    cov_agent_free(a);
    free(a);
    if (sink == -1)
        printf("(never)\n");
    return cov_median(t, REPEATS);
}

/* method = improved on experiment `ini` (n drones) after `episodes`
 * training episodes: the median microseconds of a greedy decision over
 * greedy states, of a whole training env step as covtrain runs it
 * (observation, decision, world step, TD errors, traces) over `steps`
 * steps, and of an episode's end and the next one's start (with the
 * start's optimal-length oracle). */
static int improved(const char *ini, int episodes, int steps, double *dec_us, double *step_us,
                    double *start_us)
{
    static cov_config c;
    cov_error e;
    cov_overrides o = {0};
    char cfg[1200], ep[32];
    snprintf(cfg, sizeof cfg, "%s/experiments/%s", COV_SOURCE_DIR, ini);
    snprintf(ep, sizeof ep, "%d", episodes);
    cov_overrides_add(&o, "learning.method", "improved", &e);
    cov_overrides_add(&o, "experiment.episodes", ep, &e);
    if (cov_config_load(&c, cfg, &o, &e)) {
        fprintf(stderr, "covbench ce: %s\n", e.msg);
        return -1;
    }
    cov_episodes *E = calloc(1, sizeof *E);
    cov_agent *a = calloc(1, sizeof *a);
    cov_agent_params p;
    cov_agent_params_from(&c, 0, &p);
    if (!E || !a || cov_agent_new(a, &p) != COV_AGENT_OK || cov_episodes_init(E, &c, &e)) {
        fprintf(stderr, "covbench ce: %s: cannot set up\n", ini);
        free(E);
        cov_agent_free(a);
        cov_agent_free(a);
    free(a);
        return -1;
    }
    E->team = 1;
    /* train, as covtrain does (drone 0 alone) */
    for (int k = 0; k < episodes; k++) {
        cov_team_step st;
        if (cov_episodes_begin(E, &e))
            break;
        while (!cov_episodes_over(E))
            cov_team_step_run(E, a, &st, &e);
        cov_episode_info info;
        cov_episodes_end(E, &info);
    }
    enum { STATES = 2048, REPEATS = 9 };
    cov_state *s = malloc(STATES * sizeof *s);
    cov_rng r;
    cov_rng_seed(&r, 99, COV_STREAM_EVAL);
    const cov_world *w = E->P.world[0];
    cov_state cur;
    cov_reset(w, &cur, &r);
    for (int k = 0; k < STATES; k++) {
        if (k % 20 == 0)
            cov_reset(w, &cur, &r);
        s[k] = cur;
        cov_decision d;
        uint8_t act[COV_MAX_DRONES];
        cov_agent_decide(a, &cur, 0.0, &r, &d);
        cov_joint_decode(w->n, d.joint, act);
        cov_step(w, &cur, act);
    }
    double t[REPEATS];
    long sink = 0;
    for (int rep = 0; rep < REPEATS; rep++) {
        int64_t t0 = cov_bench_now_ns();
        for (int k = 0; k < STATES; k++) {
            cov_decision d;
            cov_agent_decide(a, &s[k], 0.0, &r, &d);
            sink += d.joint;
        }
        t[rep] = (double)(cov_bench_now_ns() - t0) * 1e-3 / STATES;
    }
    *dec_us = cov_median(t, REPEATS);
    /* whole training steps, in chunks; an episode's end and the next one's
     * start (its summary, a new start and its oracle: the metric, not the
     * learning) are timed apart and left out, so that the figure is the
     * env step's whatever the episodes' lengths (a team that has learned
     * ends an episode every few steps) */
    double ts[REPEATS], tb[REPEATS];
    for (int rep = 0; rep < REPEATS; rep++) {
        int done = 0, starts = 0;
        int64_t between = 0;
        int64_t t0 = cov_bench_now_ns();
        while (done < steps / REPEATS) {
            cov_team_step st;
            if (cov_episodes_over(E) || E->t == 0) {
                int64_t b0 = cov_bench_now_ns();
                if (E->t > 0) {
                    cov_episode_info info;
                    cov_episodes_end(E, &info);
                }
                cov_episodes_begin(E, &e);
                between += cov_bench_now_ns() - b0;
                starts++;
            }
            cov_team_step_run(E, a, &st, &e);
            done++;
        }
        ts[rep] = (double)(cov_bench_now_ns() - t0 - between) * 1e-3 / done;
        tb[rep] = starts ? (double)between * 1e-3 / starts : 0.0;
    }
    *start_us = cov_median(tb, REPEATS);
    *step_us = cov_median(ts, REPEATS);
    free(s);
    cov_episodes_fini(E);
    free(E);
    cov_agent_free(a);
    free(a);
    if (sink == -1)
        printf("(never)\n");
    return 0;
}

int cov_bench_decision(void)
{
    double lp_g = 0, lp_s = 0;
    double g = one("global", &lp_g);
    double sh = one("shaped", &lp_s);
    if (g < 0 || sh < 0)
        return 0;
    printf("decision_us: %.3f\n", g);
    printf("decision_lp_share: %.3f\n", lp_g);
    printf("decision_shaped_us: %.3f\n", sh);
    printf("decision_shaped_lp_share: %.3f\n", lp_s);
    /* method = improved: 2 drones (experiment 1), 3 (exp6), 4 (exp7) */
    static const struct {
        const char *ini, *tag;
        int episodes;
        int drones;
    } imp[] = {{"exp1-baseline.ini", "", 500, 2},
               {"exp6-three-drones.ini", "_n3", 300, 3},
               /* 4 drones after 3,000 episodes (epsilon at its floor: most
                * decisions greedy, the regime of most of a 5,000-episode
                * run), and after 20 (epsilon 0.79: most decisions random) */
               {"exp7-four-drones.ini", "_n4", 3000, 4},
               {"exp7-four-drones.ini", "_n4_explore", 20, 4}};
    for (size_t k = 0; k < sizeof imp / sizeof imp[0]; k++) {
        double du, su, bu;
        if (COV_MAX_DRONES < imp[k].drones)
            break;
        if (improved(imp[k].ini, imp[k].episodes, 18000, &du, &su, &bu))
            return 0;
        printf("decision_us%s%s: %.3f\n", imp[k].tag, k == 0 ? "_improved" : "", du);
        printf("step_us%s%s: %.3f\n", imp[k].tag, k == 0 ? "_improved" : "", su);
        printf("episode_start_us%s%s: %.3f\n", imp[k].tag, k == 0 ? "_improved" : "", bu);
    }
    return 1;
}
