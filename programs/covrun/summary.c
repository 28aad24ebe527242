/* DIR/summary.txt: the run's episode and evaluation messages read back
 * from its log, and its copy on stdout. */
#include <stdio.h>

#include "cov/runlog.h"
#include "cov/trainer.h"
#include "covrun.h"

/* The optima's kinds (cov_optimal_kinds), found once for the file and the
 * copy on stdout. */
typedef struct optimal_kinds {
    int done, failed, tables, exact, bounds;
} optimal_kinds;

/* Reads the run's episode and evaluation messages back from the log, in
 * its segments (log.lcm, then log.1.lcm ... after recorder restarts; only
 * this run's, through the bounded reader of cov/runlog.h), and writes the
 * summary. 0 if every episode is there, 1 if the log lacks some (listed in
 * the summary), -1 if it cannot be read. */
static int summarise(const cov_config *c, const cov_agent_layout *layout, const char *dir,
                     int segments, int64_t the_run, FILE *out, double wall, optimal_kinds *ok)
{
    cov_runlog r;
    if (cov_runlog_init(&r, c))
        return -1;
    char log[COV_PATH_MAX + 32];
    for (int sg = 0; sg < segments; sg++) {
        if (sg == 0)
            snprintf(log, sizeof log, "%s/log.lcm", dir);
        else
            snprintf(log, sizeof log, "%s/log.%d.lcm", dir, sg);
        long long torn = r.torn;
        /* a later segment the recorder never got to open is no error */
        if (cov_runlog_add(&r, c, log, the_run) && sg == 0) {
            cov_runlog_free(&r);
            return -1;
        }
        if (r.torn > torn && out != stdout) /* said once: for the file, not the copy */
            fprintf(stderr, "covrun: warning: %s: the last event is torn (%lld bytes after the "
                    "last complete one): cut off\n", log, r.torn - torn);
    }
    const double *ratio = r.ratio;
    const char *seen = r.seen;
    int episodes = r.episodes;
    long long steps = r.steps;
    const double *eval_rate = r.eval_rate, *eval_ratio = r.eval_ratio;
    const int *eval_ep = r.eval_ep;
    int changes = c->change_episode >= 0 && c->change_episode < c->episodes;
    int hi0 = changes ? c->change_episode : c->episodes;
    fprintf(out, "experiment: %s\n", c->name);
    fprintf(out, "seed: %llu\n", (unsigned long long)c->seed);
    fprintf(out, "reward: %s\n", c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    cov_fields_summary(out, c);
    fprintf(out, "episodes: %d\n", episodes);
    fprintf(out, "env_steps: %lld\n", steps);
    fprintf(out, "wall_s: %.3f\n", wall);
    fprintf(out, "env_steps_per_s: %.0f\n", wall > 0 ? (double)steps / wall : 0.0);
    int v[4] = {cov_convergence(ratio, 0, hi0, COV_ROLLING_WINDOW, 3.0),
                cov_convergence(ratio, 0, hi0, COV_ROLLING_WINDOW, 5.0), -1, -1};
    if (changes) {
        v[2] = cov_convergence(ratio, c->change_episode, c->episodes, COV_ROLLING_WINDOW, 3.0);
        v[3] = cov_convergence(ratio, c->change_episode, c->episodes, COV_ROLLING_WINDOW, 5.0);
        for (int k = 2; k < 4; k++)
            v[k] = v[k] >= 0 ? v[k] - c->change_episode : -1;
    }
    static const char *names[4] = {"convergence_3", "convergence_5", "reconvergence_3",
                                   "reconvergence_5"};
    for (int k = 0; k < (changes ? 4 : 2); k++) {
        if (k == 2)
            fprintf(out, "change_episode: %d\n", c->change_episode);
        if (k == 2 && cov_config_team_changes(c))
            fprintf(out, "change_drones: %d -> %d\n", c->phase[0].drones, c->phase[1].drones);
        if (v[k] >= 0)
            fprintf(out, "%s: %d\n", names[k], v[k]);
        else
            fprintf(out, "%s: never\n", names[k]);
    }
    for (int k = 0; k < 2; k++) {
        if (eval_ep[k] < 0)
            continue;
        fprintf(out, "greedy_success_%d: %.3f\n", eval_ep[k], eval_rate[k]);
        fprintf(out, "greedy_ratio_%d: %.3f\n", eval_ep[k], eval_ratio[k]);
    }
    /* where some ratios may be against a lower bound, how many (the
     * oracle's values from the episodes' starts, as covtrain says) */
    if (!ok->done) {
        cov_error e;
        ok->done = 1;
        ok->failed = cov_optimal_kinds(c, r.start, r.start_ok, r.optimal, &ok->tables,
                                       &ok->exact, &ok->bounds, &e) != 0;
        if (ok->failed)
            fprintf(stderr, "covrun: the summary's optima: %s\n", e.msg);
    }
    if (!ok->failed)
        cov_optimal_summary(out, ok->tables, ok->exact, ok->bounds);
    cov_layout_summary(out, layout);
    if (segments > 1)
        fprintf(out, "log_segments: %d\n", segments);
    /* forged, altered, replayed or another key's: what the nodes' last heartbeats counted */
    fprintf(out, "rejected_messages: %lld\n", r.rejected);
    if (episodes != c->episodes) {
        /* which episodes, as ranges */
        fprintf(out, "log_missing_episodes:");
        for (int k = 0; k < c->episodes; k++) {
            if (seen[k])
                continue;
            int e = k;
            while (e + 1 < c->episodes && !seen[e + 1])
                e++;
            if (e > k)
                fprintf(out, " %d-%d", k, e);
            else
                fprintf(out, " %d", k);
            k = e;
        }
        fprintf(out, "\n");
    }
    cov_runlog_free(&r);
    return episodes == c->episodes ? 0 : 1;
}


int covrun_summary(covrun *r, double wall, int rc)
{
    if (rc != 0 || !r->o.logger)
        return rc;
    const cov_config *c = &r->c;
    FILE *f = fopen(r->sum, "w");
    optimal_kinds kinds = {0, 0, 0, 0, 0};
    int s1 = f ? summarise(c, &r->layout, r->o.out, r->segments, r->the_run, f, wall, &kinds) : -1;
    if (f && fclose(f))
        s1 = -1;
    if (s1 < 0) {
        fprintf(stderr, "covrun: %s: cannot read the log or write the summary\n", r->sum);
        return 1;
    }
    if (s1 > 0)
        fprintf(stderr, "covrun: warning: the log lacks episodes (the recorder was "
                "down or stopped): log_missing_episodes in %s\n", r->sum);
    printf("summary of %s (%s):\n", c->name, c->path);
    summarise(c, &r->layout, r->o.out, r->segments, r->the_run, stdout, wall, &kinds);
    return 0;
}
