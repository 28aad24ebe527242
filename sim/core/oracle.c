/* Optimal-length oracle: exact BFS and distance tables over the joint state
 * space (the success sets and the lower bound: bound.c). */
#include "cov/sim.h"

#include "cov/bits.h"

static uint64_t positions(const cov_world *w)
{
    return (uint64_t)w->nx * (uint64_t)w->ny * (uint64_t)(w->nz - 1);
}

uint64_t cov_oracle_states(const cov_world *w, uint64_t limit)
{
    uint64_t p = positions(w), total = 1;
    for (int i = 0; i < w->n; i++) {
        if (total > limit / p)
            return 0;
        total *= p;
    }
    return total > limit ? 0 : total;
}

uint32_t cov_state_encode(const cov_world *w, const cov_state *s)
{
    uint32_t p = (uint32_t)positions(w), code = 0;
    for (int i = w->n - 1; i >= 0; i--)
        code = code * p + (uint32_t)cov_pos_index(w, s->p[i]);
    return code;
}

void cov_state_decode(const cov_world *w, uint32_t code, cov_state *s)
{
    uint32_t p = (uint32_t)positions(w);
    uint32_t zl = (uint32_t)(w->nz - 1);
    for (int i = 0; i < w->n; i++) {
        uint32_t q = code % p;
        code /= p;
        s->p[i].z = (uint8_t)(q % zl + 1u);
        q /= zl;
        s->p[i].y = (uint8_t)(q % (uint32_t)w->ny);
        s->p[i].x = (uint8_t)(q / (uint32_t)w->ny);
    }
}

int cov_oracle_bfs(const cov_world *w, const cov_state *start,
                   uint32_t *queue, uint64_t *seen, uint64_t nstates)
{
    if (cov_oracle_states(w, nstates) == 0 || cov_oracle_states(w, nstates) != nstates)
        return COV_ORACLE_TOO_LARGE;
    if (cov_is_success(w, start))
        return 0;
    for (uint64_t k = 0; k < (nstates + 63) / 64; k++)
        seen[k] = 0;
    int nj = cov_joint_count(w->n);
    uint64_t head = 0, tail = 0;
    uint32_t c0 = cov_state_encode(w, start);
    seen[c0 >> 6] |= (uint64_t)1 << (c0 & 63);
    queue[tail++] = c0;
    int depth = 0;
    while (head < tail) {
        uint64_t layer_end = tail;
        depth++;
        while (head < layer_end) {
            cov_state s;
            cov_state_decode(w, queue[head++], &s);
            for (int a = 0; a < nj; a++) {
                uint8_t act[COV_MAX_DRONES];
                cov_state t = s;
                cov_joint_decode(w->n, a, act);
                cov_step(w, &t, act);
                uint32_t c = cov_state_encode(w, &t);
                uint64_t bit = (uint64_t)1 << (c & 63);
                if (seen[c >> 6] & bit)
                    continue;
                if (cov_is_success(w, &t))
                    return depth;
                seen[c >> 6] |= bit;
                queue[tail++] = c;
            }
        }
    }
    return cov_any_success(w) == 0 ? COV_ORACLE_NO_SUCCESS : COV_ORACLE_UNREACHABLE;
}

int cov_oracle_table(const cov_world *w, int16_t *dist, uint64_t nstates)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    int nj = cov_joint_count(w->n);
    int any = 0;
    for (uint64_t c = 0; c < nstates; c++) {
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        int goal = !cov_state_invalid(w, &s) && cov_is_success(w, &s);
        dist[c] = goal ? 0 : -1;
        any |= goal;
    }
    if (!any)
        return COV_ORACLE_NO_SUCCESS;
    int k = 0, changed = 1;
    while (changed && k < INT16_MAX - 1) {
        changed = 0;
        k++;
        for (uint64_t c = 0; c < nstates; c++) {
            if (dist[c] >= 0)
                continue;
            cov_state s;
            cov_state_decode(w, (uint32_t)c, &s);
            if (cov_state_invalid(w, &s))
                continue;
            for (int a = 0; a < nj; a++) {
                uint8_t act[COV_MAX_DRONES];
                cov_state t = s;
                cov_joint_decode(w->n, a, act);
                cov_step(w, &t, act);
                if (dist[cov_state_encode(w, &t)] == k - 1) {
                    dist[c] = (int16_t)k;
                    changed = 1;
                    break;
                }
            }
        }
    }
    /* the last sweep (distance k) assigned nothing */
    return k - 1;
}

