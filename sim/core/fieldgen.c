/* Random fields of interest the team can cover (cov/fieldgen.h). */
#include "cov/fieldgen.h"

const char *cov_fieldgen_status_str(cov_fieldgen_status s)
{
    switch (s) {
    case COV_FIELDGEN_OK: return "ok";
    case COV_FIELDGEN_E_PARTS: return "parts must satisfy 1 <= parts_min <= parts_max <= drones";
    case COV_FIELDGEN_E_ALTITUDE:
        return "altitudes must satisfy 1 <= altitude_min <= altitude_max <= size_z - 1";
    case COV_FIELDGEN_E_FIT:
        return "the drones' footprints do not fit on the grid without overlap (parts_min "
               "footprints at altitude_min, the other drones at altitude 1)";
    }
    return "unknown status";
}

/* A footprint as the closed rectangle of ground cells it sees. */
typedef struct rect {
    int x0, x1, y0, y1;
} rect;

static rect footprint(const cov_world *w, int x, int y, int z)
{
    const int h = w->half[z];
    rect r = {x - h, x + h, y - h, y + h};
    r.x0 = r.x0 < 0 ? 0 : r.x0;
    r.y0 = r.y0 < 0 ? 0 : r.y0;
    r.x1 = r.x1 >= w->nx ? w->nx - 1 : r.x1;
    r.y1 = r.y1 >= w->ny ? w->ny - 1 : r.y1;
    return r;
}

static int free_at(const rect *placed, int count, rect r)
{
    for (int i = 0; i < count; i++) {
        const rect *q = &placed[i];
        if (!(r.x1 < q->x0 || q->x1 < r.x0 || r.y1 < q->y0 || q->y1 < r.y0))
            return 0;
    }
    return 1;
}

static cov_fieldgen_status spec_check(const cov_world *w, const cov_fieldgen_spec *s)
{
    if (s->parts_min < 1 || s->parts_min > s->parts_max || s->parts_max > w->n)
        return COV_FIELDGEN_E_PARTS;
    if (s->alt_min < 1 || s->alt_min > s->alt_max || s->alt_max > w->nz - 1)
        return COV_FIELDGEN_E_ALTITUDE;
    return COV_FIELDGEN_OK;
}

/* The field of the first k footprints of out->witness. */
static void finish(const cov_world *w, int k, cov_fieldgen_out *out)
{
    const int cells = w->nx * w->ny;
    for (int c = 0; c < COV_GROUND_CELLS_MAX; c++)
        out->cell[c] = 0;
    out->cells = 0;
    for (int d = 0; d < k; d++) {
        const cov_pos p = out->witness.p[d];
        const rect r = footprint(w, p.x, p.y, p.z);
        for (int x = r.x0; x <= r.x1; x++)
            for (int y = r.y0; y <= r.y1; y++)
                out->cell[x * w->ny + y] = 1;
    }
    for (int c = 0; c < cells; c++)
        out->cells += out->cell[c];
    out->parts = k;
    for (int d = w->n; d < COV_MAX_DRONES; d++)
        out->witness.p[d] = (cov_pos){0, 0, 0};
}

static int first_fit(const cov_world *w, const cov_fieldgen_spec *s, cov_fieldgen_out *out)
{
    rect placed[COV_MAX_DRONES];
    for (int d = 0; d < w->n; d++) {
        const int z = d < s->parts_min ? s->alt_min : 1;
        int done = 0;
        for (int x = 0; x < w->nx && !done; x++) {
            for (int y = 0; y < w->ny && !done; y++) {
                const rect r = footprint(w, x, y, z);
                if (free_at(placed, d, r)) {
                    placed[d] = r;
                    out->witness.p[d] = (cov_pos){(uint8_t)x, (uint8_t)y, (uint8_t)z};
                    done = 1;
                }
            }
        }
        if (!done)
            return -1;
    }
    finish(w, s->parts_min, out);
    out->tries = 0;
    return 0;
}

