/* The random field generator (cov/fieldgen.h): every field it draws is a
 * union of disjoint footprints the team covers without overlap, which the
 * simulator's own success test confirms at the witness; the same seed
 * draws the same fields; specs that cannot be met are refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "cov/fieldgen.h"
#include "cov/sim.h"

static cov_world W, W2; /* large: keep off the stack */

static int world(int nx, int ny, int nz, int n, double fov)
{
    uint8_t all[COV_GROUND_CELLS_MAX];
    memset(all, 1, sizeof all);
    return cov_world_init(&W, nx, ny, nz, n, fov, all, 100) == COV_OK;
}

/* Everything a drawn field must be, checked against the world's own
 * footprints and success test. */
static void verify(const cov_fieldgen_spec *s, const cov_fieldgen_out *f)
{
    const int n = W.n;
    assert_true(f->parts >= s->parts_min && f->parts <= s->parts_max);
    /* the field is the union of the parts' footprints (the world's bits) */
    cov_bits u;
    memset(&u, 0, sizeof u);
    for (int d = 0; d < n; d++) {
        const cov_pos p = f->witness.p[d];
        assert_true(p.x < W.nx && p.y < W.ny && p.z >= 1 && p.z < W.nz);
        if (d < f->parts)
            assert_true(p.z >= s->alt_min && p.z <= s->alt_max);
        else
            assert_int_equal(p.z, 1);
        if (d < f->parts)
            for (int k = 0; k < W.nwords; k++)
                u.w[k] |= W.fp[cov_pos_index(&W, p)].w[k];
    }
    int cells = 0;
    for (int c = 0; c < W.nx * W.ny; c++) {
        assert_int_equal(f->cell[c], (int)((u.w[c >> 6] >> (c & 63)) & 1));
        cells += f->cell[c];
    }
    for (int c = W.nx * W.ny; c < COV_GROUND_CELLS_MAX; c++)
        assert_int_equal(f->cell[c], 0);
    assert_int_equal(cells, f->cells);
    assert_true(cells >= 1);
    /* the witness is a success state of the world with this field */
    assert_int_equal(cov_world_set_foi(&W, f->cell), COV_OK);
    assert_int_equal(W.foi_cells, cells);
    assert_int_equal(cov_state_invalid(&W, &f->witness), 0);
    assert_int_equal(cov_is_success(&W, &f->witness), 1);
    cov_view v;
    cov_look(&W, &f->witness, &v);
    assert_int_equal(v.coverage, cells);
    assert_int_equal(v.overlap, 0);
}

static const int SIZES[] = {2, 3, 4, 5, 7, 9, 16, 32, 64};
static const double FOVS[] = {15.0, 30.0, 45.0, 60.0};

/* Thousands of draws across grids 2 x 2 .. the build's maxima (64 x 64 where
 * it has them), teams 1 .. its maximum (16 where it has it), 15 .. 60
 * degrees and several parts and altitude ranges. */
static void test_every_field_coverable(void **st)
{
    (void)st;
    long draws = 0, refused = 0, fallbacks = 0, multi = 0;
    cov_rng rng;
    cov_rng_seed(&rng, 2024, COV_STREAM_STARTS);
    const int ns = (int)(sizeof SIZES / sizeof *SIZES);
    for (int i = 0; i < ns; i++) {
        for (int j = 0; j < ns; j++) {
            const int nx = SIZES[i], ny = SIZES[(i + j) % ns];
            if (nx > COV_MAX_X || ny > COV_MAX_Y || (j > 2 && j != ns - 1))
                continue;
            for (int nz = 2; nz <= COV_MAX_Z; nz += (nz < 4 ? 1 : COV_MAX_Z)) {
                for (int n = 1; n <= COV_MAX_DRONES; n += (n < 4 ? 1 : 4)) {
                    for (int fi = 0; fi < 4; fi++) {
                        if (n > nx * ny * (nz - 1) || !world(nx, ny, nz, n, FOVS[fi]))
                            continue;
                        const cov_fieldgen_spec specs[4] = {
                            {1, n, 1, nz - 1},
                            {1, 1, 1, 1},
                            {n, n, 1, nz - 1},
                            {(n + 1) / 2, n, nz - 1, nz - 1},
                        };
                        for (int k = 0; k < 4; k++) {
                            const cov_fieldgen_spec *s = &specs[k];
                            cov_fieldgen_out f;
                            const cov_fieldgen_status c = cov_fieldgen_check(&W, s, &f);
                            if (c != COV_FIELDGEN_OK) {
                                assert_int_equal(c, COV_FIELDGEN_E_FIT);
                                assert_int_equal(cov_fieldgen_draw(&W, s, &rng, &f), c);
                                refused++;
                                continue;
                            }
                            verify(s, &f); /* the first-fit layout itself */
                            for (int r = 0; r < 4; r++) {
                                assert_int_equal(cov_fieldgen_draw(&W, s, &rng, &f),
                                                 COV_FIELDGEN_OK);
                                verify(s, &f);
                                draws++;
                                fallbacks += f.tries == 0;
                                multi += f.parts > 1;
                            }
                        }
                    }
                }
            }
        }
    }
    print_message("%ld fields drawn (%ld by the fallback, %ld of several parts), %ld specs "
                  "refused\n", draws, fallbacks, multi, refused);
    assert_true(draws >= 2000);
    assert_true(multi > 0);
}

