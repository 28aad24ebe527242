/* The drones' moves, the one home of the rule that the simulator plays,
 * the agent predicts (its afterstates) and the oracle searches:
 *
 *  - an individual action moves a drone one cell along an axis
 *    (enum cov_action), clipped to the grid: x in 0 .. nx-1, y in
 *    0 .. ny-1, altitude z in 1 .. nz-1 (z = 0 is the ground); a move
 *    past an edge leaves the drone where it is;
 *  - the joint action A = sum_i a_i 6^i (drone 0's action varies fastest);
 *  - the social convention: the drones move one at a time, drone 0 first;
 *    a drone whose target cell holds another drone at that moment (moved
 *    already or not) stays where it is.
 *
 * Header-only and portable (no I/O, no globals). */
#ifndef COV_MOVES_H
#define COV_MOVES_H

#include <stdint.h>

#include "cov/types.h"

static inline int cov_same_pos(cov_pos u, cov_pos v)
{
    return u.x == v.x && u.y == v.y && u.z == v.z;
}

/* Where action k takes a drone at t on an nx x ny x nz grid, alone (the
 * edge clipped; anything but an action: stays). */
static inline cov_pos cov_move1(cov_pos t, int k, int nx, int ny, int nz)
{
    switch (k) {
    case COV_XM: if (t.x > 0) t.x--; break;
    case COV_XP: if (t.x + 1 < nx) t.x++; break;
    case COV_YM: if (t.y > 0) t.y--; break;
    case COV_YP: if (t.y + 1 < ny) t.y++; break;
    case COV_ZM: if (t.z > 1) t.z--; break;
    case COV_ZP: if (t.z + 1 < nz) t.z++; break;
    default: break;
    }
    return t;
}

/* 6^n joint actions of n drones. */
static inline cov_joint cov_joint_count(int n)
{
    cov_joint c = 1;
    for (int i = 0; i < n; i++)
        c *= COV_NUM_ACTIONS;
    return c;
}

static inline void cov_joint_decode(int n, cov_joint joint, uint8_t act[])
{
    for (int i = 0; i < n; i++) {
        act[i] = (uint8_t)(joint % COV_NUM_ACTIONS);
        joint /= COV_NUM_ACTIONS;
    }
}

static inline cov_joint cov_joint_encode(int n, const uint8_t act[])
{
    cov_joint j = 0;
    for (int i = n - 1; i >= 0; i--)
        j = j * COV_NUM_ACTIONS + act[i];
    return j;
}

/* The social convention: drone i of n (in order, from 0) takes action
 * act[i] from p[i] unless its target cell holds another drone now. */
static inline void cov_moves_apply(int n, int nx, int ny, int nz, cov_pos p[],
                                   const uint8_t act[])
{
    for (int i = 0; i < n; i++) {
        const cov_pos t = cov_move1(p[i], act[i], nx, ny, nz);
        int blocked = 0;
        for (int j = 0; j < n; j++)
            blocked |= j != i && cov_same_pos(p[j], t);
        if (!blocked)
            p[i] = t;
    }
}

#endif
