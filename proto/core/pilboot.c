/* The boot record of the serial link (cov/pilboot.h). */
#include "cov/pilboot.h"

#include <string.h>

#include "cov/cov_config.h"

uint32_t cov_pilboot_build_flags(void)
{
    return (COV_LP_FLOAT ? COV_PILBOOT_LP_FLOAT : 0u) |
           (COV_REAL_DOUBLE ? COV_PILBOOT_REAL_DOUBLE : 0u);
}

static void put(uint8_t *b, int *at, uint64_t v, int bytes)
{
    for (int k = 0; k < bytes; k++)
        b[(*at)++] = (uint8_t)(v >> (8 * k));
}

static void put_f64(uint8_t *b, int *at, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    put(b, at, u, 8);
}

static uint64_t get(const uint8_t *b, int *at, int bytes)
{
    uint64_t v = 0;
    for (int k = 0; k < bytes; k++)
        v |= (uint64_t)b[(*at)++] << (8 * k);
    return v;
}

static int32_t get_i32(const uint8_t *b, int *at)
{
    return (int32_t)(uint32_t)get(b, at, 4);
}

static double get_f64(const uint8_t *b, int *at)
{
    uint64_t u = get(b, at, 8);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

int cov_pilboot_encode(const cov_pilboot *B, uint8_t *buf)
{
    const cov_agent_params *p = &B->p;
    int at = 0;
    memset(buf, 0, COV_PILBOOT_SIZE);
    put(buf, &at, COV_PILBOOT_MAGIC, 4);
    put(buf, &at, COV_PILBOOT_VERSION, 4);
    put(buf, &at, (uint32_t)p->id, 4);
    put(buf, &at, (uint32_t)p->n, 4);
    put(buf, &at, (uint32_t)p->nx, 4);
    put(buf, &at, (uint32_t)p->ny, 4);
    put(buf, &at, (uint32_t)p->nz, 4);
    put(buf, &at, (uint32_t)p->method, 4);
    put(buf, &at, (uint32_t)B->episodes, 4);
    put(buf, &at, (uint32_t)p->lp.max_pivots, 4);
    put(buf, &at, (uint32_t)p->lp.bland_after, 4);
    put(buf, &at, B->build, 4);
    put_f64(buf, &at, p->gamma);
    put_f64(buf, &at, p->alpha);
    put_f64(buf, &at, p->eps_max);
    put_f64(buf, &at, p->eps_min);
    put_f64(buf, &at, p->eps_decay);
    put_f64(buf, &at, p->eps_decay_episodes);
    put_f64(buf, &at, p->q_init);
    put_f64(buf, &at, p->lambda);
    put_f64(buf, &at, p->step_cost);
    put_f64(buf, &at, p->lp.abs_tol);
    put_f64(buf, &at, p->lp.rel_tol);
    put(buf, &at, p->shared_seed, 8);
    put(buf, &at, (uint64_t)B->run, 8);
    put_f64(buf, &at, p->lp.single_abs_tol);
    put_f64(buf, &at, p->lp.single_rel_tol);
    put(buf, &at, (uint32_t)B->rejoin, 4);
    /* at == 48 + 11 * 8 + 16 + 16 + 4 = 172: the improved method's flags
     * (bit 0 share, bit 1 avoid_stay, bit 2 view, bit 3 cells, bit 4
     * identical, bits 5-6 tiles, bit 7 relative, bit 8 field_random, bit 9
     * unseen, bit 10 camera_inferred, bits 11-14 recent), then its success
     * reward, ending at
     * COV_PILBOOT_SIZE = 184 */
    put(buf, &at,
        (uint32_t)((p->share ? 1u : 0u) | (p->avoid_stay ? 2u : 0u) | (p->view ? 4u : 0u) |
                   (p->cells ? 8u : 0u) | (p->identical ? 16u : 0u) |
                   ((uint32_t)p->tiles & 3u) << 5 | (p->relative ? 128u : 0u) |
                   (p->field_random ? 256u : 0u) | (p->unseen ? 512u : 0u) |
                   (p->camera_inferred ? 1024u : 0u) | ((uint32_t)p->recent & 15u) << 11),
        4);
    put_f64(buf, &at, p->success_reward);
    /* 184: the key, 212 */
    put(buf, &at, (uint32_t)B->authed, 4);
    for (int k = 0; k < COV_AUTH_KEY_SIZE; k++)
        buf[at++] = B->key[k];
    put(buf, &at, B->stamp_base, 8);
    return COV_PILBOOT_SIZE;
}

int cov_pilboot_decode(const uint8_t *buf, int len, cov_pilboot *B)
{
    if (len != COV_PILBOOT_SIZE)
        return -1;
    int at = 0;
    if (get(buf, &at, 4) != COV_PILBOOT_MAGIC || get(buf, &at, 4) != COV_PILBOOT_VERSION)
        return -1;
    memset(B, 0, sizeof *B);
    cov_agent_params *p = &B->p;
    p->id = get_i32(buf, &at);
    p->n = get_i32(buf, &at);
    p->nx = get_i32(buf, &at);
    p->ny = get_i32(buf, &at);
    p->nz = get_i32(buf, &at);
    p->method = get_i32(buf, &at);
    B->episodes = get_i32(buf, &at);
    p->lp.max_pivots = get_i32(buf, &at);
    p->lp.bland_after = get_i32(buf, &at);
    B->build = (uint32_t)get(buf, &at, 4);
    p->gamma = get_f64(buf, &at);
    p->alpha = get_f64(buf, &at);
    p->eps_max = get_f64(buf, &at);
    p->eps_min = get_f64(buf, &at);
    p->eps_decay = get_f64(buf, &at);
    p->eps_decay_episodes = get_f64(buf, &at);
    p->q_init = get_f64(buf, &at);
    p->lambda = get_f64(buf, &at);
    p->step_cost = get_f64(buf, &at);
    p->lp.abs_tol = get_f64(buf, &at);
    p->lp.rel_tol = get_f64(buf, &at);
    p->shared_seed = get(buf, &at, 8);
    B->run = (int64_t)get(buf, &at, 8);
    p->lp.single_abs_tol = get_f64(buf, &at);
    p->lp.single_rel_tol = get_f64(buf, &at);
    B->rejoin = get_i32(buf, &at);
    const uint32_t flags = (uint32_t)get(buf, &at, 4);
    if (flags & ~32767u)
        return -1;
    p->share = (int)(flags & 1u);
    p->avoid_stay = (int)(flags >> 1 & 1u);
    p->view = (int)(flags >> 2 & 1u);
    p->cells = (int)(flags >> 3 & 1u);
    p->identical = (int)(flags >> 4 & 1u);
    p->tiles = (int)(flags >> 5 & 3u);
    p->relative = (int)(flags >> 7 & 1u);
    p->field_random = (int)(flags >> 8 & 1u);
    p->unseen = (int)(flags >> 9 & 1u);
    p->camera_inferred = (int)(flags >> 10 & 1u);
    p->recent = (int)(flags >> 11 & 15u);
    _Static_assert(COV_RECENT_MAX <= 15, "recent: 4 bits of the boot flags");
    p->success_reward = get_f64(buf, &at);
    B->authed = get_i32(buf, &at);
    if (B->authed != 0 && B->authed != 1)
        return -1;
    for (int k = 0; k < COV_AUTH_KEY_SIZE; k++)
        B->key[k] = buf[at++];
    B->stamp_base = get(buf, &at, 8);
    return 0;
}