/* The whole-grid field of a single part is still coverable, and tight
 * grids (every drone needed, at the lowest altitude) take the fallback
 * rarely if ever. */
static void test_tight(void **st)
{
    (void)st;
    /* 2 x 2 x 2, 4 drones at 30 degrees: footprints of one cell, the field
     * any 1 .. 4 cells; the other drones on the rest */
    assert_true(world(2, 2, 2, COV_MAX_DRONES >= 4 ? 4 : COV_MAX_DRONES, 30.0));
    cov_fieldgen_spec s = {1, W.n, 1, 1};
    cov_rng rng;
    cov_rng_seed(&rng, 7, 1);
    int seen[5] = {0};
    for (int r = 0; r < 400; r++) {
        cov_fieldgen_out f;
        assert_int_equal(cov_fieldgen_draw(&W, &s, &rng, &f), COV_FIELDGEN_OK);
        verify(&s, &f);
        assert_true(f.tries >= 1);
        seen[f.parts]++;
    }
    for (int k = 1; k <= W.n; k++)
        assert_true(seen[k] > 0);
    /* 3 x 1 x 2 at 45 degrees: x = 0 sees cells 0-1, x = 1 all three, x = 2
     * cells 1-2: no two footprints are disjoint, so one drone fits, not two */
    assert_true(world(3, 1, 2, 2, 45.0));
    cov_fieldgen_spec s2 = {1, 2, 1, 1};
    cov_fieldgen_out f;
    assert_int_equal(cov_fieldgen_check(&W, &s2, &f), COV_FIELDGEN_E_FIT);
    assert_int_equal(cov_fieldgen_draw(&W, &s2, &rng, &f), COV_FIELDGEN_E_FIT);
    assert_true(world(3, 1, 2, 1, 45.0));
    s2.parts_max = 1;
    assert_int_equal(cov_fieldgen_check(&W, &s2, &f), COV_FIELDGEN_OK);
    verify(&s2, &f);
}

static void test_spec_errors(void **st)
{
    (void)st;
    assert_true(world(7, 7, 4, 2, 30.0));
    cov_fieldgen_out f;
    const cov_fieldgen_spec bad_parts[] = {{0, 1, 1, 3}, {2, 1, 1, 3}, {1, 3, 1, 3}};
    for (int k = 0; k < 3; k++)
        assert_int_equal(cov_fieldgen_check(&W, &bad_parts[k], &f), COV_FIELDGEN_E_PARTS);
    const cov_fieldgen_spec bad_alt[] = {{1, 2, 0, 3}, {1, 2, 3, 2}, {1, 2, 1, 4}};
    cov_rng rng;
    cov_rng_seed(&rng, 1, 1);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(cov_fieldgen_check(&W, &bad_alt[k], &f), COV_FIELDGEN_E_ALTITUDE);
        assert_int_equal(cov_fieldgen_draw(&W, &bad_alt[k], &rng, &f),
                         COV_FIELDGEN_E_ALTITUDE);
    }
    for (int s = COV_FIELDGEN_OK; s <= COV_FIELDGEN_E_FIT; s++)
        assert_true(strlen(cov_fieldgen_status_str((cov_fieldgen_status)s)) > 0);
}

/* The same seed, the same fields; the field set by cov_world_set_foi is the
 * world cov_world_init builds with it. */
static void test_same_seed(void **st)
{
    (void)st;
    assert_true(world(7, 7, 4, 2, 30.0));
    const cov_fieldgen_spec s = {1, 2, 1, 3};
    cov_rng a, b;
    cov_rng_seed(&a, 99, COV_STREAM_STARTS);
    cov_rng_seed(&b, 99, COV_STREAM_STARTS);
    int differ = 0;
    cov_fieldgen_out prev;
    memset(&prev, 0, sizeof prev);
    for (int r = 0; r < 200; r++) {
        cov_fieldgen_out f, g;
        assert_int_equal(cov_fieldgen_draw(&W, &s, &a, &f), COV_FIELDGEN_OK);
        assert_int_equal(cov_fieldgen_draw(&W, &s, &b, &g), COV_FIELDGEN_OK);
        assert_memory_equal(&f, &g, sizeof f);
        differ += memcmp(f.cell, prev.cell, sizeof f.cell) != 0;
        prev = f;
        assert_int_equal(cov_world_init(&W2, 7, 7, 4, 2, 30.0, f.cell, 100), COV_OK);
        assert_int_equal(cov_world_set_foi(&W, f.cell), COV_OK);
        assert_memory_equal(&W.foi, &W2.foi, sizeof W.foi);
        assert_int_equal(W.foi_cells, W2.foi_cells);
    }
    assert_true(differ > 150);
    uint8_t none[COV_GROUND_CELLS_MAX] = {0};
    assert_int_equal(cov_world_set_foi(&W, none), COV_E_FOI_EMPTY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_field_coverable),
        cmocka_unit_test(test_tight),
        cmocka_unit_test(test_spec_errors),
        cmocka_unit_test(test_same_seed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
