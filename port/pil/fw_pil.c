/* covpil-m4: a whole drone on the Cortex-M4F, for processor-in-the-loop
 * runs (covrun --pil I). The agent core and the drone's side of the
 * protocol (cov/dronecore.h: the same code as covagent's) behind UART0,
 * which carries the LCM messages as COBS frames with a CRC-32 (cov/frame.h)
 * to covbridge on the host, which puts them on LCM; a state and an answer
 * travel as their difference from the previous one (cov/delta.h).
 *
 *   boot:  the bridge sends the boot record (cov/pilboot.h: which drone,
 *          the learning parameters, the run id) until the firmware answers
 *          READY (or refuses: a configuration beyond the compiled maxima)
 *   run:   each COV_STATE is learned and answered (COV_ACTION, COV_DIGEST);
 *          heartbeats every 100 ms of the board's clock; a recovering
 *          simulator gets COV_RECOVER; a rejoining peer gets every copy of
 *          theta (COV_THETA)
 *   end:   the theta snapshot, "done" heartbeats, then COV_CH_STATS: the
 *          instructions per decision (median, maximum), per control step,
 *          the stack's high-water mark; exit status 0
 *
 * theta lives in a static cov_agent: the firmware writes no checkpoint (the
 * host's drone 0 does). Restarted (the boot record says so), or behind the
 * run, it rejoins: "joining" heartbeats until a peer sends every copy of
 * theta with the learning state (COV_THETA), staged in static memory.
 * Instructions are counted by SysTick under QEMU's
 * -icount shift=6 (cov/port.h); the stack is painted at reset. */
#include <stdint.h>
#include <string.h>

#include "cov/delta.h"
#include "cov/dronecore.h"
#include "cov/frame.h"
#include "cov/pilboot.h"
#include "cov/port.h"
#include "uart.h"

#define TICKS_PER_US 25u           /* SysTick: the 25 MHz processor clock */
#define HEARTBEAT_US 100000u
#define MAX_SAMPLES 65536

static cov_agent_static agent_store; /* the agent with its workspace */
#define agent (agent_store.a)
static cov_dronecore core;
static uint8_t rx_mem[COV_FRAME_ENCODED_MAX];
static uint8_t tx_mem[COV_FRAME_ENCODED_MAX];
static uint8_t theta_mem[COV_FRAME_PAYLOAD_MAX];
#define PART_MAX COV_THETA_PART /* values per COV_THETA part, as the host's (cov/dronecore.h) */
#define PARTS_MAX ((COV_THETA_MAX + PART_MAX - 1) / PART_MAX)
static cov_real stage[COV_MAX_DRONES * COV_THETA_MAX];
static uint8_t got[COV_MAX_DRONES * PARTS_MAX];
static uint32_t decide_v[MAX_SAMPLES], step_v[MAX_SAMPLES], lp_v[MAX_SAMPLES];
static cov_frame_rx rx;
/* the link's delta frames (cov/delta.h): the bases of what is sent (actions,
 * digests) and of what arrives (states) */
static cov_delta link_tx, link_rx;
static uint8_t tx_seq;
static int64_t ignored, resent;
/* authenticated messages (cov/auth.h), when the boot record brings the key:
 * what the firmware sends on an LCM channel is signed here, what it
 * receives is checked here (the bridge forwards the trailers) */
static cov_auth auth;
static int authed;
static int64_t rejected;
static uint8_t signed_mem[COV_FRAME_PAYLOAD_MAX];
static uint8_t ready_msg[200];
static int ready_len;

static void send_frame(int channel, const uint8_t *data, int len)
{
    const uint8_t *p;
    int ch;
    uint8_t trailer[COV_AUTH_TRAILER];
    const int lcm = authed && channel >= 1 && channel <= COV_CH_LCM_LAST;
    /* stamps: one more than the last, from the bridge's clock at boot */
    if (lcm && cov_auth_sign_apart(&auth, cov_channel_name(channel), data, len, trailer, 0))
        return;
    int m = cov_delta_pack(&link_tx, channel, data, len, &p, &ch);
    if (lcm) { /* the trailer after the message (or its delta) */
        if (m + COV_AUTH_TRAILER > (int)sizeof signed_mem)
            return;
        memcpy(signed_mem, p, (size_t)m);
        memcpy(signed_mem + m, trailer, COV_AUTH_TRAILER);
        p = signed_mem;
        m += COV_AUTH_TRAILER;
    }
    int n = cov_frame_encode(tx_seq, (uint8_t)ch, p, m, tx_mem, (int)sizeof tx_mem);
    if (n > 0) {
        tx_seq++;
        cov_uart_write(tx_mem, n);
    }
}

