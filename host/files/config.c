/* Experiment configuration: a small INI file read with libinih, plus
 * command-line overrides of the same keys. Every value is checked; an unknown
 * key, a duplicate, a malformed number or an out-of-range value is an error
 * that names the file, line and key. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ini.h>

#include "cov/agent.h"
#include "cov/config.h"

/* ------------------------------------------------------------------------ */

enum key_id {
    K_NAME, K_EPISODES, K_SEED,
    K_SX, K_SY, K_SZ, K_DRONES, K_FOV, K_FIELD, K_MAXSTEPS,
    K_CH_EPISODE, K_CH_FIELD, K_CH_FOV, K_CH_DRONES,
    K_GAMMA, K_ALPHA, K_EPSMAX, K_EPSMIN, K_EPSDECAY, K_REWARD, K_SHAPING, K_METHOD,
    K_IMP_ALPHA, K_IMP_EPSMIN, K_EPSDECAY_EP, K_QINIT, K_LAMBDA, K_STEPCOST, K_SHARE, K_AVOIDSTAY, K_VIEW,
    K_CELLS, K_TILES, K_RELATIVE, K_UNSEEN, K_RECENT, K_CAMERA,
    K_EV_EVERY, K_EV_STARTS, K_EV_MAXSTEPS, K_EV_SEED,
    K_FL_PARTS_MIN, K_FL_PARTS_MAX, K_FL_ALT_MIN, K_FL_ALT_MAX,
    K_COUNT
};

static const struct {
    const char *section, *key;
} keys[K_COUNT] = {
    [K_NAME] = {"experiment", "name"},
    [K_EPISODES] = {"experiment", "episodes"},
    [K_SEED] = {"experiment", "seed"},
    [K_SX] = {"world", "size_x"},
    [K_SY] = {"world", "size_y"},
    [K_SZ] = {"world", "size_z"},
    [K_DRONES] = {"world", "drones"},
    [K_FOV] = {"world", "fov_deg"},
    [K_FIELD] = {"world", "field"},
    [K_MAXSTEPS] = {"world", "max_steps"},
    [K_CH_EPISODE] = {"change", "episode"},
    [K_CH_FIELD] = {"change", "field"},
    [K_CH_FOV] = {"change", "fov_deg"},
    [K_CH_DRONES] = {"change", "drones"},
    [K_GAMMA] = {"learning", "gamma"},
    [K_ALPHA] = {"learning", "alpha"},
    [K_EPSMAX] = {"learning", "epsilon_max"},
    [K_EPSMIN] = {"learning", "epsilon_min"},
    [K_EPSDECAY] = {"learning", "epsilon_decay"},
    [K_REWARD] = {"learning", "reward"},
    [K_SHAPING] = {"learning", "shaping"},
    [K_METHOD] = {"learning", "method"},
    [K_IMP_ALPHA] = {"improved", "alpha"},
    [K_IMP_EPSMIN] = {"improved", "epsilon_min"},
    [K_EPSDECAY_EP] = {"improved", "epsilon_decay_episodes"},
    [K_QINIT] = {"improved", "q_init"},
    [K_LAMBDA] = {"improved", "lambda"},
    [K_STEPCOST] = {"improved", "step_cost"},
    [K_SHARE] = {"improved", "share"},
    [K_AVOIDSTAY] = {"improved", "avoid_stay"},
    [K_VIEW] = {"improved", "view"},
    [K_CELLS] = {"improved", "cells"},
    [K_TILES] = {"improved", "tiles"},
    [K_RELATIVE] = {"improved", "relative"},
    [K_UNSEEN] = {"improved", "unseen"},
    [K_RECENT] = {"improved", "recent"},
    [K_CAMERA] = {"improved", "camera"},
    [K_EV_EVERY] = {"evaluation", "every"},
    [K_EV_STARTS] = {"evaluation", "starts"},
    [K_EV_MAXSTEPS] = {"evaluation", "max_steps"},
    [K_EV_SEED] = {"evaluation", "seed"},
    [K_FL_PARTS_MIN] = {"fields", "parts_min"},
    [K_FL_PARTS_MAX] = {"fields", "parts_max"},
    [K_FL_ALT_MIN] = {"fields", "altitude_min"},
    [K_FL_ALT_MAX] = {"fields", "altitude_max"},
};

typedef struct loader {
    cov_config *c;
    cov_error *e;
    int failed;
    /* where each key was set, for later cross-checks: "file:line" */
    char where[K_COUNT][COV_PATH_MAX + 32];
    int set_in_file[K_COUNT];
    char field_path[2][COV_PATH_MAX];
    int field_random[2];    /* field = random in [world], [change] */
    /* line counting for the stream reader */
    FILE *fp;
    int lineno;
    int nul_line;           /* the first line holding a NUL byte (0: none) */
    char dir[COV_PATH_MAX]; /* directory of the file being read */
} loader;

static void resolve_path(char *out, size_t size, const char *dir, const char *path)
{
    if (path[0] == '/' || dir[0] == '\0')
        snprintf(out, size, "%s", path);
    else
        snprintf(out, size, "%s/%s", dir, path);
}

