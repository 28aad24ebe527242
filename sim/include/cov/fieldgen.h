/* Random fields of interest that the team can cover (field = random): the
 * union of k pairwise disjoint camera footprints of k drones at random
 * cells and altitudes, with the other n - k drones placed where their
 * footprints share no cell with the field's or each other's, so that the
 * n positions (the witness) are a success state of the world with that
 * field (cov_is_success). Portable: no malloc, no I/O; driven by a cov_rng.
 *
 * The footprints are the world's own (cov_world_init: the half-width of
 * each altitude clipped at the grid), so the world's field does not matter
 * here; only its grid, team and camera do. */
#ifndef COV_FIELDGEN_H
#define COV_FIELDGEN_H

#include <stdint.h>
#include "cov/rng.h"
#include "cov/sim.h"

/* Whole redraws of a field before the generator falls back on the spec's
 * first-fit layout (cov_fieldgen_check's witness). */
#define COV_FIELDGEN_TRIES 64
/* Random positions tried for one footprint before the free ones are
 * enumerated (and one of them drawn uniformly). */
#define COV_FIELDGEN_SAMPLES 16

/* What a field is made of: k = parts_min .. parts_max footprints (1 .. n),
 * each of a drone at an altitude in altitude_min .. altitude_max (1 ..
 * nz - 1). */
typedef struct cov_fieldgen_spec {
    int parts_min, parts_max;
    int alt_min, alt_max;
} cov_fieldgen_spec;

typedef enum cov_fieldgen_status {
    COV_FIELDGEN_OK = 0,
    COV_FIELDGEN_E_PARTS,    /* parts outside 1 .. n, or min > max */
    COV_FIELDGEN_E_ALTITUDE, /* altitudes outside 1 .. nz - 1, or min > max */
    COV_FIELDGEN_E_FIT       /* the first-fit layout does not fit on the grid */
} cov_fieldgen_status;

const char *cov_fieldgen_status_str(cov_fieldgen_status s);

/* One drawn field. */
typedef struct cov_fieldgen_out {
    uint8_t cell[COV_GROUND_CELLS_MAX]; /* cell[x * ny + y] = 1: of the field (nx ny used) */
    int cells;                           /* |field| */
    int parts;                           /* k */
    cov_state witness;                   /* drones 0 .. k-1: the parts; k .. n-1: the others */
    int tries;                           /* whole draws it took (1 ..), 0: the fallback */
} cov_fieldgen_out;

/* Checks spec against world w (its grid, team and camera): the ranges, and
 * that the first-fit layout fits: parts_min footprints at altitude_min and
 * the other drones at altitude 1, each at the first free cell in x-major
 * order. out (may be NULL) gets that layout's field (tries = 0). */
cov_fieldgen_status cov_fieldgen_check(const cov_world *w, const cov_fieldgen_spec *spec,
                                       cov_fieldgen_out *out);

/* Draws a field: k uniform in parts_min .. parts_max (one cov_rng_below),
 * then for drone d = 0 .. n-1 in turn a position whose footprint shares no
 * cell with those placed, drones d < k at an altitude uniform in
 * altitude_min .. altitude_max and the others at altitude 1: up to
 * COV_FIELDGEN_SAMPLES random positions (x = below(nx), y = below(ny), z),
 * then one drawn uniformly among every free one; none free: the whole field
 * is drawn again, at most COV_FIELDGEN_TRIES times, then the first-fit
 * layout is taken (tries = 0; never where cov_fieldgen_check fails).
 * Returns the status of cov_fieldgen_check (the field only with
 * COV_FIELDGEN_OK). */
cov_fieldgen_status cov_fieldgen_draw(const cov_world *w, const cov_fieldgen_spec *spec,
                                      cov_rng *rng, cov_fieldgen_out *out);

/* The world's field set to cells (cell[x * ny + y] != 0), the geometry
 * unchanged: as cov_world_init with that field. COV_E_FOI_EMPTY if no
 * cell is set (the field then empty). */
cov_status cov_world_set_foi(cov_world *w, const uint8_t *cell);

#endif
