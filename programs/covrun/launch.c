/* The children's command lines: the recorder (covlog, or another logger),
 * the simulator node (covsim run) and one node per drone (covagent --id I,
 * covbridge for --pil I), each with the run's configuration, overrides,
 * LCM URL and id. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "covrun.h"

void covrun_self_dir(char *out, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", out, size - 1);
    if (n <= 0) {
        snprintf(out, size, ".");
        return;
    }
    out[n] = '\0';
    char *slash = strrchr(out, '/');
    if (slash)
        *slash = '\0';
}

int covrun_start_recorder(covrun *r)
{
    covrun_kids *ch = &covrun_children;
    ch->first_node = 0;
    if (!r->o.logger)
        return 0;
    char *logger_bin = r->o.logger_bin;
    /* Debian's lcm-logger 1.3.1 has no short -l: only --lcm-url= */
    char lurl[COV_PATH_MAX + 16];
    snprintf(lurl, sizeof lurl, "--lcm-url=%s", r->url);
    /* covlog by default (lcm-logger 1.3.1 loses messages at this rate) */
    char covlog[COV_PATH_MAX + 16];
    snprintf(covlog, sizeof covlog, "%s/covlog", r->self);
    const char *base = strrchr(logger_bin ? logger_bin : "", '/');
    base = base ? base + 1 : (logger_bin ? logger_bin : "");
    int is_lcm_logger = !strcmp(base, "lcm-logger");
    /* a recorder other than covlog records one bus: the run then has one */
    if (logger_bin && strcmp(base, "covlog"))
        r->o.one_bus = 1;
    char *largv[8];
    if (is_lcm_logger) {
        char *v[] = {logger_bin, "--quiet", "-f", lurl, r->log, NULL, NULL, NULL};
        memcpy(largv, v, sizeof v);
    } else {
        char *v[] = {logger_bin ? logger_bin : covlog, lurl, r->log, NULL, NULL, NULL, NULL,
                     NULL};
        int k = 2;
        if (r->o.one_bus && (!logger_bin || !strcmp(base, "covlog")))
            v[k++] = "--one-bus";
        if (!logger_bin || !strcmp(base, "covlog")) { /* it records what it authenticates */
            v[k++] = "--key";
            v[k++] = (char *)(uintptr_t)r->key;
        }
        v[k] = r->log;
        memcpy(largv, v, sizeof v);
    }
    /* on the nodes' CPU too: measured here, 7,700 steps/s and a complete
     * log, against 6,000 with a CPU of its own and 3,100 unpinned */
    if (covrun_spawn("logger", largv, r->o.cpu) < 0) {
        fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
        return 1;
    }
    ch->first_node = 1;
    /* the logger must listen before the first message; on a loaded
     * machine its start can take seconds (it ends the wait if it dies) */
    for (int ms = 0; ms < 30000 && !covrun_file_exists(r->log); ms += 10) {
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
        covrun_reap(0);
        if (ch->k[0].exited)
            break;
    }
    if (ch->k[0].exited || !covrun_file_exists(r->log)) {
        char b[64];
        fprintf(stderr, "covrun: the logger did not start (%s)\n",
                ch->k[0].exited ? covrun_describe(&ch->k[0], b, sizeof b) : "no log file");
        covrun_stop_children(0, ch->n, SIGINT);
        return 1;
    }
    return 0;
}

/* What the simulator and every drone are given alike. */
static int common_args(covrun *r, char **argv, int k)
{
    argv[k++] = r->o.path;
    for (int j = 0; j < r->npass; j++)
        argv[k++] = r->pass[j];
    argv[k++] = "--lcm-url";
    argv[k++] = r->url;
    if (r->o.one_bus)
        argv[k++] = "--one-bus";
    argv[k++] = "--run-id";
    argv[k++] = r->runid;
    argv[k++] = "--key";
    argv[k++] = (char *)(uintptr_t)r->key;
    return k;
}