/* ---- the table by a backward search ----
 *
 * The joint step is n single moves in a row (drone 0 first), each applied to
 * the positions of that moment. So the states one step before a set R of
 * states are found one drone at a time, the last mover first: R_n = R,
 * R_i = the states from which drone i's move (any of its 6 actions, the
 * others where they are) lands in R_{i+1}; R_0 is the set of states from
 * which some joint action leads into R. Drone i's move ends at v in R_{i+1}
 * from
 *   - v itself, if some action leaves it there: the move clipped at the
 *     grid's edge (or altitudes 1 .. nz-1), or a target cell holding another
 *     drone;
 *   - v with drone i one cell away, at a free cell p next to its cell in v:
 *     the action from p towards that cell (free: no other drone on it).
 * Every state of each R_i is valid (distinct cells). With R = the states at
 * distance k - 1 (k = 1, 2, ...), the states of R_0 that have no distance yet
 * are exactly those at distance k: the table of cov_oracle_table, state for
 * state. A state of R_i (i >= 1) met in an earlier sweep is not expanded
 * again (its predecessors were, and every state of R_0 they led to has its
 * distance), so each state of each layer is expanded once, 64 at a time
 * (bw_run), instead of 6^n successors of every state in every sweep. */

typedef struct bw_ctx {
    uint32_t P;                   /* positions */
    int n;
    int64_t step[6];              /* the position index change of each action */
    uint32_t pw[COV_MAX_DRONES];  /* P^i */
    const uint8_t *inside;        /* [P]: bit a set when action a stays in the grid */
    const uint64_t *in_a[6];      /* bitsets over the positions: action a stays in the grid */
    const uint64_t *edge;         /* ... some action is clipped */
} bw_ctx;

/* Bits s .. s+len-1 (len 1 .. 64) of bitset B (one word of padding). */
static uint64_t bits_at(const uint64_t *B, uint32_t s, int len)
{
    const uint32_t w = s >> 6, o = s & 63;
    uint64_t v = B[w] >> o;
    if (o && (int)o + len > 64)
        v |= B[w + 1] << (64 - o);
    return len == 64 ? v : v & (((uint64_t)1 << len) - 1);
}

/* out |= m with bit t of m the state base + t (every bit of m a state). */
static void or_at(uint64_t *out, int64_t base, uint64_t m)
{
    if (!m)
        return;
    if (base < 0) { /* only bits of valid states are set, so -base < 64 */
        m >>= -base;
        base = 0;
    }
    const uint64_t w = (uint64_t)base >> 6;
    const int o = (int)(base & 63);
    out[w] |= m << o;
    if (o && (m >> (64 - o)))
        out[w + 1] |= m >> (64 - o);
}

/* R_i from R_{i+1} (see above) on a run of states c0 .. c0+len-1 in which
 * only drone 0's position changes (s0 .. s0+len-1; the others' in q), those
 * of R_{i+1} in bits: 64 states at a time. */
