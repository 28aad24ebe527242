/* Optimal-length oracle for the programs: picks the table or per-start BFS. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cov/ckpt.h"
#include "cov/optimal.h"

/* Bound mode: every success state, by a scan of the joint states. */
static int bound_init(cov_optimal *o, const cov_world *w, uint64_t n, cov_error *e)
{
    o->bound = 1;
    o->succ = malloc(COV_OPTIMAL_BOUND_SUCC * sizeof *o->succ);
    if (!o->succ) {
        cov_error_fail(e, "oracle: out of memory");
        return -1;
    }
    for (uint64_t c = 0; c < n; c++) {
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        if (cov_state_invalid(w, &s) || !cov_is_success(w, &s))
            continue;
        if (o->nsucc == COV_OPTIMAL_BOUND_SUCC) {
            o->status = COV_ORACLE_TOO_LARGE; /* too many to keep: no bound */
            return 0;
        }
        o->succ[o->nsucc++] = s;
    }
    o->status = o->nsucc ? 0 : COV_ORACLE_NO_SUCCESS;
    return 0;
}

static int l1(cov_pos a, cov_pos b)
{
    int dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
}

static int bound_of(const cov_optimal *o, const cov_state *s)
{
    int best = -1;
    for (size_t k = 0; k < o->nsucc; k++) {
        int m = 0;
        for (int d = 0; d < o->w->n; d++) {
            int v = l1(s->p[d], o->succ[k].p[d]);
            m = v > m ? v : m;
        }
        if (best < 0 || m < best)
            best = m;
    }
    return best;
}

/* The joint successor codes of state q (position indices) under every joint
 * action, digit 0 fastest, by cov_step's rule: drones move in order; a
 * target cell that holds another drone (moved or not) blocks. */
static void successors(int n, int nj, const uint32_t *mv, const uint32_t *pw, const uint32_t q[],
                       uint32_t *row)
{
    const uint32_t *m[COV_MAX_DRONES];
    for (int i = 0; i < n; i++)
        m[i] = mv + q[i] * COV_NUM_ACTIONS;
    int dig[COV_MAX_DRONES] = {0};
    for (int a = 0; a < nj; a++) {
        uint32_t cur[COV_MAX_DRONES];
        for (int i = 0; i < n; i++)
            cur[i] = q[i];
        uint32_t code = 0;
        for (int i = 0; i < n; i++) {
            uint32_t t = m[i][dig[i]];
            int blocked = 0;
            for (int j = 0; j < n; j++)
                blocked |= (j != i) & (cur[j] == t);
            if (!blocked)
                cur[i] = t;
        }
        for (int i = 0; i < n; i++)
            code += cur[i] * pw[i];
        row[a] = code;
        for (int i = 0; i < n && ++dig[i] == COV_NUM_ACTIONS; i++)
            dig[i] = 0;
    }
}

int cov_optimal_table_fast(const cov_world *w, int16_t *dist, uint64_t nstates, uint32_t *succ)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    const int n = w->n, nj = cov_joint_count(n), zl = w->nz - 1;
    const uint32_t P = (uint32_t)(w->nx * w->ny * zl);
    /* mv[q 6 + a]: position index q after action a alone (cov_step's rule) */
    uint32_t *mv = malloc((size_t)P * COV_NUM_ACTIONS * sizeof *mv);
    if (!mv)
        return succ ? cov_oracle_table_ws(w, dist, nstates, succ)
                    : cov_oracle_table(w, dist, nstates);
    for (uint32_t q = 0; q < P; q++) {
        const cov_pos p = {(uint8_t)((q / (uint32_t)zl) / (uint32_t)w->ny),
                           (uint8_t)((q / (uint32_t)zl) % (uint32_t)w->ny),
                           (uint8_t)(q % (uint32_t)zl + 1)};
        for (int a = 0; a < COV_NUM_ACTIONS; a++)
            mv[q * COV_NUM_ACTIONS + (uint32_t)a] =
                (uint32_t)cov_pos_index(w, cov_move1(p, a, w->nx, w->ny, w->nz));
    }
    uint32_t pw[COV_MAX_DRONES];
    pw[0] = 1;
    for (int i = 1; i < n; i++)
        pw[i] = pw[i - 1] * P;
    int any = 0;
    for (uint64_t c = 0; c < nstates; c++) {
        uint32_t q[COV_MAX_DRONES], rest = (uint32_t)c;
        int bad = 0;
        for (int i = 0; i < n; i++) {
            q[i] = rest % P;
            rest /= P;
            for (int j = 0; j < i; j++)
                bad |= q[j] == q[i];
        }
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        int goal = !bad && cov_is_success(w, &s);
        /* -2: invalid (two drones on one cell), never assigned, reported -1 */
        dist[c] = goal ? 0 : bad ? -2 : -1;
        any |= goal;
        if (!succ)
            continue;
        uint32_t *row = succ + c * (uint64_t)nj;
        if (bad) {
            for (int a = 0; a < nj; a++)
                row[a] = (uint32_t)c;
            continue;
        }
        successors(n, nj, mv, pw, q, row);
    }
    if (!any) {
        free(mv);
        return COV_ORACLE_NO_SUCCESS;
    }
    /* the sweeps of cov_oracle_table: dist[c] = k when a successor has k - 1
     * (the successors from the workspace, or computed again each sweep) */
    uint32_t local[COV_MAX_JOINT];
    int k = 0, changed = 1;
    while (changed && k < INT16_MAX - 1) {
        changed = 0;
        k++;
        for (uint64_t c = 0; c < nstates; c++) {
            if (dist[c] != -1)
                continue;
            const uint32_t *row = succ + c * (uint64_t)nj;
            if (!succ) {
                uint32_t q[COV_MAX_DRONES], rest = (uint32_t)c;
                for (int i = 0; i < n; i++) {
                    q[i] = rest % P;
                    rest /= P;
                }
                successors(n, nj, mv, pw, q, local);
                row = local;
            }
            for (int a = 0; a < nj; a++) {
                if (dist[row[a]] == k - 1) {
                    dist[c] = (int16_t)k;
                    changed = 1;
                    break;
                }
            }
        }
    }
    for (uint64_t c = 0; c < nstates; c++)
        if (dist[c] == -2)
            dist[c] = -1;
    free(mv);
    return k - 1;
}

