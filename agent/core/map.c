/* The drones' map of the field (method = improved with view): what the
 * cameras saw, kept in every copy of theta alike (M, after the scalars)
 * and as bits, and the mapped field cells and the cells never seen in each
 * position's footprint, which the improved Q's coverage terms and its
 * success test read (improved.c). */
#include "agent_impl.h"

#include "cov/bits.h"

static inline int bit(const uint64_t *b, int i)
{
    return (int)(b[i >> 6] >> (i & 63) & 1u);
}

/* Sum of prefix table t ((nx + 1) x (ny + 1)) over cells x0..x1, y0..y1 */
static inline int rect_sum(const int32_t *t, int ny1, int x0, int x1, int y0, int y1)
{
    if (x0 > x1 || y0 > y1)
        return 0;
    return t[(x1 + 1) * ny1 + (y1 + 1)] - t[x0 * ny1 + (y1 + 1)] - t[(x1 + 1) * ny1 + y0] +
           t[x0 * ny1 + y0];
}

/* The nearest cell of a set (bits src) to every ground cell, in steps of the
 * eight neighbours (Chebyshev distance), as the offset to it clipped to
 * +-(COV_REL_MAX + 1) (MAP_NONE: the set is empty): a breadth-first search
 * from every cell of the set at once, in cell order (deterministic). */
static void nearest(const cov_agent *a, const uint64_t *src, int negate, int8_t *off,
                    int32_t *queue, int16_t *from)
{
    const int nx = a->p.nx, ny = a->p.ny, cells = nx * ny, lim = COV_REL_MAX + 1;
    int head = 0, tail = 0;
    for (int c = 0; c < cells; c++) {
        const int in = bit(src, c) ^ negate;
        from[c] = in ? (int16_t)c : (int16_t)-1;
        if (in)
            queue[tail++] = c;
    }
    while (head < tail) {
        const int c = queue[head++], cx = c / ny, cy = c % ny;
        for (int dx = -1; dx <= 1; dx++) {
            for (int dy = -1; dy <= 1; dy++) {
                const int x = cx + dx, y = cy + dy;
                if ((dx || dy) && x >= 0 && x < nx && y >= 0 && y < ny && from[x * ny + y] < 0) {
                    from[x * ny + y] = from[c];
                    queue[tail++] = x * ny + y;
                }
            }
        }
    }
    for (int c = 0; c < cells; c++) {
        if (from[c] < 0) {
            off[2 * c] = off[2 * c + 1] = MAP_NONE;
            continue;
        }
        int dx = from[c] / ny - c / ny, dy = from[c] % ny - c % ny;
        dx = dx < -lim ? -lim : dx > lim ? lim : dx;
        dy = dy < -lim ? -lim : dy > lim ? lim : dy;
        off[2 * c] = (int8_t)dx;
        off[2 * c + 1] = (int8_t)dy;
    }
}

void map_update(cov_agent *a)
{
    struct cov_agent_ws *w = a->ws;
    const int nx = a->p.nx, ny = a->p.ny, nz = a->p.nz, ny1 = ny + 1;
    w->lg_valid[0] = w->lg_valid[1] = 0; /* the cached geometries' map terms are stale */
    w->map_cells = 0;
    int seen = 0;
    for (int k = 0; k < COV_MAP_WORDS; k++) {
        w->map_cells += cov_popcount64(w->map_foi[k]);
        seen += cov_popcount64(w->map_seen[k]);
    }
    {
        /* x_ovl's scale: a fixed one (the top altitude's footprint), never
         * the map's size, which a few cells make tiny: a pair's overlap
         * then weighs up to 81 and the max of the TD target diverges */
        const int h = w->vhalf[nz - 1], fx = 2 * h + 1 < nx ? 2 * h + 1 : nx,
                  fy = 2 * h + 1 < ny ? 2 * h + 1 : ny;
        w->ovl_norm = (double)(fx * fy > 0 ? fx * fy : 1);
    }
    w->unmapped = nx * ny - seen;
    /* prefix sums of the mapped field and of the cells never seen */
    int32_t *pf = w->psum, *pu = w->psum + (nx + 1) * ny1;
    for (int i = 0; i < (nx + 1) * ny1; i++)
        pf[i] = pu[i] = 0;
    for (int x = 0; x < nx; x++) {
        for (int y = 0; y < ny; y++) {
            const int c = x * ny + y, at = (x + 1) * ny1 + (y + 1);
            pf[at] = bit(w->map_foi, c) + pf[x * ny1 + (y + 1)] + pf[(x + 1) * ny1 + y] -
                     pf[x * ny1 + y];
            pu[at] = !bit(w->map_seen, c) + pu[x * ny1 + (y + 1)] + pu[(x + 1) * ny1 + y] -
                     pu[x * ny1 + y];
        }
    }
    for (int x = 0; x < nx; x++) {
        for (int y = 0; y < ny; y++) {
            for (int z = 1; z < nz; z++) {
                cov_pos q = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
                int r[4];
                map_rect(a, q, r);
                w->vcell[(x * ny + y) * nz + z] = rect_sum(pf, ny1, r[0], r[1], r[2], r[3]);
                w->vunm[(x * ny + y) * nz + z] = rect_sum(pu, ny1, r[0], r[1], r[2], r[3]);
            }
        }
    }
    if (w->rel) {
        /* the nearest mapped field cell and the nearest cell never seen */
        int32_t *queue = w->psum + 2 * (nx + 1) * ny1;
        int16_t *from = (int16_t *)(void *)(queue + nx * ny);
        if (!w->uns) /* (with unseen: per state and drone, map_nearest_open) */
            nearest(a, w->map_foi, 0, w->near_f, queue, from);
        nearest(a, w->map_seen, 1, w->near_u, queue, from);
    }
}