#define FAIL(...)                                 \
    do {                                          \
        cov_error_set(L->e, __VA_ARGS__);         \
        L->failed = 1;                            \
        return 0;                                 \
    } while (0)

/* Applies one key = value. where: "file:line" or "command line". */
static int apply(loader *L, const char *where, const char *dir, const char *section,
                 const char *name, const char *value)
{
    cov_config *c = L->c;
    int k;
    for (k = 0; k < K_COUNT; k++) {
        if (!strcmp(keys[k].section, section) && !strcmp(keys[k].key, name))
            break;
    }
    if (k == K_COUNT) {
        int known_section = 0;
        for (int j = 0; j < K_COUNT; j++)
            known_section |= !strcmp(keys[j].section, section);
        if (!known_section)
            FAIL("%s: unknown section [%s] (key '%s')", where, section, name);
        FAIL("%s: unknown key '%s' in section [%s]", where, name, section);
    }
    snprintf(L->where[k], sizeof L->where[k], "%s", where);
    const char *sec = keys[k].section, *key = keys[k].key;
    long iv = 0;
    double dv = 0;
    switch (k) {
    case K_NAME:
        if (strlen(value) == 0 || strlen(value) >= COV_NAME_MAX)
            FAIL("%s: [%s] %s: must be 1 to %d characters", where, sec, key, COV_NAME_MAX - 1);
        snprintf(c->name, sizeof c->name, "%s", value);
        return 1;
    case K_SEED:
    case K_EV_SEED: {
        uint64_t u;
        if (cov_parse_u64(value, &u))
            FAIL("%s: [%s] %s: '%s' is not a non-negative integer", where, sec, key, value);
        if (k == K_SEED)
            c->seed = u;
        else
            c->eval_seed = u;
        return 1;
    }
    case K_FIELD:
    case K_CH_FIELD:
        if (strlen(value) == 0)
            FAIL("%s: [%s] %s: empty path", where, sec, key);
        /* "random": a new field every episode (a file of that name: ./random) */
        L->field_random[k == K_CH_FIELD] = !strcmp(value, COV_FIELD_RANDOM);
        if (L->field_random[k == K_CH_FIELD])
            snprintf(L->field_path[k == K_CH_FIELD], sizeof L->field_path[0], "%s", value);
        else
            resolve_path(L->field_path[k == K_CH_FIELD], sizeof L->field_path[0], dir, value);
        return 1;
    case K_REWARD:
        if (!strcmp(value, "global"))
            c->reward = COV_REWARD_GLOBAL;
        else if (!strcmp(value, "shaped"))
            c->reward = COV_REWARD_SHAPED;
        else
            FAIL("%s: [%s] %s: '%s' is not one of: global, shaped", where, sec, key, value);
        return 1;
    case K_CAMERA:
        if (!strcmp(value, "announced"))
            c->imp_camera_inferred = 0;
        else if (!strcmp(value, "inferred"))
            c->imp_camera_inferred = 1;
        else
            FAIL("%s: [%s] %s: '%s' is not one of: announced, inferred", where, sec, key, value);
        return 1;
    case K_METHOD:
        if (!strcmp(value, "paper"))
            c->method = COV_METHOD_PAPER;
        else if (!strcmp(value, "improved"))
            c->method = COV_METHOD_IMPROVED;
        else
            FAIL("%s: [%s] %s: '%s' is not one of: paper, improved", where, sec, key, value);
        return 1;
    default:
        break;
    }

    /* integer keys: range per key */
    static const struct {
        int k;
        long lo, hi;
    } ints[] = {
        {K_EPISODES, 1, 100000000}, {K_SX, 1, COV_MAX_X}, {K_SY, 1, COV_MAX_Y},
        {K_SZ, 2, COV_MAX_Z}, {K_DRONES, 1, COV_MAX_DRONES}, {K_CH_DRONES, 1, COV_MAX_DRONES},
        {K_MAXSTEPS, 1, 100000000},
        {K_CH_EPISODE, 1, 100000000}, {K_EV_EVERY, 0, 100000000},
        {K_EV_STARTS, 1, 100000}, {K_EV_MAXSTEPS, 1, 100000000},
        {K_SHARE, 0, 1}, {K_AVOIDSTAY, 0, 1}, {K_VIEW, 0, 1},
        {K_CELLS, 0, 1}, {K_TILES, 0, COV_IMP_LEVELS - 1}, {K_RELATIVE, 0, 1},
        {K_UNSEEN, 0, 1}, {K_RECENT, 0, COV_RECENT_MAX},
        {K_FL_PARTS_MIN, 1, COV_MAX_DRONES}, {K_FL_PARTS_MAX, 1, COV_MAX_DRONES},
        {K_FL_ALT_MIN, 1, COV_MAX_Z - 1}, {K_FL_ALT_MAX, 1, COV_MAX_Z - 1},
    };
    for (size_t j = 0; j < sizeof ints / sizeof ints[0]; j++) {
        if (ints[j].k != k)
            continue;
        long lim = ints[j].hi;
        if (cov_parse_int(value, LONG_MIN, LONG_MAX, &iv))
            FAIL("%s: [%s] %s: '%s' is not an integer", where, sec, key, value);
        if (iv < ints[j].lo || iv > lim) {
            const char *why = "";
            if (k == K_SX)
                why = " (the compiled maximum COV_MAX_X; rebuild with -DCOV_MAX_X=N)";
            else if (k == K_SY)
                why = " (the compiled maximum COV_MAX_Y; rebuild with -DCOV_MAX_Y=N)";
            else if (k == K_SZ)
                why = " (the compiled maximum COV_MAX_Z; rebuild with -DCOV_MAX_Z=N)";
            else if (k == K_DRONES || k == K_CH_DRONES)
                why = " (the compiled maximum COV_MAX_DRONES; rebuild with -DCOV_MAX_DRONES=N)";
            FAIL("%s: [%s] %s: %ld is outside %ld .. %ld%s", where, sec, key, iv,
                 ints[j].lo, lim, iv > lim ? why : "");
        }
        int v = (int)iv;
        switch (k) {
        case K_EPISODES: c->episodes = v; break;
        case K_SX: c->nx = v; break;
        case K_SY: c->ny = v; break;
        case K_SZ: c->nz = v; break;
        case K_DRONES: c->drones = v; break;
        case K_CH_DRONES: c->phase[1].drones = v; break;
        case K_MAXSTEPS: c->max_steps = v; break;
        case K_CH_EPISODE: c->change_episode = v; break;
        case K_EV_EVERY: c->eval_every = v; break;
        case K_EV_STARTS: c->eval_starts = v; break;
        case K_EV_MAXSTEPS: c->eval_max_steps = v; break;
        case K_SHARE: c->imp_share = v; break;
        case K_AVOIDSTAY: c->imp_avoid_stay = v; break;
        case K_VIEW: c->imp_view = v; break;
        case K_CELLS: c->imp_cells = v; break;
        case K_TILES: c->imp_tiles = v; break;
        case K_RELATIVE: c->imp_relative = v; break;
        case K_UNSEEN: c->imp_unseen = v; break;
        case K_RECENT: c->imp_recent = v; break;
        case K_FL_PARTS_MIN: c->fields.parts_min = v; break;
        case K_FL_PARTS_MAX: c->fields.parts_max = v; break;
        case K_FL_ALT_MIN: c->fields.alt_min = v; break;
        case K_FL_ALT_MAX: c->fields.alt_max = v; break;
        default: break;
        }
        return 1;
    }

    /* real keys */
    if (cov_parse_double(value, &dv))
        FAIL("%s: [%s] %s: '%s' is not a number", where, sec, key, value);
    switch (k) {
    case K_FOV:
    case K_CH_FOV:
        if (!(dv > 0.0 && dv < 90.0))
            FAIL("%s: [%s] %s: %g degrees is outside (0, 90)", where, sec, key, dv);
        c->phase[k == K_CH_FOV].fov_deg = dv;
        break;
    case K_GAMMA:
        if (!(dv >= 0.0 && dv <= 1.0))
            FAIL("%s: [%s] %s: %g is outside [0, 1]", where, sec, key, dv);
        c->gamma = dv;
        break;
    case K_ALPHA:
    case K_IMP_ALPHA:
        if (!(dv > 0.0 && dv <= 1.0))
            FAIL("%s: [%s] %s: %g is outside (0, 1]", where, sec, key, dv);
        if (k == K_ALPHA)
            c->alpha = dv;
        else
            c->imp_alpha = dv;
        break;
    case K_EPSMAX:
    case K_EPSMIN:
    case K_IMP_EPSMIN:
        if (!(dv >= 0.0 && dv <= 1.0))
            FAIL("%s: [%s] %s: %g is outside [0, 1]", where, sec, key, dv);
        if (k == K_EPSMAX)
            c->eps_max = dv;
        else if (k == K_EPSMIN)
            c->eps_min = dv;
        else
            c->imp_eps_min = dv;
        break;
    case K_EPSDECAY:
        if (!(dv > 0.0 && dv <= 1e15))
            FAIL("%s: [%s] %s: %g is outside (0, 1e15] (steps)", where, sec, key, dv);
        c->eps_decay = dv;
        break;
    case K_EPSDECAY_EP:
        if (!(dv >= 0.0 && dv <= 1e15))
            FAIL("%s: [%s] %s: %g is outside [0, 1e15] (episodes; 0: per step, Eq. 5)",
                 where, sec, key, dv);
        c->eps_decay_episodes = dv;
        break;
    case K_QINIT:
        if (!(dv >= -1e6 && dv <= 1e6))
            FAIL("%s: [%s] %s: %g is outside [-1e6, 1e6]", where, sec, key, dv);
        c->q_init = dv;
        break;
    case K_LAMBDA:
        if (!(dv >= 0.0 && dv < 1.0))
            FAIL("%s: [%s] %s: %g is outside [0, 1)", where, sec, key, dv);
        c->lambda = dv;
        break;
    case K_STEPCOST:
        if (!(dv >= 0.0 && dv <= 1e3))
            FAIL("%s: [%s] %s: %g is outside [0, 1000]", where, sec, key, dv);
        c->step_cost = dv;
        break;
    case K_SHAPING:
        /* bounded so that every reward, and so theta, stays finite */
        if (!(dv >= 0.0 && dv <= COV_SHAPING_MAX))
            FAIL("%s: [%s] %s: %g is outside [0, %g]", where, sec, key, dv, COV_SHAPING_MAX);
        c->shaping = dv;
        break;
    default:
        FAIL("%s: [%s] %s: internal error: unhandled key", where, sec, key);
    }
    return 1;
}

