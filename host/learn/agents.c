/* The agents of a run on a host: their parameters from a configuration,
 * their workspace from the heap (the agent core itself never allocates). */
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"

void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p)
{
    memset(p, 0, sizeof *p);
    cov_agent_params_paper(p, id, c->drones, c->nx, c->ny, c->nz, c->seed);
    p->gamma = c->gamma;
    p->alpha = c->alpha;
    p->eps_max = c->eps_max;
    p->eps_min = c->eps_min;
    p->eps_decay = c->eps_decay;
    p->method = c->method;
    if (c->method == COV_METHOD_IMPROVED) {
        p->alpha = c->imp_alpha;
        p->eps_min = c->imp_eps_min < c->eps_max ? c->imp_eps_min : c->eps_max;
    }
    p->eps_decay_episodes = c->eps_decay_episodes;
    p->q_init = c->q_init;
    p->lambda = c->lambda;
    p->step_cost = c->step_cost;
    p->share = c->imp_share;
    p->avoid_stay = c->imp_avoid_stay;
    p->view = c->imp_view;
}

cov_agent_status cov_agent_new(cov_agent *a, const cov_agent_params *p)
{
    memset(a, 0, sizeof *a);
    const size_t size = cov_agent_mem_size(p);
    if (size == 0)
        return COV_AGENT_E_PARAM;
    void *mem = malloc(size); /* malloc's alignment is at least 8 */
    if (!mem)
        return COV_AGENT_E_MEMORY;
    cov_agent_status st = cov_agent_init(a, p, mem, size);
    if (st != COV_AGENT_OK) {
        free(mem);
        memset(a, 0, sizeof *a);
    }
    return st;
}

void cov_agent_free(cov_agent *a)
{
    if (!a)
        return;
    free(a->ws); /* the workspace begins with its fixed part */
    memset(a, 0, sizeof *a);
}