void map_open(const cov_agent *a, const cov_state *s, int d)
{
    struct cov_agent_ws *w = a->ws;
    const int nx = a->p.nx, ny = a->p.ny, ny1 = ny + 1;
    uint64_t open[COV_MAP_WORDS];
    for (int k = 0; k < COV_MAP_WORDS; k++)
        open[k] = w->map_foi[k];
    for (int e = 0; e < a->p.n; e++) {
        if (e == d)
            continue;
        int r[4];
        map_rect(a, s->p[e], r);
        for (int cx = r[0]; cx <= r[1]; cx++)
            for (int cy = r[2]; cy <= r[3]; cy++)
                open[(cx * ny + cy) >> 6] &= ~((uint64_t)1 << ((cx * ny + cy) & 63));
    }
    /* their prefix sums */
    int32_t *po = w->open;
    for (int i = 0; i < (nx + 1) * ny1; i++)
        po[i] = 0;
    for (int x = 0; x < nx; x++)
        for (int y = 0; y < ny; y++)
            po[(x + 1) * ny1 + (y + 1)] = bit(open, x * ny + y) + po[x * ny1 + (y + 1)] +
                                          po[(x + 1) * ny1 + y] - po[x * ny1 + y];
    if (w->rel) {
        int32_t *queue = w->psum + 2 * (nx + 1) * ny1;
        int16_t *from = (int16_t *)(void *)(queue + nx * ny);
        nearest(a, open, 0, w->near_f, queue, from);
    }
}

void map_open_counts(const cov_agent *a, cov_pos q, int out[4])
{
    const int nx = a->p.nx, ny = a->p.ny;
    int r[4];
    map_rect(a, q, r);
    const int e0 = r[0] > 0 ? r[0] - 1 : 0, e1 = r[1] < nx - 1 ? r[1] + 1 : nx - 1;
    const int f0 = r[2] > 0 ? r[2] - 1 : 0, f1 = r[3] < ny - 1 ? r[3] + 1 : ny - 1;
    const int in = rect_sum(a->ws->open, ny + 1, r[0], r[1], r[2], r[3]);
    const int area = (r[1] - r[0] + 1) * (r[3] - r[2] + 1);
    out[0] = in;
    out[1] = area;
    out[2] = rect_sum(a->ws->open, ny + 1, e0, e1, f0, f1) - in;
    out[3] = (e1 - e0 + 1) * (f1 - f0 + 1) - area;
}

int map_field_in_overlap(const cov_agent *a, const int r[4], const int q[4])
{
    const int x0 = r[0] > q[0] ? r[0] : q[0], x1 = r[1] < q[1] ? r[1] : q[1];
    const int y0 = r[2] > q[2] ? r[2] : q[2], y1 = r[3] < q[3] ? r[3] : q[3];
    return rect_sum(a->ws->psum, a->p.ny + 1, x0, x1, y0, y1);
}

