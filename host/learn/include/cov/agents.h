/* The agents of a run on a host: their parameters from a configuration,
 * their workspace from the heap, their checkpoints (host/learn/agents.c). */
#ifndef COV_AGENTS_H
#define COV_AGENTS_H

#include <stdio.h>

#include "cov/agent.h"
#include "cov/ckpt.h"
#include "cov/config.h"

/* The agent parameters of a configuration: the paper's preset
 * (cov_agent_params_paper) with the configuration's learning keys. */
void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p);
/* The same for a team of n drones (a phase's: [change] drones). */
void cov_agent_params_team(const cov_config *c, int id, int n, cov_agent_params *p);

/* cov_agent_init with a workspace of cov_agent_mem_size(p) bytes from the
 * heap (COV_AGENT_E_MEMORY: none left); cov_agent_free releases it (a
 * zeroed or freed agent: nothing). */
cov_agent_status cov_agent_new(cov_agent *a, const cov_agent_params *p);
void cov_agent_free(cov_agent *a);

/* Reads a checkpoint into agent a (every copy and the learning state),
 * after checking that it fits the configuration: the dimensions (a team
 * that changes: the checkpoint holds the team of its next episode, and a
 * is made again for that team when it was made for the other), and the
 * training parameters (learn = 1) or only the world (learn = 0: a greedy
 * run). st receives the rest (episodes done, the start stream, the seed).
 * -1 with e naming the file and the first difference. */
int cov_ckpt_load_agent(const char *path, const cov_config *c, cov_agent *a, int learn,
                        cov_ckpt_state *st, cov_error *e);

/* Writes the checkpoint of drone `a`'s copies of every theta (bit-identical
 * to every drone's own, when the replicas agree); seed: the experiment seed
 * the streams came from. */
int cov_save_agent_ckpt(const char *path, const cov_config *c, const cov_agent *a,
                        int episodes_done, const cov_rng *starts, uint64_t seed, cov_error *e);

/* method = improved: the layout of c's agents (cov_agent_layout_of of a
 * temporary agent, built here: once a run, for the note and the summaries);
 * every field 0 for the paper's method, or if the agent cannot be built. */
void cov_layout_of(const cov_config *c, cov_agent_layout *L);
/* Its representation's tables as summary lines (improved_tilings,
 * improved_pair_cells_kept, improved_pair_cells_left_out and, for a team
 * over COV_IMP_ALLPAIRS_MAX drones, improved_pair_cells_reach); nothing for
 * the paper's method. */
void cov_layout_summary(FILE *f, const cov_agent_layout *L);
/* A note on stderr, "PROG: note: CONFIG: ...", when a table is left out. */
void cov_layout_note(const char *prog, const cov_config *c, const cov_agent_layout *L);

#endif
