/* theta checkpoints: a versioned little-endian header with the dimensions and
 * the training state, every drone's theta, and a CRC-32 of all of it. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cov/ckpt.h"

static const char MAGIC[8] = {'C', 'O', 'V', 'C', 'K', 'P', 'T', '\0'};
#define HEADER_BYTES 184
/* method = improved: the method at 180, its six [improved] keys at 184 */
#define HEADER_BYTES_IMPROVED 240
static const char *const IMP_KEYS[6] = {"improved.alpha",  "improved.epsilon_min",
                                        "improved.epsilon_decay_episodes",
                                        "improved.q_init", "improved.lambda",
                                        "improved.step_cost"};


static void put32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static void put64(unsigned char *b, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t get32(const unsigned char *b)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)b[i] << (8 * i);
    return v;
}
static uint64_t get64(const unsigned char *b)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v |= (uint64_t)b[i] << (8 * i);
    return v;
}

static void put_real(unsigned char *b, cov_real r)
{
#if COV_REAL_DOUBLE
    uint64_t u;
    memcpy(&u, &r, 8);
    put64(b, u);
#else
    uint32_t u;
    memcpy(&u, &r, 4);
    put32(b, u);
#endif
}
static cov_real get_real(const unsigned char *b)
{
    cov_real r;
#if COV_REAL_DOUBLE
    uint64_t u = get64(b);
#else
    uint32_t u = get32(b);
#endif
    memcpy(&r, &u, sizeof r);
    return r;
}