void map_from_theta(cov_agent *a)
{
    struct cov_agent_ws *w = a->ws;
    const cov_real *m = a->theta[a->p.id] + w->mbase;
    if (a->p.camera_inferred) {
        /* the estimates after the map: 0 none, else 1 + the half-width */
        const cov_real *c = m + a->p.nx * a->p.ny;
        for (int z = 1; z < a->p.nz; z++)
            if (c[z] > (cov_real)0)
                w->vhalf[z] = (int)c[z] - 1;
    }
    for (int k = 0; k < COV_MAP_WORDS; k++)
        w->map_seen[k] = w->map_foi[k] = 0;
    for (int b = 0; b < a->p.nx * a->p.ny; b++) {
        const uint64_t bit = (uint64_t)1 << (b & 63);
        if (m[b] != (cov_real)0)
            w->map_seen[b >> 6] |= bit;
        if (m[b] == (cov_real)2)
            w->map_foi[b >> 6] |= bit;
    }
    map_update(a);
}

int cov_agent_set_camera(cov_agent *a, const int half[])
{
    if (!a->view)
        return 0;
    struct cov_agent_ws *w = a->ws;
    const int span = a->p.nx > a->p.ny ? a->p.nx : a->p.ny;
    int changed = 0;
    for (int z = 1; z < a->p.nz; z++) {
        const int h = half[z] < 0 ? 0 : half[z] > span ? span : half[z];
        changed |= h != w->vhalf[z];
        w->vhalf[z] = h;
    }
    if (changed)
        map_update(a);
    return changed;
}

/* Ground cell b seen, a field cell or not as seen_foi says: into the map and
 * every copy of theta; 1 if that changed it. */
static int map_cell(cov_agent *a, int b, const uint64_t seen_foi[])
{
    struct cov_agent_ws *w = a->ws;
    const int k = b >> 6;
    const uint64_t one = (uint64_t)1 << (b & 63);
    const uint64_t f = seen_foi[k] & one;
    if ((w->map_seen[k] & one) && (w->map_foi[k] & one) == f)
        return 0;
    w->map_seen[k] |= one;
    w->map_foi[k] = (w->map_foi[k] & ~one) | f;
    for (int j = 0; j < a->p.n; j++)
        a->theta[j][w->mbase + b] = (cov_real)(f ? 2 : 1);
    return 1;
}

int cov_agent_observe(cov_agent *a, const cov_state *s, const uint64_t seen_foi[])
{
    int changed = 0;
    const int ny = a->p.ny;
    for (int d = 0; a->view && d < a->p.n; d++) {
        int r[4];
        map_rect(a, s->p[d], r);
        for (int cx = r[0]; cx <= r[1]; cx++)
            for (int cy = r[2]; cy <= r[3]; cy++)
                changed |= map_cell(a, cx * ny + cy, seen_foi);
    }
    if (changed)
        map_update(a);
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_local_keep(a, s); /* for the TD errors and the decision at s */
    return changed;
}

void cov_agent_map_put(cov_agent *a, const cov_real *m)
{
    if (!a->view)
        return;
    struct cov_agent_ws *w = a->ws;
    const int cells = a->p.nx * a->p.ny;
    w->held_valid = 0;
    for (int j = 0; j < a->p.n; j++) {
        cov_real *t = a->theta[j] + w->mbase;
        for (int b = 0; b < cells; b++) {
            const cov_real v = m ? m[b] : (cov_real)0;
            t[b] = v == (cov_real)1 || v == (cov_real)2 ? v : (cov_real)0;
        }
    }
    map_from_theta(a);
}

void cov_agent_forget(cov_agent *a)
{
    cov_agent_map_put(a, NULL);
}

int cov_agent_map_get(const cov_agent *a, cov_real *m)
{
    if (!a->view)
        return 0;
    const int cells = a->p.nx * a->p.ny;
    const cov_real *t = a->theta[a->p.id] + a->ws->mbase;
    for (int b = 0; b < cells; b++)
        m[b] = t[b];
    return cells;
}

int cov_agent_camera_estimates(const cov_agent *a, int half[])
{
    if (!a->view || !a->p.camera_inferred)
        return 0;
    const cov_real *c = a->theta[a->p.id] + a->ws->mbase + a->p.nx * a->p.ny;
    for (int z = 0; z < a->p.nz; z++)
        half[z] = (int)c[z] - 1;
    return a->p.nz;
}

/* The largest half-width h (at most span) whose square around (x, y),
 * clipped to the grid, lies inside seen; span when the square grows no
 * more (clipped on every side) before a cell outside seen stops it; -1 when
 * the drone's own cell is not in seen. */
