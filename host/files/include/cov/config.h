/* Configuration and field files (file, line and key in every error, the
 * error type of cov/error.h). Host only: stdio. */
#ifndef COV_CONFIG_H
#define COV_CONFIG_H

#include <stdint.h>
#include "cov/error.h"
#include "cov/overrides.h"
#include "cov/parse.h"
#include "cov/sim.h"
#include "cov/fieldgen.h"

#define COV_NAME_MAX 64

/* The largest [learning] shaping weight: rewards stay within
 * COV_SHAPING_MAX (1 + gamma) + r of Eq. 1. */
#define COV_SHAPING_MAX 100.0

/* A field of interest as loaded from its CSV. */
typedef struct cov_field {
    char path[COV_PATH_MAX];
    char name[COV_NAME_MAX];     /* file name without directory and .csv */
    int rows, cols;              /* size of the CSV (<= grid) */
    uint8_t cell[COV_MAX_X * COV_MAX_Y]; /* cell[x * ny + y], padded to the grid */
} cov_field;

/* field = random: the value of [world] field or [change] field that draws
 * a new field every episode (cov/fieldgen.h) instead of reading a file */
#define COV_FIELD_RANDOM "random"

/* World parameters before and after the change. */
typedef struct cov_phase {
    cov_field field;             /* random: path and name "random", no cell */
    double fov_deg;
    int random;                  /* 1: field = random, a new field every episode */
    int drones;                  /* the team (phase 1: [change] drones, else the same) */
} cov_phase;


typedef struct cov_config {
    char path[COV_PATH_MAX];     /* the configuration file */
    char name[COV_NAME_MAX];     /* [experiment] name */
    /* [experiment] */
    int episodes;
    uint64_t seed;
    /* [world] */
    int nx, ny, nz, drones, max_steps;
    cov_phase phase[2];          /* 0: from episode 0; 1: from change_episode */
    /* [change] */
    int change_episode;          /* -1: no change */
    /* [learning] */
    double gamma, alpha, eps_max, eps_min, eps_decay;
    cov_reward_mode reward;
    double shaping;
    int method;                  /* COV_METHOD_PAPER (default) or COV_METHOD_IMPROVED */
    /* [improved]: used by method = improved only (in place of [learning]
     * alpha, epsilon_min, epsilon_decay) */
    double imp_alpha, imp_eps_min;
    double eps_decay_episodes;   /* epsilon's decay in episodes */
    double q_init;               /* initial value of every Q */
    double lambda;               /* Q(lambda)'s trace decay */
    double step_cost;            /* the learner's cost per step */
    int imp_share;               /* 1: the drones share U, the pairs P (cov_agent_params.share) */
    int imp_avoid_stay;          /* 1: greedy decisions avoid staying (.avoid_stay) */
    int imp_view;                /* 1: the drones map the field they see (.view) */
    int imp_cells;               /* 1: Q has the drones' and pairs' cells (.cells) */
    int imp_tiles;               /* coarser levels of the cells' tables (.tiles) */
    int imp_relative;            /* 1: the tables relative to the map (.relative) */
    /* field = random (in [world] or [change]): a new field of interest is
     * drawn for every episode of a phase whose field is random; 1 if any
     * phase's is (cov_agent_params.field_random) */
    int field_random;
    int imp_camera_inferred;     /* 1: each drone infers its camera from the images (.camera) */
    int imp_unseen;              /* 1: Q has the share of the ground never seen (.unseen) */
    int imp_recent;              /* W: Q has each drone's visits in its last W states (.recent) */
    /* [fields]: what a random field is made of (zero without one) */
    cov_fieldgen_spec fields;
    /* [evaluation] */
    int eval_every, eval_starts, eval_max_steps;
    uint64_t eval_seed;
    /* the command-line overrides it was loaded with, as given, in order */
    cov_overrides overrides;
} cov_config;

/* The defaults of [improved] (measured: docs/results.md). */
#define COV_IMPROVED_ALPHA 0.5
#define COV_IMPROVED_EPS_MIN 0.05
#define COV_IMPROVED_EPS_DECAY_EPISODES 100.0
#define COV_IMPROVED_LAMBDA 0.0
#define COV_IMPROVED_STEP_COST 0.01
#define COV_IMPROVED_SHARE 1
#define COV_IMPROVED_AVOID_STAY 1
#define COV_IMPROVED_VIEW 1
#define COV_IMPROVED_TILES 0


/* Loads a configuration file, then applies the overrides (paths in the file
 * are relative to the file's directory, paths in overrides to the working
 * directory). Validates everything and loads the field files. 0 on success,
 * -1 with e set to one message naming the file, line and key. */
int cov_config_load(cov_config *c, const char *path, const cov_overrides *o,
                    cov_error *e);

/* The configuration as INI text: every key of every section after every
 * override ([change] only with a change), numbers in their shortest exact
 * form, paths as resolved (relative to the working directory). Writes at
 * most size bytes (NUL-terminated) and returns the length of the whole text,
 * as snprintf does. */
int cov_config_ini(const cov_config *c, char *buf, size_t size);

/* Builds the world of phase p (0 or 1). 0 on success, -1 with e set. */
int cov_config_world(const cov_config *c, int p, cov_world *w, cov_error *e);

/* The team of the phase in force at an episode. */
static inline int cov_config_drones_at(const cov_config *c, int episode);
/* The phase in force at an episode. */
static inline int cov_config_phase_at(const cov_config *c, int episode)
{
    return (c->change_episode >= 0 && episode >= c->change_episode) ? 1 : 0;
}
static inline int cov_config_drones_at(const cov_config *c, int episode)
{
    return c->phase[cov_config_phase_at(c, episode)].drones;
}
/* 1: the team changes at the change ([change] drones) */
static inline int cov_config_team_changes(const cov_config *c)
{
    return c->change_episode >= 0 && c->phase[1].drones != c->phase[0].drones;
}

/* Reads a CSV of 0/1 values: row r, column c is ground cell x = r, y = c.
 * Fails on a missing file, a ragged row, a value other than 0 or 1, or more
 * rows/columns than the grid (nx, ny). 0 on success, -1 with e set. */
int cov_field_load(cov_field *f, const char *path, int nx, int ny, cov_error *e);


#endif