int cov_ckpt_write(const char *path, const cov_ckpt_state *st,
                   const cov_real *const theta[], cov_error *e)
{
    const int improved = st->params.method == COV_METHOD_IMPROVED;
    const size_t hlen = improved ? HEADER_BYTES_IMPROVED : HEADER_BYTES;
    size_t body = (size_t)st->n * (size_t)st->theta_len * sizeof(cov_real);
    size_t total = hlen + body + 4;
    unsigned char *buf = calloc(1, total);
    if (!buf) {
        cov_error_fail(e, "%s: out of memory", path);
        return -1;
    }
    memcpy(buf, MAGIC, 8);
    put32(buf + 8, COV_CKPT_VERSION);
    put32(buf + 12, (uint32_t)hlen);
    put32(buf + 16, (uint32_t)sizeof(cov_real));
    put32(buf + 20, (uint32_t)st->n);
    put32(buf + 24, (uint32_t)st->nx);
    put32(buf + 28, (uint32_t)st->ny);
    put32(buf + 32, (uint32_t)st->nz);
    put32(buf + 36, (uint32_t)st->theta_len);
    put32(buf + 40, (uint32_t)st->episodes_done);
    put32(buf + 44, st->lp_solves);
    put64(buf + 48, st->steps);
    put64(buf + 56, st->shared.state);
    put64(buf + 64, st->shared.inc);
    put64(buf + 72, st->starts.state);
    put64(buf + 80, st->starts.inc);
    put64(buf + 88, st->seed);
    const cov_ckpt_params *q = &st->params;
    const double dv[8] = {q->gamma,   q->alpha,      q->eps_max,    q->eps_min,
                          q->eps_decay, q->shaping, q->fov_deg[0], q->fov_deg[1]};
    for (int k = 0; k < 8; k++) {
        uint64_t u;
        memcpy(&u, &dv[k], sizeof u);
        put64(buf + 96 + 8 * k, u);
    }
    put32(buf + 160, q->reward);
    put32(buf + 164, q->max_steps);
    put32(buf + 168, (uint32_t)q->change_episode);
    put32(buf + 172, q->field_crc[0]);
    put32(buf + 176, q->field_crc[1]);
    /* 180..183: the method (zero, the paper's, in a 184-byte header) */
    if (improved) {
        put32(buf + 180, (uint32_t)q->method);
        for (int k = 0; k < 6; k++) {
            uint64_t u;
            memcpy(&u, &q->imp[k], sizeof u);
            put64(buf + 184 + 8 * k, u);
        }
        /* 232..235: improved.share (bit 0), improved.avoid_stay (bit 1),
         * improved.view (bit 2);
         * 236..239 reserved, zero */
        put32(buf + 232, q->imp_flags);
    }
    unsigned char *p = buf + hlen;
    for (int j = 0; j < st->n; j++)
        for (int k = 0; k < st->theta_len; k++, p += sizeof(cov_real))
            put_real(p, theta[j][k]);
    put32(p, cov_crc32(0, buf, total - 4));

    char tmp[COV_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(buf, 1, total, f) == total;
    ok = ok && fflush(f) == 0 && fsync(fileno(f)) == 0;
    int err = errno;
    if (f && fclose(f) != 0 && ok) {
        ok = 0;
        err = errno;
    }
    free(buf);
    if (!ok || rename(tmp, path) != 0) {
        if (ok)
            err = errno; /* the rename failed */
        cov_error_storage(e, "%s: cannot write checkpoint: %s", path, strerror(err));
        remove(tmp);
        return -1;
    }
    /* make the rename itself durable */
    char dir[COV_PATH_MAX + 16];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    int dfd = open(dir, O_RDONLY);
    if (dfd >= 0) {
        fsync(dfd);
        close(dfd);
    }
    return 0;
}

int cov_ckpt_read(const char *path, cov_ckpt_state *st, cov_real *const theta[],
                  cov_error *e)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        cov_error_set(e, "%s: cannot open checkpoint: %s", path, strerror(errno));
        return -1;
    }
    unsigned char hdr[HEADER_BYTES_IMPROVED];
    size_t got = fread(hdr, 1, HEADER_BYTES, f);
    if (got < 16 || memcmp(hdr, MAGIC, 8) != 0) {
        fclose(f);
        cov_error_set(e, "%s: not a checkpoint of this project (bad magic)", path);
        return -1;
    }
    if (get32(hdr + 8) != COV_CKPT_VERSION) {
        fclose(f);
        cov_error_set(e, "%s: checkpoint version %u, this build reads version %d", path,
                      get32(hdr + 8), COV_CKPT_VERSION);
        return -1;
    }
    const size_t hlen = got == HEADER_BYTES ? get32(hdr + 12) : 0;
    if (got < HEADER_BYTES || (hlen != HEADER_BYTES && hlen != HEADER_BYTES_IMPROVED)) {
        fclose(f);
        cov_error_set(e, "%s: truncated checkpoint header", path);
        return -1;
    }
    if (hlen > HEADER_BYTES && fread(hdr + HEADER_BYTES, 1, hlen - HEADER_BYTES, f) !=
                                   hlen - HEADER_BYTES) {
        fclose(f);
        cov_error_set(e, "%s: truncated checkpoint header", path);
        return -1;
    }
    const uint32_t method = get32(hdr + 180);
    if (hlen == HEADER_BYTES ? method != COV_METHOD_PAPER : method != COV_METHOD_IMPROVED) {
        fclose(f);
        cov_error_set(e, "%s: unknown learning method %u in a %zu-byte header", path, method,
                      hlen);
        return -1;
    }
    if (get32(hdr + 16) != sizeof(cov_real)) {
        fclose(f);
        cov_error_set(e, "%s: theta stored as %u-byte reals, this build uses %zu-byte reals "
                      "(COV_REAL_DOUBLE)", path, get32(hdr + 16), sizeof(cov_real));
        return -1;
    }
    st->n = (int)get32(hdr + 20);
    st->nx = (int)get32(hdr + 24);
    st->ny = (int)get32(hdr + 28);
    st->nz = (int)get32(hdr + 32);
    st->theta_len = (int)get32(hdr + 36);
    st->episodes_done = (int)get32(hdr + 40);
    st->lp_solves = get32(hdr + 44);
    st->steps = get64(hdr + 48);
    st->shared.state = get64(hdr + 56);
    st->shared.inc = get64(hdr + 64);
    st->starts.state = get64(hdr + 72);
    st->starts.inc = get64(hdr + 80);
    st->seed = get64(hdr + 88);
    double dv[8];
    for (int k = 0; k < 8; k++) {
        uint64_t u = get64(hdr + 96 + 8 * k);
        memcpy(&dv[k], &u, sizeof u);
    }
    cov_ckpt_params *q = &st->params;
    q->gamma = dv[0];
    q->alpha = dv[1];
    q->eps_max = dv[2];
    q->eps_min = dv[3];
    q->eps_decay = dv[4];
    q->shaping = dv[5];
    q->fov_deg[0] = dv[6];
    q->fov_deg[1] = dv[7];
    q->reward = get32(hdr + 160);
    q->max_steps = get32(hdr + 164);
    q->change_episode = (int32_t)get32(hdr + 168);
    q->field_crc[0] = get32(hdr + 172);
    q->field_crc[1] = get32(hdr + 176);
    q->method = (int32_t)method;
    q->imp_flags = hlen == HEADER_BYTES_IMPROVED ? get32(hdr + 232) : 0;
    for (int k = 0; k < 6; k++) {
        q->imp[k] = 0.0;
        if (hlen == HEADER_BYTES_IMPROVED) {
            uint64_t u = get64(hdr + 184 + 8 * k);
            memcpy(&q->imp[k], &u, sizeof u);
        }
    }
    if (get32(hdr + 40) > INT32_MAX || get32(hdr + 20) > 1000 || get32(hdr + 36) > INT32_MAX) {
        fclose(f);
        cov_error_set(e, "%s: header field out of range (episodes done %u)", path,
                      get32(hdr + 40));
        return -1;
    }
    if (st->n < 1 || st->n > COV_MAX_DRONES || st->theta_len < 1 ||
        st->theta_len > COV_THETA_MAX) {
        fclose(f);
        cov_error_set(e, "%s: %d drones x %d theta entries is beyond this build's maxima",
                      path, st->n, st->theta_len);
        return -1;
    }
    size_t body = (size_t)st->n * (size_t)st->theta_len * sizeof(cov_real);
    size_t total = hlen + body + 4;
    unsigned char *buf = malloc(total + 1);
    if (!buf) {
        fclose(f);
        cov_error_fail(e, "%s: out of memory", path);
        return -1;
    }
    memcpy(buf, hdr, hlen);
    size_t rest = fread(buf + hlen, 1, body + 5, f);
    fclose(f);
    if (rest != body + 4) {
        free(buf);
        cov_error_set(e, "%s: checkpoint is %zu bytes, expected %zu (%s)", path,
                      hlen + rest, total, rest < body + 4 ? "truncated" : "trailing data");
        return -1;
    }
    if (get32(buf + total - 4) != cov_crc32(0, buf, total - 4)) {
        free(buf);
        cov_error_set(e, "%s: checkpoint CRC mismatch (corrupted)", path);
        return -1;
    }
    const unsigned char *p = buf + hlen;
    for (int j = 0; j < st->n; j++)
        for (int k = 0; k < st->theta_len; k++, p += sizeof(cov_real))
            theta[j][k] = get_real(p);
    free(buf);
    /* a valid CRC proves the bytes, not the values: check what they say */
    for (int j = 0; j < st->n; j++) {
        for (int k = 0; k < st->theta_len; k++) {
            if (!isfinite((double)theta[j][k])) {
                cov_error_set(e, "%s: theta_%d[%d] is not finite (%g): the run it comes from "
                              "diverged", path, j, k, (double)theta[j][k]);
                return -1;
            }
        }
    }
    if (st->episodes_done < 0 || q->max_steps < 1 ||
        st->steps > (uint64_t)st->episodes_done * q->max_steps) {
        cov_error_set(e, "%s: %llu env steps in %d episodes of at most %u steps is impossible",
                      path, (unsigned long long)st->steps, st->episodes_done, q->max_steps);
        return -1;
    }
    if ((st->shared.inc & 1u) == 0 || (st->starts.inc & 1u) == 0) {
        cov_error_set(e, "%s: a random stream's increment is even (PCG32 never makes one)",
                      path);
        return -1;
    }
    for (int k = 0; k < 8; k++) {
        if (!isfinite(dv[k])) {
            cov_error_set(e, "%s: a training parameter is not finite", path);
            return -1;
        }
    }
    for (int k = 0; k < 6; k++) {
        if (!isfinite(q->imp[k])) {
            cov_error_set(e, "%s: %s is not finite", path, IMP_KEYS[k]);
            return -1;
        }
    }
    if (q->imp_flags & ~(uint32_t)COV_CKPT_IMP_FLAGS) {
        cov_error_set(e, "%s: unknown [improved] flags 0x%x in the header", path,
                      (unsigned)q->imp_flags);
        return -1;
    }
    return 0;
}