static void send_msg(void *ctx, int channel, const uint8_t *data, int len)
{
    (void)ctx;
    send_frame(channel, data, len);
}

static void send_log(const char *text)
{
    int n = 0;
    while (text[n] && n < 200)
        n++;
    send_frame(COV_CH_LOG, (const uint8_t *)text, n);
}

static int join(void *ctx)
{
    (void)ctx;
    int parts = (cov_agent_theta_len(&agent) + PART_MAX - 1) / PART_MAX;
    cov_dronecore_join(&core, got, parts);
    send_log(core.err_episode >= 0 ? "behind the run: joining again" : "joining the run");
    return 0;
}

static uint64_t counter(void *ctx)
{
    (void)ctx;
    return cov_ticks_now();
}

static int64_t now_us(void)
{
    return (int64_t)(cov_ticks_now() / TICKS_PER_US);
}

static void heartbeat(const char *status, int64_t t0)
{
    cov_msg_heartbeat m;
    memset(&m, 0, sizeof m);
    m.h.utime = now_us() - t0;
    m.h.episode = core.phase == COV_DC_JOIN ? 0 : core.ep;
    m.h.step = core.phase == COV_DC_RUN ? core.t : 0;
    m.h.sender = core.id;
    static int64_t seq;
    m.h.seq = seq++;
    m.h.run = core.run;
    int k = 0;
    for (; status[k] && k < COV_MSG_STATUS_MAX - 1; k++)
        m.status[k] = status[k];
    m.status[k] = '\0';
    m.ignored = ignored;
    m.resent = resent;
    m.rejected = rejected;
    uint8_t buf[160];
    int len = cov_msg_heartbeat_encode(buf, (int)sizeof buf, &m);
    if (len > 0)
        send_frame(COV_CH_HEARTBEAT, buf, len);
}

/* ---- figures ---- */
static void sift(uint32_t *v, int root, int n)
{
    for (;;) {
        int c = 2 * root + 1;
        if (c >= n)
            return;
        if (c + 1 < n && v[c + 1] > v[c])
            c++;
        if (v[root] >= v[c])
            return;
        uint32_t t = v[root];
        v[root] = v[c];
        v[c] = t;
        root = c;
    }
}

/* The median (lower middle) of n samples, sorting them in place (heapsort). */
static uint32_t median(uint32_t *v, int n)
{
    if (n <= 0)
        return 0u;
    for (int k = n / 2 - 1; k >= 0; k--)
        sift(v, k, n);
    for (int end = n - 1; end > 0; end--) {
        uint32_t t = v[0];
        v[0] = v[end];
        v[end] = t;
        sift(v, 0, end);
    }
    return v[(n - 1) / 2];
}

typedef struct series {
    uint32_t *v;
    int n;        /* stored (at most MAX_SAMPLES) */
    uint64_t count, sum, max;
} series;

static void add(series *s, uint64_t insn)
{
    uint32_t x = insn > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)insn;
    if (s->n < MAX_SAMPLES)
        s->v[s->n++] = x;
    s->count++;
    s->sum += insn;
    if (insn > s->max)
        s->max = insn;
}

/* The figures, sent until the bridge acknowledges them (an empty
 * COV_CH_STATS frame), every 50 ms, for at most 2 s. */
