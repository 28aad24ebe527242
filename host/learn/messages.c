/* The summaries a run publishes and logs (cov/learn.h): COV_EVAL,
 * COV_EPISODE and the run's description COV_RUN, encoded and sealed. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ckpt.h"
#include "cov/learn.h"
#include "cov/seal.h"
#include "cov/version.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

/* A summary encoded into buf (len bytes; the encoder returned got): sealed
 * with its CRC-32 and emitted; buf is freed. */
static int emit_sealed(cov_sink *k, const char *channel, const char *type, int64_t utime,
                       unsigned char *buf, int len, int got, cov_error *e)
{
    int rc = -1;
    if (!buf || got != len) {
        cov_error_fail(e, "cannot encode %s", type);
    } else {
        cov_seal(buf, len);
        rc = k->fn(k->ctx, channel, utime, buf, len, e);
    }
    free(buf);
    return rc;
}

int cov_emit_eval(cov_sink *k, const cov_config *c, int ph, const cov_world *w, int episode,
                  uint64_t total_steps, int64_t seq, const cov_eval_result *r, cov_error *e)
{
    cov_eval_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)total_steps * COV_UTIME_PER_STEP;
    m.episode = episode;
    m.step = 0;
    m.sender = 0;
    m.seq = seq;
    m.run = k->run;
    m.phase = ph;
    m.foi_name = (char *)(uintptr_t)c->phase[ph].field.name;
    m.fov_deg = w->fov_deg;
    m.starts = c->eval_starts;
    m.max_steps = c->eval_max_steps;
    m.successes = r->successes;
    m.success_rate = r->rate;
    m.mean_ratio = r->mean_ratio;
    m.median_ratio = r->median_ratio;
    int len = cov_eval_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)len);
    int got = buf ? cov_eval_t_encode(buf, 0, len, &m) : -1;
    return emit_sealed(k, "COV_EVAL", "cov.eval_t", m.utime, buf, len, got, e);
}

int cov_emit_episode(cov_sink *k, const cov_config *c, const cov_world *w,
                     const cov_episode_info *ep, int64_t seq, cov_error *e)
{
    int n = c->drones;
    int16_t xs[6][COV_MAX_DRONES];
    for (int i = 0; i < n; i++) {
        xs[0][i] = ep->start.p[i].x;
        xs[1][i] = ep->start.p[i].y;
        xs[2][i] = ep->start.p[i].z;
        xs[3][i] = ep->final.p[i].x;
        xs[4][i] = ep->final.p[i].y;
        xs[5][i] = ep->final.p[i].z;
    }
    cov_agent_params p;
    cov_agent_params_from(c, 0, &p);
    cov_view v;
    cov_look(w, &ep->final, &v);
    cov_episode_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)ep->total_steps * COV_UTIME_PER_STEP;
    m.episode = ep->episode;
    m.step = ep->steps;
    m.sender = -1;
    m.seq = seq;
    m.run = k->run;
    m.steps = ep->steps;
    m.optimal_steps = ep->optimal >= 0 ? ep->optimal : -1;
    m.success = (int8_t)ep->success;
    m.epsilon = cov_epsilon_of(&p, ep->total_steps, (uint64_t)ep->episode + 1);
    m.reward = ep->reward;
    m.coverage = v.coverage;
    m.overlap = v.overlap;
    m.foi_cells = w->foi_cells;
    m.fov_deg = w->fov_deg;
    /* a random field: "random-" and its cells' CRC-32 (cov_field_crc) */
    char rname[COV_NAME_MAX];
    snprintf(rname, sizeof rname, "%s-%08x", COV_FIELD_RANDOM, (unsigned)ep->field_crc);
    m.foi_name = (char *)(uintptr_t)(c->phase[ep->phase].random ? rname
                                                                 : c->phase[ep->phase].field.name);
    m.phase = ep->phase;
    m.total_steps = (int64_t)ep->total_steps;
    m.lp_solves = (int32_t)ep->lp_solves;
    m.lp_failures = (int32_t)ep->lp_failures;
    m.n_drones = (int8_t)n;
    m.start_x = xs[0];
    m.start_y = xs[1];
    m.start_z = xs[2];
    m.final_x = xs[3];
    m.final_y = xs[4];
    m.final_z = xs[5];
    int len = cov_episode_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)len);
    int got = buf ? cov_episode_t_encode(buf, 0, len, &m) : -1;
    return emit_sealed(k, "COV_EPISODE", "cov.episode_t", m.utime, buf, len, got, e);
}

/* A string of the run message must not hold control characters (the INI
 * text its line breaks): readers refuse them. */
static int plain_text(const cov_config *c, const char *what, const char *s, int lines,
                      cov_error *e)
{
    for (size_t i = 0; s[i]; i++) {
        unsigned char ch = (unsigned char)s[i];
        if ((ch < 0x20 && !(lines && ch == '\n')) || ch == 0x7f) {
            cov_error_set(e, "%s: COV_RUN: %s holds a control character (byte 0x%02x at "
                          "offset %zu): cannot describe the run", c->path, what, ch, i);
            return -1;
        }
    }
    return 0;
}