/* A random field's stand-in for its cells' CRC: the CRC-32 of "random"
 * and the [fields] keys (parts_min, parts_max, altitude_min, altitude_max,
 * a byte each), so that a run resumes only with the same kind of field. */
static uint32_t random_crc(const cov_fieldgen_spec *s)
{
    const unsigned char b[10] = {'r', 'a', 'n', 'd', 'o', 'm', (unsigned char)s->parts_min,
                                 (unsigned char)s->parts_max, (unsigned char)s->alt_min,
                                 (unsigned char)s->alt_max};
    return cov_crc32(0, b, sizeof b);
}

/* The field a checkpoint's CRC stands for, when it is a random one's. */
static void field_str(uint32_t crc, char *out, size_t size)
{
    for (int a = 1; a <= COV_MAX_DRONES; a++)
        for (int b = a; b <= COV_MAX_DRONES; b++)
            for (int lo = 1; lo < COV_MAX_Z; lo++)
                for (int hi = lo; hi < COV_MAX_Z; hi++) {
                    const cov_fieldgen_spec s = {a, b, lo, hi};
                    if (random_crc(&s) == crc) {
                        snprintf(out, size, "field = random, parts %d .. %d, altitudes %d .. %d",
                                 a, b, lo, hi);
                        return;
                    }
                }
    snprintf(out, size, "a field file's cells, CRC-32 %08x", (unsigned)crc);
}