static void send_stats(series *dec, series *lp, series *step)
{
    uint64_t st[COV_PS_COUNT];
    memset(st, 0, sizeof st);
    st[COV_PS_DECISIONS] = dec->count;
    st[COV_PS_DECIDE_MEDIAN] = median(dec->v, dec->n);
    st[COV_PS_DECIDE_MAX] = dec->max;
    st[COV_PS_DECIDE_MEAN] = dec->count ? (dec->sum + dec->count / 2u) / dec->count : 0u;
    st[COV_PS_LP_DECISIONS] = lp->count;
    st[COV_PS_LP_MEDIAN] = median(lp->v, lp->n);
    st[COV_PS_LP_MAX] = lp->max;
    st[COV_PS_STEPS] = step->count;
    st[COV_PS_STEP_MEDIAN] = median(step->v, step->n);
    st[COV_PS_STEP_MAX] = step->max;
    st[COV_PS_STACK_USED] = cov_stack_used();
    st[COV_PS_STACK_SIZE] = cov_stack_size();
    st[COV_PS_AGENT_BYTES] = sizeof agent_store;
    st[COV_PS_RX_FRAMES] = rx.st.frames;
    st[COV_PS_RX_CRC] = rx.st.crc_errors;
    st[COV_PS_RX_COBS] = rx.st.cobs_errors;
    st[COV_PS_RX_SHORT] = rx.st.short_frames;
    st[COV_PS_RX_OVERRUN] = rx.st.overruns + cov_uart_overruns();
    st[COV_PS_RX_LOST] = rx.st.lost;
    st[COV_PS_IGNORED] = (uint64_t)ignored;
    st[COV_PS_RESENT] = (uint64_t)resent;
    st[COV_PS_TICKS_PER_MI] = cov_ticks_per_mi();
    st[COV_PS_RX_DELTAS] = link_rx.st.deltas;
    st[COV_PS_RX_DELTA_DROPPED] = link_rx.st.no_base + link_rx.st.broken;
    st[COV_PS_REJECTED] = (uint64_t)rejected;
    uint8_t buf[8 * COV_PS_COUNT];
    for (int k = 0; k < COV_PS_COUNT; k++)
        for (int b = 0; b < 8; b++)
            buf[8 * k + b] = (uint8_t)(st[k] >> (8 * b));
    const int64_t t0 = now_us();
    int64_t last = t0 - 50000;
    for (;;) {
        int64_t now = now_us();
        if (now - t0 > 2000000)
            return;
        if (now - last >= 50000) {
            send_frame(COV_CH_STATS, buf, (int)sizeof buf);
            last = now;
        }
        int b = cov_uart_getc();
        if (b >= 0 && cov_frame_rx_byte(&rx, (uint8_t)b) && rx.channel == COV_CH_STATS)
            return;
    }
}

/* ---- boot ---- */
static const char *check_boot(const cov_pilboot *B)
{
    const cov_agent_params *p = &B->p;
    if (p->n < 1 || p->n > COV_MAX_DRONES)
        return "the team is larger than this firmware's COV_MAX_DRONES";
    if (p->nx > COV_MAX_X || p->ny > COV_MAX_Y || p->nz > COV_MAX_Z)
        return "the grid is larger than this firmware's COV_MAX_X x COV_MAX_Y x COV_MAX_Z";
    if (p->id < 0 || p->id >= p->n)
        return "the drone id is not in the team";
    if (B->episodes < 1)
        return "no episodes";
    if (B->build != cov_pilboot_build_flags())
        return (B->build ^ cov_pilboot_build_flags()) & COV_PILBOOT_LP_FLOAT
                   ? "the host and this firmware were built with different LPs (COV_LP_FLOAT)"
                   : "the host's theta is double (COV_REAL_DOUBLE): this firmware's is float";
    return NULL;
}

/* why[] += text, then a decimal number when v >= 0 (no stdio here) */
static char why_buf[160];
static int why_put(int at, const char *text, long v)
{
    while (*text && at < (int)sizeof why_buf - 1)
        why_buf[at++] = *text++;
    if (v >= 0) {
        char d[24];
        int k = 0;
        do {
            d[k++] = (char)('0' + v % 10);
            v /= 10;
        } while (v > 0 && k < (int)sizeof d);
        while (k > 0 && at < (int)sizeof why_buf - 1)
            why_buf[at++] = d[--k];
    }
    why_buf[at] = '\0';
    return at;
}

/* Why the agent core refused p: its theta or its workspace beyond this
 * build's maxima (the sizes named), or a parameter out of range. */
static const char *why_refused(const cov_agent_params *p, cov_agent_status st)
{
    const long tl = cov_agent_theta_len_for(p);
    if (tl < 0)
        return "the agent parameters are out of range for this agent core";
    if (tl > COV_THETA_MAX) {
        int at = why_put(0, "theta of this method, team and grid needs ", tl);
        at = why_put(at, " entries a drone; this firmware's COV_THETA_MAX is ", COV_THETA_MAX);
        (void)why_put(at, " (a build with larger maxima: docs/porting.md)", -1);
        return why_buf;
    }
    if (st == COV_AGENT_E_MEMORY) {
        int at = why_put(0, "the agent's workspace needs ", (long)cov_agent_mem_size(p));
        (void)why_put(at, " bytes; this firmware's COV_AGENT_MEM_MAX is ", (long)COV_AGENT_MEM_MAX);
        return why_buf;
    }
    return "the agent parameters are rejected by this agent core";
}