int covrun_start_nodes(covrun *r)
{
    static char dropseed[COV_MAX_DRONES + 1][24];
    char bin_sim[COV_PATH_MAX + 16], bin_agent[COV_PATH_MAX + 16];
    char bin_bridge[COV_PATH_MAX + 16];
    snprintf(bin_sim, sizeof bin_sim, "%s/covsim", r->self);
    snprintf(bin_agent, sizeof bin_agent, "%s/covagent", r->self);
    snprintf(bin_bridge, sizeof bin_bridge, "%s/covbridge", r->self);
    const long pil = r->o.pil;
    {
        char *sargv[COVRUN_MAX_ARGS];
        int k = 0;
        sargv[k++] = bin_sim;
        sargv[k++] = "run";
        k = common_args(r, sargv, k);
        sargv[k++] = "--journal";
        sargv[k++] = r->journal;
        sargv[k++] = "--checkpoint-every";
        sargv[k++] = r->o.every;
        if (r->o.resume) {
            sargv[k++] = "--resume";
            sargv[k++] = r->ckpt;
        }
        if (r->o.quiet)
            sargv[k++] = "--quiet";
        if (pil > 0) {
            /* a serial line is slower than LCM: a state is resent every 20 ms,
             * not every 2 ms, so that resends do not fill the line */
            sargv[k++] = "--resend-ms";
            sargv[k++] = "20";
        }
        if (r->o.drop) {
            sargv[k++] = "--drop";
            sargv[k++] = r->o.drop;
            sargv[k++] = "--drop-seed";
            snprintf(dropseed[0], sizeof dropseed[0], "%d", 1000);
            sargv[k++] = dropseed[0];
        }
        sargv[k] = NULL;
        if (covrun_spawn("covsim", sargv, r->o.cpu) < 0) {
            fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
            covrun_stop_children(0, covrun_children.n, SIGINT);
            return 1;
        }
    }
    /* every drone of either team ([change] drones): one that joins at the
     * change waits for it and joins as a drone that rejoins; one that is
     * lost ends there */
    const int nmax = r->c.phase[1].drones > r->c.drones ? r->c.phase[1].drones : r->c.drones;
    for (int i = 0; i < nmax; i++) {
        char *aargv[COVRUN_MAX_ARGS];
        char idbuf[16], name[32];
        int k = 0;
        snprintf(idbuf, sizeof idbuf, "%d", i);
        snprintf(name, sizeof name, "covagent %d", i);
        aargv[k++] = i == pil ? bin_bridge : bin_agent;
        if (i == pil)
            snprintf(name, sizeof name, "covbridge %d", i);
        aargv[k++] = "--id";
        aargv[k++] = idbuf;
        k = common_args(r, aargv, k);
        if (r->o.quiet)
            aargv[k++] = "--quiet";
        k = covrun_pil_args(r, i, aargv, k);
        if (i == 0) {
            aargv[k++] = "--ckpt";
            aargv[k++] = r->ckpt;
            aargv[k++] = "--checkpoint-every";
            aargv[k++] = r->o.every;
        }
        if (r->o.resume && i == pil) {
            /* the firmware reads no checkpoint: it boots empty and rejoins
             * with the learning state drone 0 resumed from */
            aargv[k++] = "--rejoin";
        } else if (r->o.resume) {
            aargv[k++] = "--resume";
            aargv[k++] = r->ckpt;
        }
        if (r->o.drop) {
            aargv[k++] = "--drop";
            aargv[k++] = r->o.drop;
            aargv[k++] = "--drop-seed";
            snprintf(dropseed[i + 1], sizeof dropseed[0], "%d", 1001 + i);
            aargv[k++] = dropseed[i + 1];
        }
        aargv[k] = NULL;
        if (covrun_spawn(name, aargv, r->o.cpu) < 0) {
            fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
            covrun_stop_children(covrun_children.first_node, covrun_children.n, SIGTERM);
            if (r->o.logger)
                covrun_stop_children(0, 1, SIGINT);
            return 1;
        }
    }
    return 0;
}
