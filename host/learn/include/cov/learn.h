/* Algorithm 1's host side, shared by the in-process trainer and the LCM
 * nodes so that both run it with the same operations in the same order:
 * one header per room of host/learn/. */
#ifndef COV_LEARN_H
#define COV_LEARN_H

#include "cov/agents.h"
#include "cov/episodes.h"
#include "cov/eval.h"
#include "cov/messages.h"
#include "cov/teamstep.h"

#endif