static int boot(void)
{
    for (;;) {
        int b = cov_uart_getc();
        if (b < 0 || !cov_frame_rx_byte(&rx, (uint8_t)b) || rx.channel != COV_CH_BOOT)
            continue;
        cov_pilboot B;
        const char *why = NULL;
        if (cov_pilboot_decode(rx.payload, rx.payload_len, &B))
            why = "not a boot record of this version";
        else
            why = check_boot(&B);
        if (!why) {
            const cov_agent_status st = cov_agent_init_static(&agent_store, &B.p);
            if (st != COV_AGENT_OK)
                why = why_refused(&B.p, st);
        }
        uint8_t *msg = ready_msg;
        msg[0] = why ? COV_PIL_REFUSED : COV_PIL_READY;
        const char *text = why ? why : "covpil-m4: the agent core and the drone protocol on a "
                                       "Cortex-M4F";
        int n = 1;
        while (*text && n < (int)sizeof ready_msg - 1)
            msg[n++] = (uint8_t)*text++;
        msg[n++] = 0;
        ready_len = n;
        send_frame(COV_CH_READY, msg, n);
        if (why)
            return -1;
        authed = B.authed;
        if (authed) {
            cov_auth_init(&auth, B.key, cov_auth_link(B.p.id));
            auth.last_sent = B.stamp_base;
        }
        const cov_dronecore_io io = {NULL, send_msg, NULL, NULL, NULL, join, counter};
        cov_dronecore_init(&core, &agent, B.episodes, 0, B.run, &io, &ignored, &resent);
        core.err_episode = -1;
        if (B.rejoin)
            join(NULL);
        return 0;
    }
}

static const char *why_stopped(void)
{
    switch (core.error) {
    case COV_DC_DIVERGED:
        return "the simulator applied another joint action than this drone computed";
    case COV_DC_TD_NOT_FINITE:
        return "learning diverged: a TD error is not finite";
    case COV_DC_CANNOT_JOIN:
        return "this drone fell behind the run and cannot rejoin";
    default:
        return "stopped";
    }
}