static int key_index(const char *section, const char *name)
{
    for (int k = 0; k < K_COUNT; k++) {
        if (!strcmp(keys[k].section, section) && !strcmp(keys[k].key, name))
            return k;
    }
    return -1;
}

static int on_ini_entry(void *user, const char *section, const char *name,
                       const char *value)
{
    loader *L = user;
    if (L->failed)
        return 0;
    char where[COV_PATH_MAX + 32];
    snprintf(where, sizeof where, "%s:%d", L->c->path, L->lineno);
    int k = key_index(section, name);
    if (k >= 0 && L->set_in_file[k])
        FAIL("%s: [%s] %s given twice (first at %s)", where, section, name, L->where[k]);
    if (!apply(L, where, L->dir, section, name, value))
        return 0;
    L->set_in_file[k] = 1;
    return 1;
}

/* fgets that counts lines, so the handler knows where it is; lines longer
 * than inih's buffer are refused rather than split, and a NUL byte (which
 * would end a value silently where it stands) is refused, naming the line. */
static char *line_reader(char *str, int num, void *stream)
{
    loader *L = stream;
    int len = 0, ch = EOF, nul = 0;
    while (len < num - 1 && (ch = getc(L->fp)) != EOF) {
        nul |= ch == '\0';
        str[len++] = (char)ch;
        if (ch == '\n')
            break;
    }
    if (len == 0)
        return NULL;
    str[len] = '\0';
    L->lineno++;
    if (nul && !L->nul_line)
        L->nul_line = L->lineno;
    if ((len == num - 1 && str[len - 1] != '\n' && !feof(L->fp)) || nul) {
        /* make inih report a syntax error on this line */
        snprintf(str, (size_t)num, "%s", "\x01 line too long\n");
    }
    return str;
}