cov_fieldgen_status cov_fieldgen_check(const cov_world *w, const cov_fieldgen_spec *spec,
                                       cov_fieldgen_out *out)
{
    cov_fieldgen_status st = spec_check(w, spec);
    if (st != COV_FIELDGEN_OK)
        return st;
    cov_fieldgen_out scratch;
    return first_fit(w, spec, out ? out : &scratch) ? COV_FIELDGEN_E_FIT : COV_FIELDGEN_OK;
}

/* Drone d's position at an altitude in zlo .. zhi whose footprint is free:
 * 0, or -1 if none is. */
static int place(const cov_world *w, const rect *placed, int d, int zlo, int zhi, cov_rng *rng,
                 cov_pos *p)
{
    const uint32_t nzs = (uint32_t)(zhi - zlo + 1);
    for (int k = 0; k < COV_FIELDGEN_SAMPLES; k++) {
        const int x = (int)cov_rng_below(rng, (uint32_t)w->nx);
        const int y = (int)cov_rng_below(rng, (uint32_t)w->ny);
        const int z = zlo + (int)cov_rng_below(rng, nzs);
        if (free_at(placed, d, footprint(w, x, y, z))) {
            *p = (cov_pos){(uint8_t)x, (uint8_t)y, (uint8_t)z};
            return 0;
        }
    }
    /* crowded: one of the free positions, uniformly (x, y, z order) */
    uint32_t count = 0;
    for (int x = 0; x < w->nx; x++)
        for (int y = 0; y < w->ny; y++)
            for (int z = zlo; z <= zhi; z++)
                count += (uint32_t)free_at(placed, d, footprint(w, x, y, z));
    if (count == 0)
        return -1;
    uint32_t pick = cov_rng_below(rng, count);
    for (int x = 0; x < w->nx; x++)
        for (int y = 0; y < w->ny; y++)
            for (int z = zlo; z <= zhi; z++) {
                if (!free_at(placed, d, footprint(w, x, y, z)))
                    continue;
                if (pick-- == 0) {
                    *p = (cov_pos){(uint8_t)x, (uint8_t)y, (uint8_t)z};
                    return 0;
                }
            }
    return -1; /* not reached */
}

cov_fieldgen_status cov_fieldgen_draw(const cov_world *w, const cov_fieldgen_spec *spec,
                                      cov_rng *rng, cov_fieldgen_out *out)
{
    cov_fieldgen_status st = cov_fieldgen_check(w, spec, NULL);
    if (st != COV_FIELDGEN_OK)
        return st;
    for (int t = 1; t <= COV_FIELDGEN_TRIES; t++) {
        const int k = spec->parts_min +
                      (int)cov_rng_below(rng, (uint32_t)(spec->parts_max - spec->parts_min + 1));
        rect placed[COV_MAX_DRONES];
        int d = 0;
        for (; d < w->n; d++) {
            const int zlo = d < k ? spec->alt_min : 1, zhi = d < k ? spec->alt_max : 1;
            cov_pos p;
            if (place(w, placed, d, zlo, zhi, rng, &p))
                break;
            placed[d] = footprint(w, p.x, p.y, p.z);
            out->witness.p[d] = p;
        }
        if (d == w->n) {
            finish(w, k, out);
            out->tries = t;
            return COV_FIELDGEN_OK;
        }
    }
    (void)first_fit(w, spec, out); /* fits: cov_fieldgen_check said so */
    return COV_FIELDGEN_OK;
}

cov_status cov_world_set_foi(cov_world *w, const uint8_t *cell)
{
    for (int i = 0; i < COV_GROUND_WORDS; i++)
        w->foi.w[i] = 0;
    w->foi_cells = 0;
    for (int c = 0; c < w->nx * w->ny; c++) {
        if (cell[c]) {
            w->foi.w[c >> 6] |= (uint64_t)1 << (c & 63);
            w->foi_cells++;
        }
    }
    return w->foi_cells ? COV_OK : COV_E_FOI_EMPTY;
}