int main(void)
{
    cov_uart_init();
    cov_insn_init();
    cov_frame_rx_init(&rx, rx_mem, (int)sizeof rx_mem);
    cov_delta_init(&link_tx);
    cov_delta_init(&link_rx);
    if (boot())
        return 2;
    series dec = {decide_v, 0, 0, 0, 0}, lp = {lp_v, 0, 0, 0, 0}, step = {step_v, 0, 0, 0, 0};
    const int64_t t0 = now_us();
    int64_t last_hb = t0 - (int64_t)HEARTBEAT_US;
    int done_beats = 0, sent_theta = 0, theta_acked = 0, theta_tries = 0;
    /* the end-of-run snapshot's parts the bridge acknowledged: every one must be */
    uint8_t part_acked[PARTS_MAX] = {0};
    int theta_parts = 0, parts_acked = 0;
    int64_t theta_seq0 = 0, theta_at = 0;
    for (;;) {
        int b = cov_uart_getc();
        if (b >= 0) {
            if (!cov_frame_rx_byte(&rx, (uint8_t)b))
                continue;
            /* the message, rebuilt if it came as a delta; a signed one's
             * trailer after it */
            const uint8_t *msg, *trailer = NULL;
            int ch, plen = rx.payload_len;
            const int lch = rx.channel & ~COV_CH_DELTA;
            if (authed && lch >= 1 && lch <= COV_CH_LCM_LAST) {
                if (plen < COV_AUTH_TRAILER) {
                    rejected++;
                    continue;
                }
                plen -= COV_AUTH_TRAILER;
                trailer = rx.payload + plen;
            }
            const int len = cov_delta_unpack(&link_rx, rx.channel, rx.payload, plen, &msg, &ch);
            if (len < 0)
                continue; /* a delta without its base: as a lost frame */
            /* forged, altered, replayed: ignored, counted */
            if (trailer && cov_auth_accept_apart(&auth, cov_channel_name(ch), msg, len,
                                                 trailer) != COV_AUTH_OK) {
                rejected++;
                continue;
            }
            if (ch == COV_CH_STATE) {
                core.err_episode = -1;
                uint64_t s0 = cov_ticks_now();
                cov_dronecore_state(&core, msg, len);
                uint64_t s1 = cov_ticks_now();
                if (core.decided) {
                    add(&dec, cov_ticks_to_insn(core.last_cost));
                    add(&step, cov_ticks_to_insn(s1 - s0));
                    if (core.last.used_lp)
                        add(&lp, cov_ticks_to_insn(core.last_cost));
                }
                if (core.phase == COV_DC_END && !sent_theta) {
                    sent_theta = 1;
                    /* the end-of-run snapshot of this drone's copy, resent (same
                     * seqs) until the bridge acknowledges every part */
                    theta_seq0 = core.seq_theta;
                    theta_parts = (cov_agent_theta_len(&agent) + PART_MAX - 1) / PART_MAX;
                    memset(part_acked, 0, sizeof part_acked);
                    parts_acked = 0;
                    cov_dronecore_send_theta(&core, core.id, 0, -1, PART_MAX, theta_mem,
                                             (int)sizeof theta_mem);
                    theta_at = now_us();
                    last_hb = theta_at - (int64_t)HEARTBEAT_US;
                }
            } else if (ch == COV_CH_THETA) {
                if (cov_dronecore_theta(&core, msg, len, stage, got, PART_MAX)) {
                    cov_line l;
                    l.len = 0;
                    cov_line_str(&l, "rejoined at episode ");
                    cov_line_i64(&l, core.ep);
                    cov_line_str(&l, " step ");
                    cov_line_i64(&l, core.t);
                    cov_line_str(&l, " with the learning state of drone ");
                    cov_line_i64(&l, core.key_sender);
                    l.buf[l.len] = '\0';
                    send_log(l.buf);
                }
            } else if (ch == COV_CH_ACK && len == 8) {
                int64_t seq = 0;
                for (int k = 0; k < 8; k++)
                    seq = (int64_t)(((uint64_t)seq << 8) | msg[k]);
                int64_t part = seq - theta_seq0;
                if (sent_theta && part >= 0 && part < theta_parts && part < PARTS_MAX &&
                    !part_acked[part]) {
                    part_acked[part] = 1;
                    theta_acked = ++parts_acked == theta_parts;
                }
            } else if (ch == COV_CH_BOOT) {
                send_frame(COV_CH_READY, ready_msg, ready_len); /* our answer was lost */
            } else if (ch == COV_CH_HEARTBEAT) {
                int peer = -1;
                if (cov_dronecore_heartbeat(&core, msg, len, now_us(), &peer) ==
                    COV_DC_HB_SERVE)
                    for (int j = 0; j < core.n; j++)
                        cov_dronecore_send_theta(&core, j, 1, peer, PART_MAX, theta_mem,
                                                 (int)sizeof theta_mem);
            }
            if (core.phase == COV_DC_OVER) {
                send_log(why_stopped());
                send_stats(&dec, &lp, &step);
                return 1;
            }
            continue;
        }
        int64_t now = now_us();
        if (core.phase == COV_DC_END && !theta_acked && now - theta_at >= 100000 &&
            theta_tries < 50) {
            theta_tries++;
            core.seq_theta = theta_seq0;
            cov_dronecore_send_theta(&core, core.id, 0, -1, PART_MAX, theta_mem,
                                     (int)sizeof theta_mem);
            theta_at = now;
        }
        if (core.phase == COV_DC_END) {
            /* "done" every 10 ms, ten of them (and the snapshot acknowledged),
             * then the figures */
            if (now - last_hb >= 10000 && (done_beats < 10 || theta_acked || theta_tries >= 50)) {
                if (done_beats < 10)
                    heartbeat("done", t0);
                last_hb = now;
                if (++done_beats >= 10 && (theta_acked || theta_tries >= 50)) {
                    send_stats(&dec, &lp, &step);
                    return 0;
                }
            }
        } else if (now - last_hb >= (int64_t)HEARTBEAT_US) {
            heartbeat(core.phase == COV_DC_JOIN ? "joining" : "waiting for state", t0);
            last_hb = now;
        }
    }
}