static void set_defaults(cov_config *c)
{
    memset(c, 0, sizeof *c);
    c->episodes = 500;
    c->seed = 1;
    c->max_steps = COV_DEFAULT_MAX_STEPS;
    c->change_episode = -1;
    /* the paper's learning settings (section 4.3): the agent's preset */
    cov_agent_params paper;
    cov_agent_params_paper(&paper, 0, 1, 1, 1, 2, 0);
    c->gamma = paper.gamma;
    c->alpha = paper.alpha;
    c->eps_max = paper.eps_max;
    c->eps_min = paper.eps_min;
    c->eps_decay = paper.eps_decay;
    c->reward = COV_REWARD_GLOBAL;
    c->shaping = 0.01;
    c->method = COV_METHOD_PAPER;
    /* [improved]: the settings measured best (docs/results.md) */
    c->imp_alpha = COV_IMPROVED_ALPHA;
    c->imp_eps_min = COV_IMPROVED_EPS_MIN;
    c->eps_decay_episodes = COV_IMPROVED_EPS_DECAY_EPISODES;
    c->lambda = COV_IMPROVED_LAMBDA;
    c->q_init = 0.0;
    c->step_cost = COV_IMPROVED_STEP_COST;
    c->imp_share = COV_IMPROVED_SHARE;
    c->imp_avoid_stay = COV_IMPROVED_AVOID_STAY;
    c->imp_view = COV_IMPROVED_VIEW;
    c->imp_cells = 1;
    c->imp_tiles = COV_IMPROVED_TILES < COV_IMP_LEVELS ? COV_IMPROVED_TILES : COV_IMP_LEVELS - 1;
    c->eval_every = 25;
    c->eval_starts = 50;
    c->eval_max_steps = 100;
    c->eval_seed = 12345;
    c->phase[1].fov_deg = -1.0; /* unset: inherit */
    c->phase[1].drones = -1;    /* unset: inherit */
}

static int apply_override(loader *L, const char *item)
{
    char buf[COV_PATH_MAX + 64];
    snprintf(buf, sizeof buf, "%s", item);
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq) {
        cov_error_set(L->e, "command line: '%s': expected section.key=value", item);
        L->failed = 1;
        return 0;
    }
    *eq = '\0';
    *dot = '\0';
    char where[COV_PATH_MAX + 32];
    snprintf(where, sizeof where, "command line (%.64s.%.64s)", buf, dot + 1);
    return apply(L, where, "", buf, dot + 1, eq + 1);
}