void cov_ckpt_params_of(const cov_config *c, cov_ckpt_params *p)
{
    memset(p, 0, sizeof *p);
    p->gamma = c->gamma;
    p->alpha = c->alpha;
    p->eps_max = c->eps_max;
    p->eps_min = c->eps_min;
    p->eps_decay = c->eps_decay;
    p->shaping = c->shaping;
    p->reward = (uint32_t)c->reward;
    p->max_steps = (uint32_t)c->max_steps;
    p->change_episode = c->change_episode;
    size_t cells = (size_t)c->nx * (size_t)c->ny;
    for (int k = 0; k < 2; k++) {
        p->fov_deg[k] = c->phase[k].fov_deg;
        p->field_crc[k] = c->phase[k].random ? random_crc(&c->fields)
                                             : cov_crc32(0, c->phase[k].field.cell, cells);
    }
    p->method = c->method;
    if (c->method == COV_METHOD_IMPROVED) {
        const double v[6] = {c->imp_alpha, c->imp_eps_min, c->eps_decay_episodes,
                             c->q_init,    c->lambda,      c->step_cost};
        memcpy(p->imp, v, sizeof v);
        p->imp_flags = (uint32_t)(c->imp_share ? COV_CKPT_IMP_SHARE : 0) |
                       (uint32_t)(c->imp_avoid_stay ? COV_CKPT_IMP_AVOID_STAY : 0) |
                       (uint32_t)(c->imp_view ? COV_CKPT_IMP_VIEW : 0) |
                       (uint32_t)(c->imp_cells ? 0 : COV_CKPT_IMP_NO_CELLS) |
                       (uint32_t)c->imp_tiles << COV_CKPT_IMP_TILES_SHIFT |
                       (uint32_t)(c->imp_relative ? COV_CKPT_IMP_RELATIVE : 0) |
                       (uint32_t)(c->imp_unseen ? COV_CKPT_IMP_UNSEEN : 0) |
                       (uint32_t)(c->field_random ? COV_CKPT_IMP_RANDOM : 0) |
                       (uint32_t)(c->imp_camera_inferred ? COV_CKPT_IMP_CAMERA : 0) |
                       (uint32_t)c->imp_recent << COV_CKPT_IMP_RECENT_SHIFT;
    }
}

static const char *method_name(int m)
{
    return m == COV_METHOD_PAPER ? "paper" : m == COV_METHOD_IMPROVED ? "improved" : "unknown";
}