static void bw_run(const bw_ctx *c, int i, const uint32_t q[], int64_t c0, uint32_t s0, int len,
                   uint64_t bits, uint64_t *out)
{
    const int n = c->n;
    const uint64_t all = len == 64 ? ~(uint64_t)0 : (((uint64_t)1 << len) - 1);
    if (i == 0) {
        /* drone 0 moves: from s0 + t + step, a cell in the grid no other
         * drone holds; stays where some action is clipped or blocked */
        uint64_t stay = bits_at(c->edge, s0, len);
        for (int a = 0; a < 6; a++) {
            uint64_t m = bits & bits_at(c->in_a[a], s0, len);
            for (int j = 1; j < n; j++) {
                const int64_t t = (int64_t)q[j] - c->step[a] - (int64_t)s0;
                if (t >= 0 && t < len && ((c->inside[s0 + (uint32_t)t] >> a) & 1u)) {
                    m &= ~((uint64_t)1 << t);     /* that cell holds drone j */
                    stay |= (uint64_t)1 << t;     /* ... so this action is blocked */
                }
            }
            or_at(out, c0 + c->step[a], m);
        }
        or_at(out, c0, bits & stay & all);
        return;
    }
    /* drone i moves (its cell q[i] the same over the run): from qi + step, a
     * cell in the grid that drones j >= 1 do not hold (the bit where drone 0
     * holds it left out); stays where clipped or blocked */
    const uint32_t qi = q[i];
    const unsigned ins = c->inside[qi];
    uint64_t stay = ins != 0x3fu ? all : 0;
    for (int a = 0; a < 6; a++) {
        if (!((ins >> a) & 1u))
            continue;
        const uint32_t p = (uint32_t)((int64_t)qi + c->step[a]);
        int held = 0;
        for (int j = 1; j < n; j++)
            held |= (j != i) & (q[j] == p);
        if (held) {
            stay = all;
            continue;
        }
        uint64_t m = bits;
        const int64_t t = (int64_t)p - (int64_t)s0;
        if (t >= 0 && t < len) {
            m &= ~((uint64_t)1 << t);
            stay |= (uint64_t)1 << t;
        }
        or_at(out, c0 + c->step[a] * (int64_t)c->pw[i], m);
    }
    or_at(out, c0, bits & stay);
}

/* Sets in out the states R_i of drone i from R_{i+1} = in (see above), a
 * word at a time, split where drone 0's position wraps round (the others'
 * positions change there). */
static void bw_layer(const bw_ctx *c, int i, const uint64_t *in, uint64_t *out, uint64_t words,
                     uint64_t nstates)
{
    const uint32_t P = c->P;
    const int n = c->n;
    for (uint64_t k = 0; k < words; k++)
        out[k] = 0;
    for (uint64_t k = 0; k < words; k++) {
        const uint64_t word = in[k];
        if (!word)
            continue;
        uint32_t q[COV_MAX_DRONES], rest = (uint32_t)(k * 64);
        for (int j = 0; j < n; j++) {
            q[j] = rest % P;
            rest /= P;
        }
        uint64_t c0 = k * 64;
        const uint64_t end = c0 + 64 < nstates ? c0 + 64 : nstates;
        while (c0 < end) {
            const uint64_t room = P - q[0];
            const int len = (int)(end - c0 < room ? end - c0 : room);
            const int off = (int)(c0 - k * 64);
            uint64_t bits = word >> off;
            if (len < 64)
                bits &= ((uint64_t)1 << len) - 1;
            if (bits)
                bw_run(c, i, q, (int64_t)c0, q[0], len, bits, out);
            c0 += (uint64_t)len;
            /* the next run: drone 0 back at 0, the carry up */
            q[0] += (uint32_t)len;
            for (int j = 0; j + 1 < n && q[j] >= P; j++) {
                q[j] -= P;
                q[j + 1]++;
            }
        }
    }
}

int cov_oracle_table_bw(const cov_world *w, int16_t *dist, uint64_t nstates, uint64_t *ws)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    for (uint64_t s = 0; s < nstates; s++) {
        cov_state st;
        cov_state_decode(w, (uint32_t)s, &st);
        dist[s] = !cov_state_invalid(w, &st) && cov_is_success(w, &st) ? 0 : -1;
    }
    return cov_oracle_table_bw_from(w, dist, nstates, ws);
}