int cov_emit_run(cov_sink *k, const cov_config *c, const cov_run_info *info, cov_error *e)
{
    cov_run_info fresh = {"train", NULL, 0, 0, 0, c->seed};
    if (!info)
        info = &fresh;
    const int phases = c->change_episode >= 0 ? 2 : 1;
    int rc = -1;
    cov_world *w = malloc(sizeof *w);
    char *ini = NULL;
    unsigned char *buf = NULL;
    if (!w) {
        cov_error_fail(e, "%s: COV_RUN: out of memory", c->path);
        return -1;
    }
    int8_t cells[2][COV_MAX_X][COV_MAX_Y];
    int8_t *rows[2][COV_MAX_X];
    int8_t **planes[2];
    int32_t halves[2][COV_MAX_Z];
    int32_t *hp[2];
    char *names[2], *paths[2];
    double fov[2];
    int32_t foi_cells[2];
    for (int p = 0; p < phases; p++) {
        /* the world as the simulator core builds it: its footprints, not a copy of the rule */
        if (cov_config_world(c, p, w, e))
            goto done;
        const cov_field *f = &c->phase[p].field;
        for (int x = 0; x < c->nx; x++) {
            for (int y = 0; y < c->ny; y++)
                cells[p][x][y] = f->cell[x * c->ny + y] ? 1 : 0;
            rows[p][x] = cells[p][x];
        }
        planes[p] = rows[p];
        for (int z = 0; z < c->nz; z++)
            halves[p][z] = w->half[z];
        hp[p] = halves[p];
        names[p] = (char *)(uintptr_t)f->name;
        paths[p] = (char *)(uintptr_t)f->path;
        fov[p] = w->fov_deg;
        foi_cells[p] = c->phase[p].random ? 0 : w->foi_cells; /* random: none of its own */
        if (plain_text(c, p ? "[change] field" : "[world] field", f->path, 0, e))
            goto done;
    }
    int len = cov_config_ini(c, NULL, 0);
    ini = malloc((size_t)len + 1);
    if (!ini) {
        cov_error_fail(e, "%s: COV_RUN: out of memory", c->path);
        goto done;
    }
    cov_config_ini(c, ini, (size_t)len + 1);
    char *ov[COV_OVERRIDES_MAX];
    for (int i = 0; i < c->overrides.n; i++) {
        ov[i] = (char *)(uintptr_t)c->overrides.item[i];
        if (plain_text(c, "a command-line override", ov[i], 0, e))
            goto done;
    }
    const char *ckpt = info->checkpoint ? info->checkpoint : "";
    if (plain_text(c, "the configuration's path", c->path, 0, e) ||
        plain_text(c, "[experiment] name", c->name, 0, e) ||
        plain_text(c, "the checkpoint's path", ckpt, 0, e) ||
        plain_text(c, "the configuration", ini, 1, e))
        goto done;

    cov_run_t m;
    memset(&m, 0, sizeof m);
    m.utime = 0;
    m.episode = info->first_episode;
    m.step = 0;
    m.sender = -1;
    m.seq = 0;
    m.run = k->run;
    m.format = 1;
    m.version = (char *)(uintptr_t)COV_VERSION;
    m.commit = (char *)(uintptr_t)COV_GIT_COMMIT;
    m.kind = (char *)(uintptr_t)info->kind;
    m.checkpoint = (char *)(uintptr_t)ckpt;
    m.trained_episodes = info->trained_episodes;
    m.eval_episodes = info->eval_episodes;
    m.name = (char *)(uintptr_t)c->name;
    m.config_path = (char *)(uintptr_t)c->path;
    m.n_overrides = (int16_t)c->overrides.n;
    m.overrides = ov;
    m.config_ini = ini;
    m.seed = (int64_t)info->seed;
    m.nx = (int16_t)c->nx;
    m.ny = (int16_t)c->ny;
    m.nz = (int16_t)c->nz;
    m.drones = (int16_t)c->drones;
    m.max_steps = c->max_steps;
    m.episodes = c->episodes;
    m.change_episode = c->change_episode;
    m.reward = (char *)(uintptr_t)(c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    m.shaping = c->shaping;
    m.eval_every = c->eval_every;
    m.eval_starts = c->eval_starts;
    m.eval_max_steps = c->eval_max_steps;
    m.eval_seed = (int64_t)c->eval_seed;
    m.n_phases = (int8_t)phases;
    m.field_name = names;
    m.field_path = paths;
    m.fov_deg = fov;
    m.foi_cells = foi_cells;
    m.field = planes;
    m.half = hp;
    m.crc = 0;
    int size = cov_run_t_encoded_size(&m);
    if (size > COV_RUN_MAX_BYTES) {
        cov_error_set(e, "%s: COV_RUN: the run's description takes %d bytes, more than %d "
                      "(paths or overrides too long)", c->path, size, COV_RUN_MAX_BYTES);
        goto done;
    }
    buf = malloc((size_t)size);
    if (!buf || cov_run_t_encode(buf, 0, size, &m) != size) {
        cov_error_fail(e, "%s: cannot encode cov.run_t", c->path);
        goto done;
    }
    /* the CRC of every byte before it, then encoded again in place */
    uint32_t crc = cov_crc32(0, buf, (size_t)size - 4);
    m.crc = crc <= INT32_MAX ? (int32_t)crc : -(int32_t)~crc - 1;
    if (cov_run_t_encode(buf, 0, size, &m) != size) {
        cov_error_fail(e, "%s: cannot encode cov.run_t", c->path);
        goto done;
    }
    rc = k->fn(k->ctx, "COV_RUN", m.utime, buf, size, e);
done:
    free(buf);
    free(ini);
    free(w);
    return rc;
}
