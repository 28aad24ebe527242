/* The tests' agents: cov_agent_init with a workspace from a static pool,
 * one slot per agent (an agent initialised again reuses its slot), so that
 * the tests need no allocation and leak nothing. */
#ifndef COV_TEST_AGENT_MEM_H
#define COV_TEST_AGENT_MEM_H

#include <stddef.h>

#include "cov/agent.h"

#ifndef TEST_AGENT_SLOTS
#define TEST_AGENT_SLOTS 8
#endif

static inline cov_agent_status test_agent_init(cov_agent *a, const cov_agent_params *p)
{
    static _Alignas(8) unsigned char pool[TEST_AGENT_SLOTS][COV_AGENT_MEM_MAX];
    static const cov_agent *owner[TEST_AGENT_SLOTS];
    int slot = -1;
    for (int k = 0; k < TEST_AGENT_SLOTS && slot < 0; k++)
        if (owner[k] == a)
            slot = k;
    for (int k = 0; k < TEST_AGENT_SLOTS && slot < 0; k++)
        if (!owner[k])
            slot = k;
    if (slot < 0)
        return COV_AGENT_E_MEMORY;
    owner[slot] = a;
    return cov_agent_init(a, p, pool[slot], sizeof pool[slot]);
}

#endif
