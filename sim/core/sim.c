/* Field-coverage world: footprints as bitsets, the priority rule, starts. */
#include "cov/sim.h"

#include <math.h>

#include "cov/bits.h"

const char *cov_status_str(cov_status s)
{
    switch (s) {
    case COV_OK: return "ok";
    case COV_E_GRID: return "grid size outside the compiled maxima (x, y >= 1; z >= 2)";
    case COV_E_DRONES: return "drone count outside 1 .. compiled maximum, or above the number of cells";
    case COV_E_FOV: return "field-of-view half-angle must be in (0, 90) degrees";
    case COV_E_FOI_EMPTY: return "the field of interest has no cell";
    case COV_E_STEPS: return "max_steps must be at least 1";
    }
    return "unknown status";
}

int cov_half_width(double fov_deg, int z)
{
    const double pi = 3.14159265358979323846;
    double reach = (double)z * tan(fov_deg * pi / 180.0) + 1e-9;
    /* a half-angle near 90 degrees sees past any grid: the footprint is
     * clipped to the grid anyway, so the width saturates (no int overflow) */
    if (!(reach < (double)COV_HALF_MAX))
        return COV_HALF_MAX;
    return reach > 0.0 ? (int)floor(reach) : 0;
}

static inline void bits_set(cov_bits *b, int i)
{
    b->w[i >> 6] |= (uint64_t)1 << (i & 63);
}

cov_status cov_world_init(cov_world *w, int nx, int ny, int nz, int n,
                          double fov_deg, const uint8_t *foi, int max_steps)
{
    if (nx < 1 || nx > COV_MAX_X || ny < 1 || ny > COV_MAX_Y || nz < 2 || nz > COV_MAX_Z)
        return COV_E_GRID;
    if (n < 1 || n > COV_MAX_DRONES || n > nx * ny * (nz - 1))
        return COV_E_DRONES;
    /* !(a < b) also rejects NaN */
    if (!(fov_deg > 0.0 && fov_deg < 90.0))
        return COV_E_FOV;
    if (max_steps < 1)
        return COV_E_STEPS;

    w->nx = nx;
    w->ny = ny;
    w->nz = nz;
    w->n = n;
    w->max_steps = max_steps;
    w->reward.mode = COV_REWARD_GLOBAL;
    w->reward.shaping = 0.0;
    w->reward.gamma = 1.0;
    w->fov_deg = fov_deg;
    w->nwords = (nx * ny + 63) / 64;

    for (int i = 0; i < COV_GROUND_WORDS; i++)
        w->foi.w[i] = 0;
    w->foi_cells = 0;
    for (int c = 0; c < nx * ny; c++) {
        if (foi[c]) {
            bits_set(&w->foi, c);
            w->foi_cells++;
        }
    }
    if (w->foi_cells == 0)
        return COV_E_FOI_EMPTY;

    for (int z = 0; z < COV_MAX_Z; z++) {
        int span = nx > ny ? nx : ny; /* wider than this sees the whole grid */
        int h = (z >= 1 && z < nz) ? cov_half_width(fov_deg, z) : 0;
        w->half[z] = h < span ? h : span;
    }

    for (int x = 0; x < nx; x++) {
        for (int y = 0; y < ny; y++) {
            for (int z = 1; z < nz; z++) {
                cov_pos p = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
                cov_bits *b = &w->fp[cov_pos_index(w, p)];
                for (int i = 0; i < COV_GROUND_WORDS; i++)
                    b->w[i] = 0;
                int h = w->half[z];
                for (int cx = x - h; cx <= x + h; cx++) {
                    if (cx < 0 || cx >= nx)
                        continue;
                    for (int cy = y - h; cy <= y + h; cy++) {
                        if (cy >= 0 && cy < ny)
                            bits_set(b, cx * ny + cy);
                    }
                }
            }
        }
    }
    return COV_OK;
}

/* seen1: cells seen by >= 1 drone; seen2: cells seen by >= 2 drones. */
static inline void union_views(const cov_world *w, const cov_state *s,
                               uint64_t seen1[], uint64_t seen2[])
{
    for (int k = 0; k < w->nwords; k++) {
        seen1[k] = 0;
        seen2[k] = 0;
    }
    for (int i = 0; i < w->n; i++) {
        const cov_bits *f = &w->fp[cov_pos_index(w, s->p[i])];
        for (int k = 0; k < w->nwords; k++) {
            seen2[k] |= seen1[k] & f->w[k];
            seen1[k] |= f->w[k];
        }
    }
}

void cov_look(const cov_world *w, const cov_state *s, cov_view *v)
{
    uint64_t seen1[COV_GROUND_WORDS], seen2[COV_GROUND_WORDS];
    union_views(w, s, seen1, seen2);
    int cov = 0, ovl = 0;
    for (int k = 0; k < w->nwords; k++) {
        cov += cov_popcount64(seen1[k] & w->foi.w[k]);
        ovl += cov_popcount64(seen2[k]);
    }
    v->coverage = cov;
    v->overlap = ovl;
    v->success = (cov == w->foi_cells && ovl == 0);
}

