/* The oracle's search per start, for worlds whose joint state space is too
 * large for a table (host/learn/search.c): A* over the move rule, one drone's
 * move at a time, under a hard budget of expansions. Within the budget its
 * value is exact (the BFS's); past it the value is an admissible lower bound
 * and is said to be one. */
#ifndef COV_SEARCH_H
#define COV_SEARCH_H

#include <stdint.h>

#include "cov/error.h"
#include "cov/sim.h"

/* The goal bound: with the world's success sets (cov_success_sets, all of
 * them), min over the sets of the least T such that the drones can be
 * given the set's cells one each, every drone within T moves (L1) of its
 * cell (a bottleneck assignment). The final state is an assignment of one
 * set, and a drone needs at least the L1 distance in moves; so it bounds
 * the episode from below, and dominates cov_lb's bound (each field cell is
 * seen from one of the set's cells). moved: as cov_lb_eval. nsets 0: 0. */
int cov_goal_bound(const cov_world *w, const uint32_t *sets, int64_t nsets,
                   const cov_pos p[], int moved);

typedef struct cov_search_node cov_search_node;

typedef struct cov_search {
    const cov_world *w;
    const cov_lb *lb;
    const uint32_t *sets;     /* the success sets (all of them), or NULL */
    int64_t nsets;
    cov_pos *cells;           /* the sets as cells */
    int64_t last;             /* the set least at the last node (tried first) */
    int64_t budget;           /* expansions per start */
    /* the workspace, sized by the budget: nodes, their positions, a hash of
     * (positions, next drone), the open list */
    int64_t cap;
    cov_search_node *node;
    cov_pos *pos;
    int64_t *hash;
    uint64_t hmask;
    int64_t *heap;
    int64_t nnodes, nheap;
    int64_t expanded;         /* expansions of the last start */
} cov_search;

/* A search of world w with bound lb and the success sets (NULL: none),
 * budget expansions per start (>= 1). -1 with e set if out of memory. The
 * world, lb and sets must outlive it. */
int cov_search_init(cov_search *S, const cov_world *w, const cov_lb *lb, const uint32_t *sets,
                    int64_t nsets, int64_t budget, cov_error *e);
/* The fewest joint steps from s to a success state: *exact = 1 and the
 * BFS's value (0 if s is one; COV_ORACLE_UNREACHABLE if the search ran out
 * of states); or *exact = 0 and an admissible lower bound, the least f = g +
 * h of the open list when the budget ran out. Deterministic. */
int cov_search_run(cov_search *S, const cov_state *s, int *exact);
/* The heuristic of the search: cov_goal_bound with the success sets (it is
 * at least cov_lb_eval's bound), else cov_lb_eval. floor: a value it is
 * known not to be below (the search's parent's f - g: the bound is
 * consistent), which only saves work. */
int cov_search_h(cov_search *S, const cov_pos p[], int moved, int floor);
void cov_search_free(cov_search *S);

#endif