static void random_field(cov_phase *ph);
static int fields_check(loader *L, cov_error *e);

int cov_config_load(cov_config *c, const char *path, const cov_overrides *o, cov_error *e)
{
    loader L;
    memset(&L, 0, sizeof L);
    set_defaults(c);
    if (o)
        c->overrides = *o; /* remembered as given, for the run's description */
    L.c = c;
    L.e = e;
    snprintf(c->path, sizeof c->path, "%s", path);
    snprintf(L.dir, sizeof L.dir, "%s", path);
    char *slash = strrchr(L.dir, '/');
    if (slash)
        *slash = '\0';
    else
        L.dir[0] = '\0';
    /* default name: the file name without .ini */
    const char *base = strrchr(path, '/');
    snprintf(c->name, sizeof c->name, "%s", base ? base + 1 : path);
    char *dotini = strstr(c->name, ".ini");
    if (dotini && dotini[4] == '\0')
        *dotini = '\0';

    struct stat sb;
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) {
        cov_error_set(e, "%s: is a directory, not a configuration file", path);
        return -1;
    }
    L.fp = fopen(path, "r");
    if (!L.fp) {
        cov_error_set(e, "%s: cannot open configuration: %s", path, strerror(errno));
        return -1;
    }
    int rc = ini_parse_stream(line_reader, &L, on_ini_entry, &L);
    int read_errno = ferror(L.fp) ? errno : 0;
    fclose(L.fp);
    if (L.failed)
        return -1;
    if (read_errno) {
        cov_error_set(e, "%s: read error: %s", path, strerror(read_errno));
        return -1;
    }
    if (L.nul_line) {
        cov_error_set(e, "%s:%d: a NUL byte: a configuration is text", path, L.nul_line);
        return -1;
    }
    if (rc > 0) {
        cov_error_set(e, "%s:%d: syntax error: expected '[section]' or 'key = value'",
                      path, rc);
        return -1;
    }
    if (rc < 0) {
        cov_error_set(e, "%s: cannot read configuration", path);
        return -1;
    }
    for (int i = 0; o && i < o->n; i++) {
        if (!apply_override(&L, o->item[i]))
            return -1;
    }

    /* required keys */
    static const int required[] = {K_SX, K_SY, K_SZ, K_DRONES, K_FOV, K_FIELD};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
        int k = required[i];
        if (L.where[k][0] == '\0') {
            cov_error_set(e, "%s: missing required key '%s' in section [%s]", path,
                          keys[k].key, keys[k].section);
            return -1;
        }
    }
    /* a team that changes: every check of the team holds for both phases */
    const int team_change = L.where[K_CH_DRONES][0] != '\0';
    for (int ph = 0; ph < 1 + team_change; ph++) {
        const int n = ph ? c->phase[1].drones : c->drones;
        const int kd = ph ? K_CH_DRONES : K_DRONES;
        const char *sec = ph ? "change" : "world";
        if (n > c->nx * c->ny * (c->nz - 1)) {
            cov_error_set(e, "%s: [%s] drones: %d drones but only %d cells (%d x %d x %d "
                          "altitudes)", L.where[kd], sec, n, c->nx * c->ny * (c->nz - 1), c->nx,
                          c->ny, c->nz - 1);
            return -1;
        }
        if (n > COV_LP_MAX_DRONES &&
            (c->method == COV_METHOD_PAPER || c->reward != COV_REWARD_GLOBAL)) {
            /* a stage game of 6^n joint actions per step: the paper's theta has a
             * block per joint action, the LP a row per pair of actions */
            cov_error_set(e, "%s: [%s] drones: %d drones need [learning] method = improved with "
                          "reward = global (the %s solves a stage game of 6^%d joint actions: "
                          "at most %d drones, the build's COV_LP_MAX_DRONES)",
                          L.where[kd], sec, n,
                          c->method == COV_METHOD_PAPER ? "paper's method"
                                                        : "shaped reward's equilibrium",
                          n, COV_LP_MAX_DRONES);
            return -1;
        }
    }
    if (team_change && c->phase[1].drones != c->drones && c->method != COV_METHOD_IMPROVED) {
        /* the paper's theta has a block of features per joint action of
         * the whole team: no block of one team is another's */
        cov_error_set(e, "%s: [change] drones: the team changes from %d to %d drones, which "
                      "needs [learning] method = improved (the paper's method has a block of "
                      "theta per joint action of the whole team: nothing to carry over)",
                      L.where[K_CH_DRONES], c->drones, c->phase[1].drones);
        return -1;
    }
    if (c->eps_min > c->eps_max) {
        cov_error_set(e, "%s: [learning] epsilon_min: %g is above epsilon_max = %g",
                      L.where[K_EPSMIN][0] ? L.where[K_EPSMIN] : path, c->eps_min, c->eps_max);
        return -1;
    }
    /* [improved] share: the drones' tables are one only when the reward
     * does not tell the drones apart (the global one); the default follows */
    if (L.where[K_SHARE][0] == '\0') {
        c->imp_share = c->reward == COV_REWARD_GLOBAL ? COV_IMPROVED_SHARE : 0;
    } else if (c->imp_share && c->reward != COV_REWARD_GLOBAL) {
        cov_error_set(e, "%s: [improved] share = 1 needs [learning] reward = global (with the "
                      "shaped reward each drone's reward is its own; share = 0)",
                      L.where[K_SHARE]);
        return -1;
    }
    if (c->imp_relative && !c->imp_view) {
        cov_error_set(e, "%s: [improved] relative = 1 needs view = 1 (its tables are of the "
                      "drones' map)", L.where[K_RELATIVE][0] ? L.where[K_RELATIVE] : path);
        return -1;
    }
    if (c->imp_unseen && !c->imp_view) {
        cov_error_set(e, "%s: [improved] unseen = 1 needs view = 1 (its term is of the "
                      "drones' map)", L.where[K_UNSEEN][0] ? L.where[K_UNSEEN] : path);
        return -1;
    }
    if (c->imp_recent && c->method != COV_METHOD_IMPROVED) {
        cov_error_set(e, "%s: [improved] recent = %d needs method = improved (its term is one "
                      "of the improved Q's)", L.where[K_RECENT][0] ? L.where[K_RECENT] : path,
                      c->imp_recent);
        return -1;
    }
    if (c->imp_camera_inferred && !(c->imp_view && c->method == COV_METHOD_IMPROVED)) {
        cov_error_set(e, "%s: [improved] camera = inferred needs method = improved and view = 1 "
                      "(the camera is measured from the images the map takes)",
                      L.where[K_CAMERA][0] ? L.where[K_CAMERA] : path);
        return -1;
    }
    int has_change_key = L.where[K_CH_FIELD][0] || L.where[K_CH_FOV][0] || L.where[K_CH_DRONES][0];
    if (L.where[K_CH_EPISODE][0] == '\0' && has_change_key) {
        cov_error_set(e, "%s: [change] needs 'episode' (the first episode of the change)", path);
        return -1;
    }
    if (L.where[K_CH_EPISODE][0]) {
        if (!has_change_key) {
            cov_error_set(e, "%s: [change] episode: nothing changes: give 'field', 'fov_deg' "
                          "and/or 'drones'",
                          L.where[K_CH_EPISODE]);
            return -1;
        }
    }

    /* fields */
    if (L.field_random[0])
        random_field(&c->phase[0]);
    else if (cov_field_load(&c->phase[0].field, L.field_path[0], c->nx, c->ny, e))
        return -1;
    if (c->change_episode >= 0 && L.field_path[1][0]) {
        if (L.field_random[1])
            random_field(&c->phase[1]);
        else if (cov_field_load(&c->phase[1].field, L.field_path[1], c->nx, c->ny, e))
            return -1;
    } else {
        c->phase[1].field = c->phase[0].field;
        c->phase[1].random = c->phase[0].random;
    }
    if (c->phase[1].fov_deg < 0 || c->change_episode < 0)
        c->phase[1].fov_deg = c->phase[0].fov_deg;
    c->phase[0].drones = c->drones;
    if (c->phase[1].drones < 0 || c->change_episode < 0)
        c->phase[1].drones = c->drones;
    return fields_check(&L, e);
}

