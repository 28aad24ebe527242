/* The drones' map of the field (method = improved with view): what the
 * cameras saw, kept in every copy of theta alike (M, after W) and as bits,
 * and the mapped field cells in each position's footprint, which the gap
 * term of the improved Q reads (improved.c). */
#include "agent_impl.h"

#include "cov/bits.h"

void map_update(cov_agent *a)
{
    struct cov_agent_ws *w = a->ws;
    const int nx = a->p.nx, ny = a->p.ny, nz = a->p.nz;
    w->lc_valid = 0; /* the cached geometry's gap terms are stale */
    w->map_cells = 0;
    for (int k = 0; k < COV_MAP_WORDS; k++)
        w->map_cells += cov_popcount64(w->map_foi[k]);
    for (int x = 0; x < nx; x++) {
        for (int y = 0; y < ny; y++) {
            for (int z = 1; z < nz; z++) {
                cov_pos q = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
                int r[4], c = 0;
                map_rect(a, q, r);
                for (int cx = r[0]; cx <= r[1]; cx++)
                    for (int cy = r[2]; cy <= r[3]; cy++)
                        c += (int)(w->map_foi[(cx * ny + cy) >> 6] >> ((cx * ny + cy) & 63) & 1u);
                w->vcell[(x * ny + y) * nz + z] = c;
            }
        }
    }
}

void map_from_theta(cov_agent *a)
{
    struct cov_agent_ws *w = a->ws;
    const cov_real *m = a->theta[a->p.id] + w->mbase;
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

int cov_agent_observe(cov_agent *a, const cov_state *s, const uint64_t seen_foi[])
{
    struct cov_agent_ws *w = a->ws;
    int changed = 0;
    const int ny = a->p.ny;
    for (int d = 0; a->view && d < a->p.n; d++) {
        int r[4];
        map_rect(a, s->p[d], r);
        for (int cx = r[0]; cx <= r[1]; cx++) {
            for (int cy = r[2]; cy <= r[3]; cy++) {
                const int b = cx * ny + cy, k = b >> 6;
                const uint64_t bit = (uint64_t)1 << (b & 63);
                const uint64_t f = seen_foi[k] & bit;
                if (!(w->map_seen[k] & bit) || (w->map_foi[k] & bit) != f) {
                    w->map_seen[k] |= bit;
                    w->map_foi[k] = (w->map_foi[k] & ~bit) | f;
                    for (int j = 0; j < a->p.n; j++)
                        a->theta[j][w->mbase + b] = (cov_real)(f ? 2 : 1);
                    changed = 1;
                }
            }
        }
    }
    if (changed)
        map_update(a);
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_local_keep(a, s); /* for the TD errors and the decision at s */
    return changed;
}