void cov_seen(const cov_world *w, const cov_state *s, cov_bits *out)
{
    for (int i = 0; i < COV_GROUND_WORDS; i++)
        out->w[i] = 0;
    for (int d = 0; d < w->n; d++) {
        const cov_bits *f = &w->fp[cov_pos_index(w, s->p[d])];
        for (int i = 0; i < w->nwords; i++)
            out->w[i] |= f->w[i];
    }
}

void cov_seen_foi(const cov_world *w, const cov_state *s, cov_bits *out)
{
    cov_seen(w, s, out);
    for (int i = 0; i < w->nwords; i++)
        out->w[i] &= w->foi.w[i];
}

int cov_is_success(const cov_world *w, const cov_state *s)
{
    uint64_t seen1[COV_GROUND_WORDS], seen2[COV_GROUND_WORDS];
    union_views(w, s, seen1, seen2);
    uint64_t bad = 0;
    for (int k = 0; k < w->nwords; k++)
        bad |= seen2[k] | (w->foi.w[k] & ~seen1[k]);
    return bad == 0;
}

void cov_drone_terms(const cov_world *w, const cov_state *s,
                     int fov_foi[], int shared[])
{
    for (int i = 0; i < w->n; i++) {
        const cov_bits *fi = &w->fp[cov_pos_index(w, s->p[i])];
        int f = 0, o = 0;
        for (int k = 0; k < w->nwords; k++) {
            uint64_t others = 0;
            for (int j = 0; j < w->n; j++) {
                if (j != i)
                    others |= w->fp[cov_pos_index(w, s->p[j])].w[k];
            }
            f += cov_popcount64(fi->w[k] & w->foi.w[k]);
            o += cov_popcount64(fi->w[k] & others);
        }
        fov_foi[i] = f;
        shared[i] = o;
    }
}

void cov_step(const cov_world *w, cov_state *s, const uint8_t act[])
{
    cov_moves_apply(w->n, w->nx, w->ny, w->nz, s->p, act);
}

int cov_state_invalid(const cov_world *w, const cov_state *s)
{
    for (int i = 0; i < w->n; i++) {
        cov_pos p = s->p[i];
        if (p.x >= w->nx || p.y >= w->ny || p.z < 1 || p.z >= w->nz)
            return 1;
        for (int j = 0; j < i; j++) {
            if (cov_same_pos(s->p[j], p))
                return 1;
        }
    }
    return 0;
}

static void draw_distinct(const cov_world *w, cov_state *s, cov_rng *rng)
{
    for (int i = 0; i < w->n; i++) {
        for (;;) {
            cov_pos p;
            p.x = (uint8_t)cov_rng_below(rng, (uint32_t)w->nx);
            p.y = (uint8_t)cov_rng_below(rng, (uint32_t)w->ny);
            p.z = (uint8_t)(1u + cov_rng_below(rng, (uint32_t)(w->nz - 1)));
            int taken = 0;
            for (int j = 0; j < i; j++)
                taken |= cov_same_pos(s->p[j], p);
            if (!taken) {
                s->p[i] = p;
                break;
            }
        }
    }
}

int cov_reset(const cov_world *w, cov_state *s, cov_rng *rng)
{
    for (int tries = 0; tries <= 1000; tries++) {
        draw_distinct(w, s, rng);
        if (!cov_is_success(w, s))
            return tries;
    }
    return -1;
}

void cov_world_set_reward(cov_world *w, const cov_reward_params *r)
{
    w->reward = *r;
}

/* Drone i's shaping potential: its own field cells minus the cells of its
 * footprint that another drone also sees, scaled to [-shaping, shaping]. */
static void potentials(const cov_world *w, const cov_state *s, double phi[])
{
    int f[COV_MAX_DRONES], o[COV_MAX_DRONES];
    cov_drone_terms(w, s, f, o);
    for (int i = 0; i < w->n; i++)
        phi[i] = w->reward.shaping * (double)(f[i] - o[i]) / (double)w->foi_cells;
}

void cov_world_rewards(const cov_world *w, const cov_state *s, const cov_state *s2,
                       int success, double r[])
{
    const int shaped = w->reward.mode == COV_REWARD_SHAPED;
    double phi[COV_MAX_DRONES], phi2[COV_MAX_DRONES];
    if (shaped) {
        potentials(w, s, phi);
        potentials(w, s2, phi2);
    }
    for (int i = 0; i < w->n; i++) {
        r[i] = success ? COV_REWARD_SUCCESS : 0.0;
        /* potential-based (Ng, Harada and Russell 1999): gamma phi(s') -
         * phi(s), with phi = 0 after the terminal success */
        if (shaped)
            r[i] += (success ? 0.0 : w->reward.gamma * phi2[i]) - phi[i];
    }
}

void cov_world_step(const cov_world *w, const cov_state *s, cov_joint joint, int t,
                    cov_transition *out)
{
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(w->n, joint, act);
    out->s2 = *s;
    cov_step(w, &out->s2, act);
    out->success = cov_is_success(w, &out->s2);
    out->truncated = !out->success && t + 1 >= w->max_steps;
    cov_world_rewards(w, s, &out->s2, out->success, out->r);
}
