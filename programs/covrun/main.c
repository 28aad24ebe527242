/* covrun: the launcher a user runs. Starts the recorder (covlog, or
 * lcm-logger with --logger), the simulator node and one agent process per
 * drone on this host; stops every child cleanly on Ctrl-C or when any
 * child fails; writes DIR/log.lcm (the full traffic), DIR/theta.ckpt and
 * DIR/summary.txt. The rooms: covrun.h. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cov/trainer.h"
#include "covrun.h"

/* What the simulator would refuse, before starting anything. */
static int check_fields(const cov_config *c)
{
    cov_error e;
    for (int p = 0; p < (c->change_episode >= 0 ? 2 : 1); p++) {
        static cov_world w;
        if (c->phase[p].random) /* every drawn field is coverable (cov/fieldgen.h) */
            continue;
        int got;
        if (cov_config_world(c, p, &w, &e) || (got = cov_optimal_coverable(&w, &e)) == -1) {
            fprintf(stderr, "covrun: %s\n", e.msg);
            return cov_exit_of(&e);
        }
        if (got == 0) {
            fprintf(stderr, "covrun: %s: phase %d: field %s cannot be covered by %d drones at "
                    "%g degrees (no success state exists)\n", c->path, p,
                    c->phase[p].field.name, c->phase[p].drones, c->phase[p].fov_deg);
            return 2;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    static covrun run;
    covrun *r = &run;
    cov_error e;
    int st;
    if ((st = covrun_options(&r->o, argc, argv)) >= 0)
        return st;
    if (!r->o.path) { /* the run's own configuration, every override in it (more may follow) */
        snprintf(r->runini, sizeof r->runini, "%s/run.ini", r->o.resume);
        r->o.path = r->runini;
    }
    for (int k = 0; k < r->o.ov.n; k++) {
        r->pass[r->npass++] = "--set";
        r->pass[r->npass++] = r->o.ov.item[k];
    }
    if (cov_config_load(&r->c, r->o.path, &r->o.ov, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return 2;
    }
    if (cov_config_team_changes(&r->c) && r->o.pil >= 0) {
        fprintf(stderr, "covrun: --pil %ld: %s: [change] drones: the firmware keeps one team "
                "(a team that changes runs on the host's drone processes)\n", r->o.pil,
                r->c.path);
        return 2;
    }
    cov_layout_of(&r->c, &r->layout);
    cov_layout_note("covrun", &r->c, &r->layout); /* a table left out is said */
    if (r->o.pil >= r->c.drones) {
        fprintf(stderr, "covrun: --pil %ld: %s has %d drones (ids 0 .. %d)\n", r->o.pil,
                r->c.path, r->c.drones, r->c.drones - 1);
        return 2;
    }
    covrun_self_dir(r->self, sizeof r->self);
    if ((st = covrun_pil_firmware(r)) != 0 || (st = check_fields(&r->c)) != 0 ||
        (st = covrun_prepare_dir(r)) != 0)
        return st;
    covrun_pil_report_path(r);
    snprintf(r->url, sizeof r->url, "%s", cov_lcm_url(&r->o.node));
    cov_node_install_signals();

    if ((st = covrun_run_key(r)) != 0)
        return st;
    covrun_children.t0 = covrun_clock();
    if ((st = covrun_start_recorder(r)) != 0)
        return st;
    if ((st = covrun_run_id(r)) != 0) {
        covrun_stop_children(0, covrun_children.n, SIGINT);
        return st;
    }
    if (covrun_republish(r)) {
        covrun_stop_children(0, covrun_children.n, SIGINT);
        return COV_EXIT_FAILED;
    }
    if ((st = covrun_start_nodes(r)) != 0)
        return st;
    int rc = covrun_supervise(r);
    double wall = covrun_clock() - covrun_children.t0;
    rc = covrun_stop_recorder(r, rc);
    rc = covrun_summary(r, wall, rc);
    if (rc == 0 && r->o.pil > 0)
        covrun_pil_print_figures(r);
    int has_ckpt = covrun_file_exists(r->ckpt);
    if ((rc == 0 || rc == 130) && (r->o.logger || has_ckpt))
        printf("covrun: %s%s%s%s%s\n", r->o.logger ? "log " : "", r->o.logger ? r->log : "",
               r->o.logger && has_ckpt ? ", " : "", has_ckpt ? "checkpoint " : "",
               has_ckpt ? r->ckpt : "");
    covrun_unlock(r);
    return rc;
}