static int largest_square(const cov_agent *a, const uint64_t *seen, int x, int y, int span)
{
    const int nx = a->p.nx, ny = a->p.ny;
    if (!bit(seen, x * ny + y))
        return -1;
    for (int h = 0; h < span; h++) {
        const int k = h + 1, x0 = x - k, x1 = x + k, y0 = y - k, y1 = y + k;
        if (x0 < 0 && x1 >= nx && y0 < 0 && y1 >= ny)
            return span; /* the whole grid: no wider square tells */
        /* the ring at distance k, within the grid */
        for (int cx = x0 < 0 ? 0 : x0; cx <= (x1 >= nx ? nx - 1 : x1); cx++) {
            for (int cy = y0 < 0 ? 0 : y0; cy <= (y1 >= ny ? ny - 1 : y1); cy++) {
                if (cx != x0 && cx != x1 && cy != y0 && cy != y1)
                    continue; /* inside the square of h */
                if (!bit(seen, cx * ny + cy))
                    return h;
            }
        }
    }
    return span;
}

int cov_agent_infer_camera(cov_agent *a, const int announced[], const cov_state *s,
                           const uint64_t seen_foi[], const uint64_t seen_all[])
{
    if (!a->view || !a->p.camera_inferred)
        return 0;
    struct cov_agent_ws *w = a->ws;
    const int nx = a->p.nx, ny = a->p.ny, nz = a->p.nz, cells = nx * ny;
    const int span = nx > ny ? nx : ny;
    cov_real *c = a->theta[a->p.id] + w->mbase + cells;
    int est[COV_MAX_Z], u[COV_MAX_Z], at[COV_MAX_Z];
    est[0] = 0;
    for (int z = 1; z < nz; z++) {
        const int h = c[z] > (cov_real)0 ? (int)c[z] - 1 : announced ? announced[z] : w->vhalf[z];
        est[z] = h < 0 ? 0 : h > span ? span : h;
        u[z] = span;
        at[z] = 0;
    }
    /* the bound at every altitude flown: each drone's largest square */
    for (int d = 0; d < a->p.n; d++) {
        const int z = s->p[d].z;
        if (z < 1 || z >= nz)
            continue;
        int h = largest_square(a, seen_all, s->p[d].x, s->p[d].y, span);
        if (h < 0)
            h = 0; /* images that do not hold the drone's own cell: the least camera */
        u[z] = h < u[z] ? h : u[z];
        at[z] = 1;
    }
    for (int z = 1; z < nz; z++)
        if (at[z] && est[z] > u[z])
            est[z] = u[z];
    /* a cell of the images outside every estimated square: a wider camera */
    uint64_t cover[COV_MAP_WORDS];
    for (int k = 0; k < COV_MAP_WORDS; k++)
        cover[k] = 0;
    for (int d = 0; d < a->p.n; d++) {
        const int z = s->p[d].z;
        if (z < 1 || z >= nz)
            continue;
        const int h = est[z], x = s->p[d].x, y = s->p[d].y;
        for (int cx = x - h < 0 ? 0 : x - h; cx <= (x + h >= nx ? nx - 1 : x + h); cx++)
            for (int cy = y - h < 0 ? 0 : y - h; cy <= (y + h >= ny ? ny - 1 : y + h); cy++)
                cover[(cx * ny + cy) >> 6] |= (uint64_t)1 << ((cx * ny + cy) & 63);
    }
    int wider = 0;
    for (int k = 0; k < (cells + 63) / 64; k++) {
        const uint64_t mask = (k + 1) * 64 <= cells ? ~(uint64_t)0
                                                    : (((uint64_t)1 << (cells & 63)) - 1);
        wider |= (seen_all[k] & mask & ~cover[k]) != 0;
    }
    if (wider)
        for (int z = 1; z < nz; z++)
            if (at[z])
                est[z] = u[z];
    /* into every copy of theta, and the camera in force */
    int changed = 0;
    for (int z = 1; z < nz; z++) {
        const cov_real v = (cov_real)(est[z] + 1);
        if (c[z] != v) {
            for (int j = 0; j < a->p.n; j++)
                a->theta[j][w->mbase + cells + z] = v;
            changed = 1;
        }
    }
    changed |= cov_agent_set_camera(a, est);
    /* the map: a cell is seen exactly when the images hold it */
    int mchanged = 0;
    for (int b = 0; b < cells; b++)
        if (bit(seen_all, b))
            mchanged |= map_cell(a, b, seen_foi);
    if (mchanged)
        map_update(a);
    imp_local_keep(a, s); /* for the TD errors and the decision at s */
    return changed | mchanged;
}