int cov_oracle_table_bw_from(const cov_world *w, int16_t *dist, uint64_t nstates, uint64_t *ws)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    bw_ctx c;
    c.n = w->n;
    c.P = (uint32_t)positions(w);
    for (int i = 0; i < COV_MAX_DRONES; i++)
        c.pw[i] = i == 0 ? 1 : i < c.n ? c.pw[i - 1] * c.P : 0;
    const int zl = w->nz - 1;
    const int64_t sx = (int64_t)zl * w->ny, sy = zl;
    const int64_t step[6] = {-sx, sx, -sy, sy, -1, 1}; /* COV_XM .. COV_ZP */
    for (int a = 0; a < 6; a++)
        c.step[a] = step[a];
    const uint64_t words = (nstates + 63) / 64;
    uint64_t *cur = ws, *other = ws + words;
    /* seen[i - 1]: the states of every R_i so far (i = 1 .. n-1) */
    uint64_t *seen = ws + 2 * words;
    /* per position: 7 bitsets (each with a word of padding), a byte */
    const uint64_t pwords = c.P / 64 + 2;
    uint64_t *pbits = ws + (uint64_t)(c.n + 1) * words;
    uint8_t *inside = (uint8_t *)(pbits + 7 * pwords);
    for (uint64_t j = 0; j < (uint64_t)(c.n - 1) * words; j++)
        seen[j] = 0;
    for (uint64_t j = 0; j < 7 * pwords; j++)
        pbits[j] = 0;
    for (uint32_t q = 0; q < c.P; q++) {
        const cov_pos p = {(uint8_t)(q / (uint32_t)zl / (uint32_t)w->ny),
                           (uint8_t)(q / (uint32_t)zl % (uint32_t)w->ny),
                           (uint8_t)(q % (uint32_t)zl + 1)};
        unsigned m = 0;
        for (int a = 0; a < 6; a++)
            m |= (unsigned)!cov_same_pos(cov_move1(p, a, w->nx, w->ny, w->nz), p) << a;
        inside[q] = (uint8_t)m;
        for (int a = 0; a < 6; a++)
            pbits[a * pwords + q / 64] |= (uint64_t)((m >> a) & 1u) << (q % 64);
        pbits[6 * pwords + q / 64] |= (uint64_t)(m != 0x3fu) << (q % 64);
    }
    c.inside = inside;
    for (int a = 0; a < 6; a++)
        c.in_a[a] = pbits + (uint64_t)a * pwords;
    c.edge = pbits + 6 * pwords;
    int any = 0;
    for (uint64_t j = 0; j < words; j++) {
        uint64_t goals = 0;
        for (uint64_t b = 0; b < 64 && j * 64 + b < nstates; b++)
            goals |= (uint64_t)(dist[j * 64 + b] == 0) << b;
        cur[j] = goals;
        any |= goals != 0;
    }
    if (!any)
        return COV_ORACLE_NO_SUCCESS;
    int k = 0;
    for (;;) {
        if (k + 1 >= INT16_MAX - 1)
            return k;
        for (int i = c.n - 1; i >= 0; i--) {
            bw_layer(&c, i, cur, other, words, nstates);
            uint64_t *t = cur;
            cur = other;
            other = t;
            if (i == 0)
                break;
            /* a state of R_i in an earlier sweep had its predecessors
             * then, and every state of R_0 they led to has a distance:
             * only the new ones go on */
            uint64_t *sn = seen + (uint64_t)(i - 1) * words;
            for (uint64_t j = 0; j < words; j++) {
                const uint64_t fresh = cur[j] & ~sn[j];
                sn[j] |= fresh;
                cur[j] = fresh;
            }
        }
        /* R_0 without the states that have a distance: distance k + 1 */
        int more = 0;
        for (uint64_t j = 0; j < words; j++) {
            uint64_t keep = 0;
            for (uint64_t bits = cur[j]; bits; bits &= bits - 1) {
                const int b = cov_ctz64(bits);
                const uint64_t s = j * 64 + (uint64_t)b;
                if (dist[s] < 0) {
                    dist[s] = (int16_t)(k + 1);
                    keep |= (uint64_t)1 << b;
                }
            }
            cur[j] = keep;
            more |= keep != 0;
        }
        if (!more)
            return k;
        k++;
    }
}