/* A phase whose field is drawn every episode: named "random", no cells. */
static void random_field(cov_phase *ph)
{
    memset(&ph->field, 0, sizeof ph->field);
    snprintf(ph->field.path, sizeof ph->field.path, "%s", COV_FIELD_RANDOM);
    snprintf(ph->field.name, sizeof ph->field.name, "%s", COV_FIELD_RANDOM);
    ph->random = 1;
}

/* [fields]: given only with a random field, its ranges within the team and
 * the altitudes, and a field the team covers drawable in every random
 * phase (cov_fieldgen_check). */
static int fields_check(loader *L, cov_error *e)
{
    cov_config *c = L->c;
    const int phases = c->change_episode >= 0 ? 2 : 1;
    c->field_random = c->phase[0].random || (phases == 2 && c->phase[1].random);
    const int fk[4] = {K_FL_PARTS_MIN, K_FL_PARTS_MAX, K_FL_ALT_MIN, K_FL_ALT_MAX};
    if (!c->field_random) {
        for (int i = 0; i < 4; i++)
            if (L->where[fk[i]][0]) {
                cov_error_set(e, "%s: [fields] %s: no field is random (give [world] field = "
                              "random or [change] field = random)", L->where[fk[i]],
                              keys[fk[i]].key);
                return -1;
            }
        memset(&c->fields, 0, sizeof c->fields);
        return 0;
    }
    /* a part is one drone's footprint: the smallest team of a random phase
     * bounds the parts ([change] drones) */
    int team = c->drones, team_p = 0;
    for (int p = 0; p < phases; p++)
        if (c->phase[p].random && c->phase[p].drones < team) {
            team = c->phase[p].drones;
            team_p = p;
        }
    cov_fieldgen_spec *s = &c->fields;
    if (!L->where[K_FL_PARTS_MIN][0])
        s->parts_min = 1;
    if (!L->where[K_FL_PARTS_MAX][0])
        s->parts_max = team;
    if (!L->where[K_FL_ALT_MIN][0])
        s->alt_min = 1;
    if (!L->where[K_FL_ALT_MAX][0])
        s->alt_max = c->nz - 1;
    const char *pmax = L->where[K_FL_PARTS_MAX][0] ? L->where[K_FL_PARTS_MAX] : c->path;
    const char *amax = L->where[K_FL_ALT_MAX][0] ? L->where[K_FL_ALT_MAX] : c->path;
    if (s->parts_max > team) {
        cov_error_set(e, "%s: [fields] parts_max: %d is above %s drones = %d (a part is "
                      "one drone's footprint)", pmax, s->parts_max, team_p ? "[change]" : "[world]",
                      team);
        return -1;
    }
    if (s->parts_min > s->parts_max) {
        cov_error_set(e, "%s: [fields] parts_min: %d is above parts_max = %d",
                      L->where[K_FL_PARTS_MIN][0] ? L->where[K_FL_PARTS_MIN] : pmax,
                      s->parts_min, s->parts_max);
        return -1;
    }
    if (s->alt_max > c->nz - 1) {
        cov_error_set(e, "%s: [fields] altitude_max: %d is above the highest altitude, "
                      "[world] size_z - 1 = %d", amax, s->alt_max, c->nz - 1);
        return -1;
    }
    if (s->alt_min > s->alt_max) {
        cov_error_set(e, "%s: [fields] altitude_min: %d is above altitude_max = %d",
                      L->where[K_FL_ALT_MIN][0] ? L->where[K_FL_ALT_MIN] : amax, s->alt_min,
                      s->alt_max);
        return -1;
    }
    cov_world *w = malloc(sizeof *w);
    if (!w) {
        cov_error_fail(e, "%s: out of memory", c->path);
        return -1;
    }
    uint8_t all[COV_MAX_X * COV_MAX_Y];
    memset(all, 1, sizeof all);
    int rc = 0;
    for (int p = 0; p < phases && rc == 0; p++) {
        if (!c->phase[p].random)
            continue;
        cov_status st = cov_world_init(w, c->nx, c->ny, c->nz, c->phase[p].drones,
                                       c->phase[p].fov_deg, all, c->max_steps);
        if (st != COV_OK) {
            cov_error_set(e, "%s: %s", c->path, cov_status_str(st));
            rc = -1;
        } else if (cov_fieldgen_check(w, s, NULL) != COV_FIELDGEN_OK) {
            const char *at = L->where[K_FL_PARTS_MIN][0]   ? L->where[K_FL_PARTS_MIN]
                             : L->where[K_FL_ALT_MIN][0]   ? L->where[K_FL_ALT_MIN]
                             : L->where[K_DRONES];
            cov_error_set(e, "%s: [fields] parts_min: no random field for %d drones on %d x %d "
                          "at %g degrees (%s field): %d footprints at altitude_min = %d "
                          "(half-width %d) and the other drones at altitude 1 (half-width %d) "
                          "do not fit on the grid without overlap", at, c->phase[p].drones, c->nx,
                          c->ny, c->phase[p].fov_deg, p ? "[change]" : "[world]",
                          s->parts_min, s->alt_min, w->half[s->alt_min], w->half[1]);
            rc = -1;
        }
    }
    free(w);
    return rc;
}