int cov_ckpt_method_check(const char *path, const cov_ckpt_params *ckpt,
                          const cov_ckpt_params *cfg, cov_error *e)
{
    if (ckpt->method != cfg->method) {
        cov_error_set(e, "%s: a checkpoint of learning.method = %s; this run has method = %s "
                      "(run it with --method %s)", path, method_name(ckpt->method),
                      method_name(cfg->method), method_name(ckpt->method));
        return -1;
    }
    /* the improved method's layout and decision rule */
    static const struct {
        uint32_t bit;
        const char *name;
    } flags[7] = {{COV_CKPT_IMP_SHARE, "improved.share"},
                  {COV_CKPT_IMP_AVOID_STAY, "improved.avoid_stay"},
                  {COV_CKPT_IMP_VIEW, "improved.view"},
                  {COV_CKPT_IMP_NO_CELLS, "improved.cells"},
                  {COV_CKPT_IMP_RELATIVE, "improved.relative"},
                  {COV_CKPT_IMP_UNSEEN, "improved.unseen"},
                  {COV_CKPT_IMP_CAMERA, "improved.camera (1: inferred)"}};
    for (int k = 0; k < 7; k++) {
        if ((ckpt->imp_flags ^ cfg->imp_flags) & flags[k].bit) {
            /* NO_CELLS is stored negated: a checkpoint before it has cells */
            const int neg = flags[k].bit == COV_CKPT_IMP_NO_CELLS;
            cov_error_set(e, "%s: trained with %s = %d; the configuration has %d", path,
                          flags[k].name, ((ckpt->imp_flags & flags[k].bit) != 0) ^ neg,
                          ((cfg->imp_flags & flags[k].bit) != 0) ^ neg);
            return -1;
        }
    }
    /* the fields of several bits */
    static const struct {
        uint32_t mask;
        int shift;
        const char *name;
    } fields[2] = {{COV_CKPT_IMP_TILES, COV_CKPT_IMP_TILES_SHIFT, "improved.tiles"},
                   {COV_CKPT_IMP_RECENT, COV_CKPT_IMP_RECENT_SHIFT, "improved.recent"}};
    for (int k = 0; k < 2; k++) {
        const uint32_t vk = (ckpt->imp_flags & fields[k].mask) >> fields[k].shift,
                       vc = (cfg->imp_flags & fields[k].mask) >> fields[k].shift;
        if (vk != vc) {
            cov_error_set(e, "%s: trained with %s = %u; the configuration has %u", path,
                          fields[k].name, vk, vc);
            return -1;
        }
    }
    return 0;
}

int cov_ckpt_params_check(const char *path, const cov_ckpt_params *a,
                          const cov_ckpt_params *b, cov_error *e)
{
    static const char *names[8] = {"learning.gamma",         "learning.alpha",
                                   "learning.epsilon_max",   "learning.epsilon_min",
                                   "learning.epsilon_decay", "learning.shaping",
                                   "world.fov_deg",          "change.fov_deg"};
    const double va[8] = {a->gamma, a->alpha, a->eps_max, a->eps_min,
                          a->eps_decay, a->shaping, a->fov_deg[0], a->fov_deg[1]};
    const double vb[8] = {b->gamma, b->alpha, b->eps_max, b->eps_min,
                          b->eps_decay, b->shaping, b->fov_deg[0], b->fov_deg[1]};
    if (cov_ckpt_method_check(path, a, b, e))
        return -1;
    for (int k = 0; k < 8; k++) {
        if (va[k] != vb[k]) {
            cov_error_set(e, "%s: trained with %s = %.17g; the configuration has %.17g", path,
                          names[k], va[k], vb[k]);
            return -1;
        }
    }
    for (int k = 0; k < 6; k++) {
        if (a->imp[k] != b->imp[k]) {
            cov_error_set(e, "%s: trained with %s = %.17g; the configuration has %.17g", path,
                          IMP_KEYS[k], a->imp[k], b->imp[k]);
            return -1;
        }
    }
    if (a->reward != b->reward || a->max_steps != b->max_steps ||
        a->change_episode != b->change_episode) {
        cov_error_set(e, "%s: trained with learning.reward %u, world.max_steps %u, "
                      "change.episode %d; the configuration has %u, %u, %d", path, a->reward,
                      a->max_steps, a->change_episode, b->reward, b->max_steps,
                      b->change_episode);
        return -1;
    }
    for (int k = 0; k < 2; k++) {
        if (a->field_crc[k] != b->field_crc[k]) {
            char fa[96], fb[96];
            field_str(a->field_crc[k], fa, sizeof fa);
            field_str(b->field_crc[k], fb, sizeof fb);
            cov_error_set(e, "%s: trained on another field of interest (%s): the checkpoint's "
                          "is %s; the configuration's is %s (only a checkpoint trained on "
                          "random fields, field = random, evaluates on a field it never saw)",
                          path, k ? "change.field" : "world.field", fa, fb);
            return -1;
        }
    }
    return 0;
}
