/* The optimal-length oracle of a world, as the host uses it: the fewest
 * joint steps from a start to a success state, by the mode its world
 * affords (decided from the world alone, so every program that plays the
 * world has the same oracle and the same values):
 *
 *   table   the joint state space fits COV_OPTIMAL_TABLE_STATES: a distance
 *           table of every state, by the sim core's backward search
 *           (cov_oracle_table_bw); every value exact;
 *   search  else, when the success states are few enough to list
 *           (cov_success_sets, at most COV_OPTIMAL_SETS_MAX sets): A* per
 *           start (cov/search.h) under COV_OPTIMAL_EXPANSIONS expansions;
 *           exact within them, past them an admissible lower bound, said so;
 *   bound   else: the sim core's lower bound (cov_lb_eval) for every start,
 *           in microseconds, said so.
 *
 * A value is a lower bound only where cov_optimal_get says so; the runs
 * count them (covtrain's and covrun's summary.txt), covsim check prints
 * each phase's mode. */
#ifndef COV_OPTIMAL_H
#define COV_OPTIMAL_H

#include <stdint.h>
#include <stdio.h>

#include "cov/config.h"
#include "cov/search.h"
#include "cov/sim.h"

typedef enum cov_optimal_mode {
    COV_OPTIMAL_TABLE = 0,
    COV_OPTIMAL_SEARCH = 1,
    COV_OPTIMAL_BOUND = 2
} cov_optimal_mode;

/* The table when the joint states fit (3 drones on 7x7x4: 3.2 million, 6 MB,
 * about 60 ms) */
#define COV_OPTIMAL_TABLE_STATES (1ull << 22)
/* the search's goal bound lists at most this many success sets, found in at
 * most this many steps of cov_success_sets */
#define COV_OPTIMAL_SETS_MAX 1024
#define COV_OPTIMAL_SETS_BUDGET 20000000LL
/* A* expansions per start (with the goal bound the searches of 3 and 4
 * drones on the paper's grids take 8-15 on average, at most 24 measured; 16
 * drones over a 36 x 36 spill on 64x64x8 about 530, a few milliseconds) */
#define COV_OPTIMAL_EXPANSIONS 2000

typedef struct cov_optimal {
    const cov_world *w;
    cov_optimal_mode mode;
    uint64_t nstates;   /* table mode: the joint states */
    int16_t *dist;      /* table mode */
    cov_lb *lb;         /* search and bound modes */
    uint32_t *sets;     /* the success sets (cov_success_sets) */
    int64_t nsets;
    int sets_status;    /* cov_success_sets's COV_SETS_* */
    cov_search search;  /* search mode */
    int bound;          /* 1: some values may be lower bounds (search or bound mode) */
    int status;         /* >= 0 ready (table: its largest distance); else COV_ORACLE_* */
} cov_optimal;

int cov_optimal_init(cov_optimal *o, const cov_world *w, cov_error *e);
/* The same, with a table kept in cache_dir (NULL: none): a file
 * oracle-<world digest>.dist that holds the table of exactly this world (its
 * grid, team, footprints and field, checked when read, with a CRC), read if
 * there, else computed and written (atomically; a file of that name that is
 * not such a table is left alone). *cached (may be NULL): 1 if the table
 * was read. An unwritable cache costs only the time. Only the table mode
 * reads or writes it. */
int cov_optimal_init_cached(cov_optimal *o, const cov_world *w, const char *cache_dir,
                            int *cached, cov_error *e);
/* The mode world w gets, without building anything (cheap). */
cov_optimal_mode cov_optimal_mode_of(const cov_world *w);
/* The oracle of one random field (field = random: one per episode and per
 * evaluation start): cov_optimal_init's table where it has at most
 * COV_OPTIMAL_FIELD_STATES states (exact, and cheap: 2 drones on 7 x 7 x 4,
 * 21,609 states), else the admissible bound alone (cov_lb, each value a
 * lower bound, cov_optimal_get's exact = 0). */
#define COV_OPTIMAL_FIELD_STATES 250000u
int cov_optimal_init_field(cov_optimal *o, const cov_world *w, cov_error *e);
/* The fewest joint steps from s to a success state, or a COV_ORACLE_* code;
 * *exact (may be NULL): 1 if it is exact, 0 if it is an admissible lower
 * bound. */
int cov_optimal_get(cov_optimal *o, const cov_state *s, int *exact);
/* cov_optimal_get without the kind. */
int cov_optimal_of(cov_optimal *o, const cov_state *s);
/* A short name of the mode: "table", "search", "bound". */
const char *cov_optimal_mode_str(cov_optimal_mode m);
void cov_optimal_free(cov_optimal *o);

/* 0 if world w has no success state (cov_optimal_init would say so), 1 if
 * it has one or it is not known; without a table where the success sets or
 * the keys decide it. -1 with e set if out of memory. */
int cov_optimal_coverable(const cov_world *w, cov_error *e);

/* How many of a run's episodes have an exact optimum and how many a lower
 * bound, from their starts (covrun's summary from the log; covtrain counts
 * as it runs, the same): start[k] and ok[k] (1: a start of episode k in
 * its phase), optimal[k] the optimum its message gave (< 0 unknown: not
 * counted). Only the phases whose oracle is not a table build one (the
 * others are exact). *tables: 1 if every phase's oracle is a table. -1
 * with e set on a failure. */
int cov_optimal_kinds(const cov_config *c, const cov_state *start, const char *ok,
                      const int *optimal, int *tables, int *exact, int *bounds, cov_error *e);

/* The lines of a run's summary.txt on its optima (covtrain's and covrun's
 * alike): none when every phase's oracle is a table (tables: every optimum
 * exact, as in the paper's experiments); else "optimal: exact" (no episode's
 * optimum is a bound), "lower_bound" (every known one is) or "mixed", and
 * "optimal_lower_bounds: K", the episodes whose optimum is a lower bound. */
void cov_optimal_summary(FILE *f, int tables, int exact, int bounds);
/* field = random: the summary's "field: random ..." line (nothing without). */
void cov_fields_summary(FILE *f, const cov_config *c);

#endif