int cov_optimal_init(cov_optimal *o, const cov_world *w, cov_error *e)
{
    memset(o, 0, sizeof *o);
    o->w = w;
    uint64_t joint = (uint64_t)cov_joint_count(w->n);
    uint64_t n = cov_oracle_states(w, COV_OPTIMAL_BFS_STATES);
    if (n == 0) {
        o->status = COV_ORACLE_TOO_LARGE;
        return 0;
    }
    o->nstates = n;
    if (n * joint <= COV_OPTIMAL_TABLE_WORK) {
        o->dist = malloc(n * sizeof *o->dist);
        if (!o->dist) {
            cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
            return -1;
        }
        /* successor codes once, when they fit COV_OPTIMAL_SUCC_BYTES: the
         * same table, faster */
        uint32_t *succ = n * joint * sizeof(uint32_t) <= COV_OPTIMAL_SUCC_BYTES
                             ? malloc(n * joint * sizeof(uint32_t))
                             : NULL;
        o->status = cov_optimal_table_fast(w, o->dist, n, succ);
        free(succ);
        return 0;
    }
    if (w->n >= 4)
        return bound_init(o, w, n, e);
    o->queue = malloc(n * sizeof *o->queue);
    o->seen = malloc(((n + 63) / 64) * sizeof *o->seen);
    if (!o->queue || !o->seen) {
        cov_optimal_free(o);
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    o->status = cov_any_success(w) == 0 ? COV_ORACLE_NO_SUCCESS : 0;
    return 0;
}

int cov_optimal_of(cov_optimal *o, const cov_state *s)
{
    if (o->status < 0)
        return o->status;
    if (o->dist) {
        int d = o->dist[cov_state_encode(o->w, s)];
        return d >= 0 ? d : COV_ORACLE_UNREACHABLE;
    }
    if (o->bound)
        return bound_of(o, s);
    return cov_oracle_bfs(o->w, s, o->queue, o->seen, o->nstates);
}

void cov_optimal_free(cov_optimal *o)
{
    free(o->dist);
    free(o->queue);
    free(o->seen);
    free(o->succ);
    o->succ = NULL;
    o->nsucc = 0;
    o->dist = NULL;
    o->queue = NULL;
    o->seen = NULL;
}

/* ---- the table's cache file ---- */

static const char ORACLE_MAGIC[8] = {'C', 'O', 'V', 'O', 'R', 'C', 'L', '\0'};
#define ORACLE_VERSION 1u
#define ORACLE_ID_MAX (4 * (6 + COV_MAX_Z) + 8 * COV_GROUND_WORDS)

static void le32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t rd32(const unsigned char *b)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)b[i] << (8 * i);
    return v;
}

/* What the table depends on, as bytes: team, grid, footprint widths, field. */
static size_t world_id(const cov_world *w, unsigned char *b)
{
    size_t k = 0;
    const int head[6] = {w->n, w->nx, w->ny, w->nz, w->nwords, COV_MAX_Z};
    for (int i = 0; i < 6; i++, k += 4)
        le32(b + k, (uint32_t)head[i]);
    for (int z = 0; z < COV_MAX_Z; z++, k += 4)
        le32(b + k, (uint32_t)w->half[z]);
    for (int i = 0; i < w->nwords; i++, k += 8) {
        le32(b + k, (uint32_t)w->foi.w[i]);
        le32(b + k + 4, (uint32_t)(w->foi.w[i] >> 32));
    }
    return k;
}