int cov_config_world(const cov_config *c, int p, cov_world *w, cov_error *e)
{
    const cov_phase *ph = &c->phase[p];
    /* a random field: every cell until an episode's field is drawn */
    uint8_t all[COV_MAX_X * COV_MAX_Y];
    if (ph->random)
        memset(all, 1, sizeof all);
    cov_status st = cov_world_init(w, c->nx, c->ny, c->nz, ph->drones, ph->fov_deg,
                                   ph->random ? all : ph->field.cell, c->max_steps);
    if (st != COV_OK) {
        cov_error_set(e, "%s: %s", st == COV_E_FOI_EMPTY ? ph->field.path : c->path,
                      cov_status_str(st));
        return -1;
    }
    cov_reward_params r = {c->reward, c->shaping, c->gamma};
    cov_world_set_reward(w, &r);
    return 0;
}

/* ------------------------------------------------------------------------ */
/* The configuration as INI text (the COV_RUN message's config_ini). */

typedef struct text {
    char *buf;
    size_t size, len; /* len: the whole text so far, even past size */
} text;

static void put(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    size_t room = t->len < t->size ? t->size - t->len : 0;
    int n = vsnprintf(room ? t->buf + t->len : NULL, room, fmt, ap);
    va_end(ap);
    if (n > 0)
        t->len += (size_t)n;
}

/* A whole number as one ("30", "10000"), else the shortest %g form that
 * reads back as the same double ("0.9", not 0.90000000000000002). */
