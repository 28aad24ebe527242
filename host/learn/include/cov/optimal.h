/* The optimal-length oracle of a world, as the host uses it: the exact
 * minimum number of joint steps from a start to a success state, by a table
 * of every joint state or a BFS per start (sim core), in heap memory. */
#ifndef COV_OPTIMAL_H
#define COV_OPTIMAL_H

#include <stdint.h>

#include "cov/config.h"
#include "cov/sim.h"

/* Optimal episode lengths for one world: a distance table of every joint
 * state when the state space is small (2 drones on the paper's grids), else a
 * breadth-first search per start. */
typedef struct cov_optimal {
    const cov_world *w;
    uint64_t nstates;
    int16_t *dist;      /* table mode */
    uint32_t *queue;    /* bfs mode */
    uint64_t *seen;
    /* bound mode (4+ drones, no table): every success state; the value is
     * an admissible lower bound, not the exact length */
    cov_state *succ;
    size_t nsucc;
    int bound;          /* 1: cov_optimal_of returns a lower bound */
    int status;         /* >= 0: table built (its largest distance); else COV_ORACLE_* */
} cov_optimal;

/* Joint-state budgets: the table when states * joint actions fits the first,
 * per-start BFS when states fit the second. */
#define COV_OPTIMAL_TABLE_WORK 128000000ull
#define COV_OPTIMAL_BFS_STATES 40000000ull
/* the table's successor workspace, when it fits (2 drones on 7x7x4: 5.5 MB) */
#define COV_OPTIMAL_SUCC_BYTES (64ull << 20)
/* 4+ drones with no table: at most this many success states are kept for
 * the lower bound (min over success states of the largest per-drone L1
 * distance: a drone moves one cell per step, blocking only delays) */
#define COV_OPTIMAL_BOUND_SUCC 100000u

int cov_optimal_init(cov_optimal *o, const cov_world *w, cov_error *e);
/* cov_oracle_table_ws's table (the same distances, tested), its successors
 * from a table of single moves instead of cov_step per joint action; with
 * succ NULL (no workspace) they are computed again in every sweep, as
 * cov_oracle_table does. */
int cov_optimal_table_fast(const cov_world *w, int16_t *dist, uint64_t nstates, uint32_t *succ);
/* The same, with a table kept in cache_dir (NULL: none): a file
 * oracle-<world digest>.dist that holds the table of exactly this world (its
 * grid, team, footprints and field, checked when read, with a CRC), read if
 * there, else computed and written (atomically; a file of that name that is
 * not such a table is left alone). *cached (may be NULL): 1 if the table
 * was read. An unwritable cache costs only the time. */
int cov_optimal_init_cached(cov_optimal *o, const cov_world *w, const char *cache_dir,
                            int *cached, cov_error *e);
/* Minimum joint steps from s to a success state (in bound mode a lower
 * bound of it), or a COV_ORACLE_* code. */
int cov_optimal_of(cov_optimal *o, const cov_state *s);
void cov_optimal_free(cov_optimal *o);

#endif