static uint64_t fnv64(const unsigned char *b, size_t n)
{
    uint64_t h = 1469598103934665603ULL;
    for (size_t k = 0; k < n; k++) {
        h ^= b[k];
        h *= 1099511628211ULL;
    }
    return h;
}

/* Reads the table of world id into o->dist: 1 read, 0 not there or not
 * this world's (*ours: the file is a table of this project), -1 memory. */
static int cache_read(const char *path, const unsigned char *id, size_t idlen, cov_optimal *o,
                      int *ours)
{
    *ours = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    const size_t head = 8 + 4 + 4 + 8 + 4;
    const size_t total = head + idlen + 2 * o->nstates + 4;
    unsigned char *b = malloc(total + 1);
    if (!b) {
        fclose(f);
        return -1;
    }
    size_t got = fread(b, 1, total + 1, f);
    fclose(f);
    int ok = got >= 8 && memcmp(b, ORACLE_MAGIC, 8) == 0;
    *ours = ok;
    ok = ok && got == total && rd32(b + 8) == ORACLE_VERSION && rd32(b + 12) == idlen &&
         rd32(b + 16) == (uint32_t)o->nstates && rd32(b + 20) == (uint32_t)(o->nstates >> 32) &&
         memcmp(b + head, id, idlen) == 0 && rd32(b + total - 4) == cov_crc32(0, b, total - 4);
    if (ok) {
        const unsigned char *p = b + head + idlen;
        int status = (int)rd32(b + 24), top = -1;
        for (uint64_t k = 0; k < o->nstates; k++, p += 2) {
            o->dist[k] = (int16_t)(uint16_t)(p[0] | p[1] << 8);
            top = o->dist[k] > top ? o->dist[k] : top;
        }
        ok = status == top || (status == COV_ORACLE_NO_SUCCESS && top < 0);
        if (ok)
            o->status = status;
    }
    free(b);
    return ok;
}

static void cache_write(const char *path, const unsigned char *id, size_t idlen,
                        const cov_optimal *o)
{
    const size_t head = 8 + 4 + 4 + 8 + 4;
    const size_t total = head + idlen + 2 * o->nstates + 4;
    unsigned char *b = malloc(total);
    if (!b)
        return;
    memcpy(b, ORACLE_MAGIC, 8);
    le32(b + 8, ORACLE_VERSION);
    le32(b + 12, (uint32_t)idlen);
    le32(b + 16, (uint32_t)o->nstates);
    le32(b + 20, (uint32_t)(o->nstates >> 32));
    le32(b + 24, (uint32_t)o->status);
    memcpy(b + head, id, idlen);
    unsigned char *p = b + head + idlen;
    for (uint64_t k = 0; k < o->nstates; k++, p += 2) {
        uint16_t v = (uint16_t)o->dist[k];
        p[0] = (unsigned char)v;
        p[1] = (unsigned char)(v >> 8);
    }
    le32(p, cov_crc32(0, b, total - 4));
    char tmp[COV_PATH_MAX + 96];
    snprintf(tmp, sizeof tmp, "%s.%ld.tmp", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(b, 1, total, f) == total;
    if (f)
        ok &= fclose(f) == 0;
    free(b);
    if (!ok || rename(tmp, path) != 0)
        remove(tmp);
}

int cov_optimal_init_cached(cov_optimal *o, const cov_world *w, const char *cache_dir,
                            int *cached, cov_error *e)
{
    if (cached)
        *cached = 0;
    uint64_t joint = (uint64_t)cov_joint_count(w->n);
    uint64_t n = cache_dir ? cov_oracle_states(w, COV_OPTIMAL_BFS_STATES) : 0;
    if (!cache_dir || n == 0 || n * joint > COV_OPTIMAL_TABLE_WORK)
        return cov_optimal_init(o, w, e);
    unsigned char id[ORACLE_ID_MAX];
    size_t idlen = world_id(w, id);
    char path[COV_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/oracle-%016llx.dist", cache_dir,
             (unsigned long long)fnv64(id, idlen));
    memset(o, 0, sizeof *o);
    o->w = w;
    o->nstates = n;
    o->dist = malloc(n * sizeof *o->dist);
    if (!o->dist) {
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    int ours = 0, rc = cache_read(path, id, idlen, o, &ours);
    if (rc < 0) {
        cov_optimal_free(o);
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    if (rc == 1) {
        if (cached)
            *cached = 1;
        return 0;
    }
    cov_optimal_free(o);
    if (cov_optimal_init(o, w, e))
        return -1;
    /* a file of that name that is not an oracle table is not ours to replace */
    if (o->dist && (ours || access(path, F_OK) != 0))
        cache_write(path, id, idlen, o);
    return 0;
}