static void real_str(char *out, size_t size, double v)
{
    if (v == floor(v) && fabs(v) < 1e15) {
        snprintf(out, size, "%.0f", v);
        return;
    }
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(out, size, "%.*g", prec, v);
        if (strtod(out, NULL) == v)
            return;
    }
}

static void put_key(text *t, int k, const char *value)
{
    put(t, "%s = %s\n", keys[k].key, value);
}

static void put_int(text *t, int k, long long v)
{
    char b[32];
    snprintf(b, sizeof b, "%lld", v);
    put_key(t, k, b);
}

static void put_u64(text *t, int k, uint64_t v)
{
    char b[32];
    snprintf(b, sizeof b, "%llu", (unsigned long long)v);
    put_key(t, k, b);
}

static void put_real(text *t, int k, double v)
{
    char b[40];
    real_str(b, sizeof b, v);
    put_key(t, k, b);
}

int cov_config_ini(const cov_config *c, char *buf, size_t size)
{
    text t = {buf, size, 0};
    if (size)
        buf[0] = '\0';
    put(&t, "# %s after every override: every key, paths relative to the working "
        "directory of the run\n", c->path);
    put(&t, "[%s]\n", keys[K_NAME].section);
    put_key(&t, K_NAME, c->name);
    put_int(&t, K_EPISODES, c->episodes);
    put_u64(&t, K_SEED, c->seed);
    put(&t, "\n[%s]\n", keys[K_SX].section);
    put_int(&t, K_SX, c->nx);
    put_int(&t, K_SY, c->ny);
    put_int(&t, K_SZ, c->nz);
    put_int(&t, K_DRONES, c->drones);
    put_real(&t, K_FOV, c->phase[0].fov_deg);
    put_key(&t, K_FIELD, c->phase[0].field.path);
    put_int(&t, K_MAXSTEPS, c->max_steps);
    if (c->change_episode >= 0) {
        put(&t, "\n[%s]\n", keys[K_CH_EPISODE].section);
        put_int(&t, K_CH_EPISODE, c->change_episode);
        put_key(&t, K_CH_FIELD, c->phase[1].field.path);
        put_real(&t, K_CH_FOV, c->phase[1].fov_deg);
        if (c->phase[1].drones != c->drones) /* (a run without the key: its text as before) */
            put_int(&t, K_CH_DRONES, c->phase[1].drones);
    }
    put(&t, "\n[%s]\n", keys[K_GAMMA].section);
    put_real(&t, K_GAMMA, c->gamma);
    put_real(&t, K_ALPHA, c->alpha);
    put_real(&t, K_EPSMAX, c->eps_max);
    put_real(&t, K_EPSMIN, c->eps_min);
    put_real(&t, K_EPSDECAY, c->eps_decay);
    put_key(&t, K_REWARD, c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    put_real(&t, K_SHAPING, c->shaping);
    put_key(&t, K_METHOD, c->method == COV_METHOD_IMPROVED ? "improved" : "paper");
    put(&t, "\n[%s]\n", keys[K_IMP_ALPHA].section);
    put_real(&t, K_IMP_ALPHA, c->imp_alpha);
    put_real(&t, K_IMP_EPSMIN, c->imp_eps_min);
    put_real(&t, K_EPSDECAY_EP, c->eps_decay_episodes);
    put_real(&t, K_QINIT, c->q_init);
    put_real(&t, K_LAMBDA, c->lambda);
    put_real(&t, K_STEPCOST, c->step_cost);
    put_int(&t, K_SHARE, c->imp_share);
    put_int(&t, K_AVOIDSTAY, c->imp_avoid_stay);
    put_int(&t, K_VIEW, c->imp_view);
    put_int(&t, K_CELLS, c->imp_cells);
    put_int(&t, K_TILES, c->imp_tiles);
    put_int(&t, K_RELATIVE, c->imp_relative);
    put_int(&t, K_UNSEEN, c->imp_unseen);
    if (c->imp_recent) /* (0, the default: the text as before) */
        put_int(&t, K_RECENT, c->imp_recent);
    if (c->imp_camera_inferred) /* (announced, the default: the text as before) */
        put_key(&t, K_CAMERA, "inferred");
    put(&t, "\n[%s]\n", keys[K_EV_EVERY].section);
    put_int(&t, K_EV_EVERY, c->eval_every);
    put_int(&t, K_EV_STARTS, c->eval_starts);
    put_int(&t, K_EV_MAXSTEPS, c->eval_max_steps);
    put_u64(&t, K_EV_SEED, c->eval_seed);
    if (c->field_random) {
        put(&t, "\n[%s]\n", keys[K_FL_PARTS_MIN].section);
        put_int(&t, K_FL_PARTS_MIN, c->fields.parts_min);
        put_int(&t, K_FL_PARTS_MAX, c->fields.parts_max);
        put_int(&t, K_FL_ALT_MIN, c->fields.alt_min);
        put_int(&t, K_FL_ALT_MAX, c->fields.alt_max);
    }
    return t.len > (size_t)INT_MAX ? INT_MAX : (int)t.len;
}
