/* covbridge --id I CONFIG --firmware FW.elf: drone I as firmware on an
 * emulated flight computer (QEMU's mps2-an386, a Cortex-M4F), bridged to
 * the run's LCM network. It starts QEMU with the board's UART0 on a unix
 * socket of its own, boots the firmware with the drone's parameters (read
 * from CONFIG and the overrides, as covagent reads them), then relays: the
 * drone's LCM channels (COV_STATE, the COV_HEARTBEATs the drone acts on,
 * the learning state sent to it on COV_THETA) to the serial line as COBS
 * frames with a CRC-32 (cov/frame.h), states as their difference from the
 * previous one (cov/delta.h), and every frame the firmware sends back to
 * LCM. A corrupted or lost frame is counted and dropped; the protocol
 * recovers from it as from a lost datagram. At the end it prints (and with
 * --report writes) the target's figures: instructions per decision, the
 * stack's high-water mark, the link's bytes and error counts. */
#define _GNU_SOURCE
#include <errno.h>
#include <linux/sockios.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cov/cli.h"
#include "cov/crc32.h"
#include "cov/delta.h"
#include "cov/frame.h"
#include "cov/msgs.h"
#include "cov/node.h"
#include "cov/pilboot.h"

enum { OPT_ID = 1, OPT_FIRMWARE, OPT_QEMU, OPT_REPORT, OPT_CORRUPT, OPT_CORRUPT_SEED,
       OPT_BOOT_TIMEOUT };

static const cov_cli_opt opts[] = {
    {"id", COV_CLI_VALUE, OPT_ID, "I", "this drone's id, 1 .. drones - 1 (required)"},
    {"firmware", COV_CLI_VALUE, OPT_FIRMWARE, "ELF", "the drone firmware (covpil-m4.elf, required)"},
    {"qemu", COV_CLI_VALUE, OPT_QEMU, "PROG", "the emulator (default qemu-system-arm)"},
    {"report", COV_CLI_VALUE, OPT_REPORT, "FILE", "write the target's figures there at the end"},
    {"serial-corrupt", COV_CLI_VALUE, OPT_CORRUPT, "P",
     "test only: flip one bit in a fraction P of the frames,\nboth directions"},
    {"serial-seed", COV_CLI_VALUE, OPT_CORRUPT_SEED, "S", "the seed of --serial-corrupt (default 1)"},
    {"boot-timeout", COV_CLI_VALUE, OPT_BOOT_TIMEOUT, "S",
     "seconds for the firmware to connect and boot (default 20)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covbridge",
    .synopsis = "covbridge --id I CONFIG --firmware ELF [overrides] [--qemu PROG]\n"
                "          [--report FILE] [--lcm-url URL] [node options]",
    .about = "Runs drone I of a multi-process run (see covrun --pil) as firmware under\n"
             "QEMU (mps2-an386), its UART0 bridged to LCM with COBS frames and a CRC-32.\n"
             "Drone 0 (which evaluates and writes the checkpoints) stays on the host.\n",
    .opts = opts,
    .shared = cov_node_cli_opts,
    .shared_title = "node options",
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 the run or the firmware failed, 2 bad input, 130\n"
              "interrupted.\n",
};


/* Bytes waiting for the serial line. The line is slower than LCM: the
 * bridge never blocks on it (a blocked bridge stops reading the firmware,
 * whose UART then stops, and both wait for ever); it queues at most
 * QUEUE_STATES bytes of states and heartbeats and drops the newer ones
 * beyond that, as a link that is busy loses them (the simulator resends a
 * state until it is answered). A resent state goes on the line only once
 * the line has taken every byte before it (the socket's queue is empty):
 * the firmware reads the first copy first, and a copy queued behind it
 * would only make it answer twice (under load the resends came faster than
 * the line took them, and filled it). */
#define QUEUE_CAP (4 * COV_FRAME_ENCODED_MAX)
#define QUEUE_STATES 2048
/* a peer's heartbeat with nothing new passes at most this often (its
 * liveness: the firmware's rule for who serves a rejoining drone) */
#define PEER_HB_US 250000
/* the learning-state parts on the line at a time (a few copies' worth) */
#define THETA_ON_LINE 64

/* bytes and frames on the line, per kind (to the target, or from it) */
enum { K_STATE, K_HEARTBEAT, K_THETA, K_ANSWER, K_OTHER, K_COUNT };
static const char *const kind_name[K_COUNT] = {"states", "heartbeats", "theta", "answers",
                                               "link"};
typedef struct traffic {
    uint64_t bytes[K_COUNT], frames[K_COUNT], deltas[K_COUNT];
} traffic;

static int kind_of(int channel)
{
    switch (channel) {
    case COV_CH_STATE:
        return K_STATE;
    case COV_CH_HEARTBEAT:
        return K_HEARTBEAT;
    case COV_CH_THETA:
        return K_THETA;
    case COV_CH_ACTION:
    case COV_CH_DIGEST:
        return K_ANSWER;
    default:
        return K_OTHER;
    }
}

static uint64_t total(const uint64_t *v)
{
    uint64_t t = 0;
    for (int k = 0; k < K_COUNT; k++)
        t += v[k];
    return t;
}

typedef struct bridge {
    cov_node node;
    int fd;                  /* the UART's socket (non-blocking) */
    uint8_t *q;              /* QUEUE_CAP */
    int qhead, qlen;
    uint64_t busy_drops;
    uint64_t hb_thinned;     /* the firmware's heartbeats not passed on */
    uint64_t hb_not_relayed; /* heartbeats the firmware would not act on */
    uint64_t repeats_sent, repeats_held; /* resent states: on the line, or held back */
    int have_state;
    int32_t state_ep, state_t; /* the last state on the line */
    int64_t peer_hb_us[COV_MAX_DRONES]; /* the last heartbeat relayed per peer */
    char peer_status[COV_MAX_DRONES][COV_MSG_STATUS_MAX];
    cov_delta dtx, drx;      /* delta frames: to the target, from it */
    uint32_t theta_on_line[THETA_ON_LINE]; /* the COV_THETA parts on the line (their keys) */
    int theta_on_line_n;
    uint64_t theta_held;     /* copies of them held back */
    traffic out, in;
    uint64_t in_bad_bytes;   /* from the target, in frames that were dropped */
    int in_frame_bytes;      /* ... since the last zero */
    uint8_t seq;             /* frames to the target */
    uint64_t to_target, from_target, corrupted;
    cov_rng corrupt_rng;
    double corrupt;
    int in_at, in_hit;       /* from the target: position in the frame, byte to corrupt (-1) */
    uint8_t *tx;             /* COV_FRAME_ENCODED_MAX */
    int failed;              /* the socket broke */
} bridge;

/* Writes what the socket takes from the queue now. */
static void flush_queue(bridge *B)
{
    while (B->qlen > 0) {
        int chunk = B->qhead + B->qlen <= QUEUE_CAP ? B->qlen : QUEUE_CAP - B->qhead;
        ssize_t w = write(B->fd, B->q + B->qhead, (size_t)chunk);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return;
        if (w <= 0) {
            B->failed = 1;
            return;
        }
        B->qhead = (B->qhead + (int)w) % QUEUE_CAP;
        B->qlen -= (int)w;
    }
    B->qhead = 0;
}

/* test only: one bit of a fraction of the frames flipped */
static void maybe_corrupt(bridge *B, uint8_t *buf, int len)
{
    if (B->corrupt <= 0.0 || len <= 0 || cov_rng_uniform(&B->corrupt_rng) >= B->corrupt)
        return;
    uint32_t at = cov_rng_next(&B->corrupt_rng) % (uint32_t)len;
    buf[at] ^= (uint8_t)(1u << (cov_rng_next(&B->corrupt_rng) % 8u));
    B->corrupted++;
}

/* test only, from the target: the bytes arrive in pieces of any size, so
 * the choice is made per frame: at each frame's first byte, whether one of
 * its first 24 bytes gets a flipped bit (an answer's delta frame is about
 * 43 bytes, the shortest frame 9). */
static void maybe_corrupt_in(bridge *B, uint8_t *b)
{
    if (B->corrupt <= 0.0)
        return;
    if (*b == 0) {
        B->in_at = 0;
        B->in_hit = cov_rng_uniform(&B->corrupt_rng) < B->corrupt
                        ? (int)(cov_rng_next(&B->corrupt_rng) % 24u) : -1;
        return;
    }
    if (B->in_at++ == B->in_hit) {
        uint8_t f = (uint8_t)(*b ^ (1u << (cov_rng_next(&B->corrupt_rng) % 8u)));
        *b = f;
        B->corrupted++;
    }
}

/* 1 while the line has bytes to take: in the queue, or in the socket
 * (written, not yet read by QEMU's UART) */
static int line_busy(const bridge *B)
{
    int unread = 0;
    return B->qlen > 0 || (ioctl(B->fd, SIOCOUTQ, &unread) == 0 && unread > 0);
}

static int32_t be32(const uint8_t *b)
{
    return (int32_t)(((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) |
                     b[3]);
}

/* A message to the firmware; an LCM message signed by its sender comes
 * with its trailer (cov/auth.h), which the frame carries after the
 * message's bytes or delta: the firmware checks it itself. */
static void to_target_signed(bridge *B, int channel, const void *data, int len,
                             const uint8_t *trailer)
{
    if (channel == COV_CH_STATE && len >= 44) {
        /* a resend (the same episode and step as the last state on the
         * line): only on an idle line, and whole */
        const uint8_t *b = data;
        int32_t ep = be32(b + 16), t = be32(b + 20);
        if (B->have_state && ep == B->state_ep && t == B->state_t) {
            if (line_busy(B)) {
                B->repeats_held++;
                return;
            }
            B->repeats_sent++;
            cov_delta_forget(&B->dtx, COV_CH_STATE);
        }
        B->have_state = 1;
        B->state_ep = ep;
        B->state_t = t;
    }
    /* room for the frame whole (a delta is shorter), before its base is kept */
    const int tlen = trailer ? COV_AUTH_TRAILER : 0;
    const int most = len + tlen + 6 + (len + tlen + 6) / 254 + 3;
    if ((channel == COV_CH_STATE || channel == COV_CH_HEARTBEAT) && B->qlen + most > QUEUE_STATES) {
        B->busy_drops++;
        return;
    }
    if (B->qlen + most > QUEUE_CAP) {
        B->busy_drops++;
        return;
    }
    const uint8_t *p;
    int ch;
    int m = cov_delta_pack(&B->dtx, channel, data, len, &p, &ch);
    if (trailer) {
        static uint8_t body[COV_FRAME_PAYLOAD_MAX];
        if (m + COV_AUTH_TRAILER > (int)sizeof body)
            return;
        memcpy(body, p, (size_t)m);
        memcpy(body + m, trailer, COV_AUTH_TRAILER);
        p = body;
        m += COV_AUTH_TRAILER;
    }
    int n = cov_frame_encode(B->seq++, (uint8_t)ch, p, m, B->tx, COV_FRAME_ENCODED_MAX);
    if (n < 0)
        return;
    const int kind = kind_of(channel);
    B->out.bytes[kind] += (uint64_t)n;
    B->out.frames[kind]++;
    if (ch & COV_CH_DELTA)
        B->out.deltas[kind]++;
    maybe_corrupt(B, B->tx, n);
    for (int k = 0; k < n; k++)
        B->q[(B->qhead + B->qlen + k) % QUEUE_CAP] = B->tx[k];
    B->qlen += n;
    B->to_target++;
    flush_queue(B);
}

static void to_target(bridge *B, int channel, const void *data, int len)
{
    to_target_signed(B, channel, data, len, NULL);
}

static void on_lcm(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    bridge *B = user;
    if (cov_node_drop(&B->node)) /* test only: --drop */
        return;
    int id = cov_channel_id(channel);
    if (id == COV_CH_NONE || rb->data_size > COV_FRAME_PAYLOAD_MAX)
        return;
    if (id == COV_CH_THETA) {
        /* only the learning state sent to this drone (purpose 1, for_drone
         * = id), which it needs to rejoin: not the others' snapshots */
        const uint8_t *b = rb->data;
        if (rb->data_size < 49 || b[44] != 1 || be32(b + 45) != B->node.sender)
            return;
        /* A peer sends it again for every "joining" heartbeat (every
         * 100 ms): 21 KB for 2 drones, which the line takes in 1-2 s. A
         * part already on the line goes again only once the line has
         * taken everything (it may have been lost); else the copies queue
         * up behind it and the firmware, rejoined by the first, reads the
         * others for seconds. A part is known by all it holds but its
         * seq and utime (which each sending draws anew) and its seal. */
        if (!line_busy(B))
            B->theta_on_line_n = 0;
        uint32_t key = cov_crc32(0, b + 16, 12); /* episode, step, sender */
        key = cov_crc32(key, b + 44, rb->data_size - 48);
        for (int k = 0; k < B->theta_on_line_n; k++) {
            if (B->theta_on_line[k] == key) {
                B->theta_held++;
                return;
            }
        }
        if (B->theta_on_line_n < THETA_ON_LINE)
            B->theta_on_line[B->theta_on_line_n++] = key;
    }
    if (id == COV_CH_HEARTBEAT) {
        /* only what the drone acts on (cov_dronecore_heartbeat): a
         * recovering simulator; a peer that joins, or whose status
         * changed; a peer's liveness, at most every PEER_HB_US. The others
         * (the simulator's "waiting for drones", 10 a second; its own)
         * would only take the line's time. */
        cov_msg_heartbeat hb;
        int j = -2, pass = 0;
        if (cov_msg_heartbeat_decode(rb->data, (int)rb->data_size, &hb) == 0 &&
            hb.h.run == B->node.run)
            j = hb.h.sender;
        if (j == -1) {
            pass = !strcmp(hb.status, "recovering");
        } else if (j >= 0 && j < COV_MAX_DRONES && j != B->node.sender) {
            int64_t now = cov_now_us();
            pass = !strcmp(hb.status, "joining") || strcmp(hb.status, B->peer_status[j]) ||
                   B->peer_hb_us[j] < 0 || now - B->peer_hb_us[j] >= PEER_HB_US;
            if (pass) {
                B->peer_hb_us[j] = now;
                snprintf(B->peer_status[j], sizeof B->peer_status[j], "%s", hb.status);
            }
        }
        if (!pass) {
            B->hb_not_relayed++;
            return;
        }
    }
    /* authenticated by the node (cov_node_subscribe): its trailer follows */
    to_target_signed(B, id, rb->data, (int)rb->data_size,
                     B->node.authed ? (const uint8_t *)rb->data + rb->data_size : NULL);
}

static uint64_t get_u64(const uint8_t *b)
{
    uint64_t v = 0;
    for (int k = 7; k >= 0; k--)
        v = (v << 8) | b[k];
    return v;
}

static void print_traffic(FILE *f, const char *what, const traffic *t, uint64_t steps)
{
    uint64_t all = total(t->bytes);
    fprintf(f, "%s: %llu bytes, %.1f per env step (", what, (unsigned long long)all,
            steps ? (double)all / (double)steps : 0.0);
    int first = 1;
    for (int k = 0; k < K_COUNT; k++) {
        if (!t->frames[k])
            continue;
        fprintf(f, "%s%s %llu in %llu frames", first ? "" : "; ", kind_name[k],
                (unsigned long long)t->bytes[k], (unsigned long long)t->frames[k]);
        if (t->deltas[k])
            fprintf(f, ", %llu deltas", (unsigned long long)t->deltas[k]);
        first = 0;
    }
    fprintf(f, ")\n");
}

static void report(FILE *f, const uint64_t *s, int id, const cov_frame_stats *rx,
                   const bridge *B)
{
    fprintf(f, "target: mps2-an386 (Cortex-M4F, QEMU -icount shift=6), drone %d\n", id);
    fprintf(f, "target_decisions: %llu\n", (unsigned long long)s[COV_PS_DECISIONS]);
    fprintf(f, "target_insn_per_decision_median: %llu\n",
            (unsigned long long)s[COV_PS_DECIDE_MEDIAN]);
    fprintf(f, "target_insn_per_decision_max: %llu\n", (unsigned long long)s[COV_PS_DECIDE_MAX]);
    fprintf(f, "target_insn_per_decision_mean: %llu\n",
            (unsigned long long)s[COV_PS_DECIDE_MEAN]);
    fprintf(f, "target_lp_decisions: %llu\n", (unsigned long long)s[COV_PS_LP_DECISIONS]);
    if (s[COV_PS_LP_DECISIONS]) {
        fprintf(f, "target_insn_per_lp_decision_median: %llu\n",
                (unsigned long long)s[COV_PS_LP_MEDIAN]);
        fprintf(f, "target_insn_per_lp_decision_max: %llu\n",
                (unsigned long long)s[COV_PS_LP_MAX]);
    }
    fprintf(f, "target_insn_per_step_median: %llu\n", (unsigned long long)s[COV_PS_STEP_MEDIAN]);
    fprintf(f, "target_insn_per_step_max: %llu\n", (unsigned long long)s[COV_PS_STEP_MAX]);
    fprintf(f, "target_stack_high_water: %llu\n", (unsigned long long)s[COV_PS_STACK_USED]);
    fprintf(f, "target_stack_size: %llu\n", (unsigned long long)s[COV_PS_STACK_SIZE]);
    fprintf(f, "target_agent_bytes: %llu\n", (unsigned long long)s[COV_PS_AGENT_BYTES]);
    fprintf(f, "serial_frames_to_target: %llu (target received %llu good; %llu crc, %llu cobs, "
            "%llu short, %llu overrun, %llu lost by sequence)\n",
            (unsigned long long)B->to_target, (unsigned long long)s[COV_PS_RX_FRAMES],
            (unsigned long long)s[COV_PS_RX_CRC], (unsigned long long)s[COV_PS_RX_COBS],
            (unsigned long long)s[COV_PS_RX_SHORT], (unsigned long long)s[COV_PS_RX_OVERRUN],
            (unsigned long long)s[COV_PS_RX_LOST]);
    fprintf(f, "serial_frames_from_target: %llu good; %llu crc, %llu cobs, %llu short, %llu "
            "overrun, %llu lost by sequence\n", (unsigned long long)rx->frames,
            (unsigned long long)rx->crc_errors, (unsigned long long)rx->cobs_errors,
            (unsigned long long)rx->short_frames, (unsigned long long)rx->overruns,
            (unsigned long long)rx->lost);
    fprintf(f, "serial_frames_corrupted_on_purpose: %llu\n", (unsigned long long)B->corrupted);
    fprintf(f, "serial_frames_dropped_line_busy: %llu\n", (unsigned long long)B->busy_drops);
    print_traffic(f, "serial_bytes_to_target", &B->out, s[COV_PS_DECISIONS]);
    print_traffic(f, "serial_bytes_from_target", &B->in, s[COV_PS_DECISIONS]);
    fprintf(f, "serial_bytes_from_target_dropped: %llu\n", (unsigned long long)B->in_bad_bytes);
    fprintf(f, "serial_deltas_rebuilt: %llu by the target, %llu by the bridge; dropped without "
            "their base or broken: %llu by the target, %llu by the bridge\n",
            (unsigned long long)s[COV_PS_RX_DELTAS], (unsigned long long)B->drx.st.deltas,
            (unsigned long long)s[COV_PS_RX_DELTA_DROPPED],
            (unsigned long long)(B->drx.st.no_base + B->drx.st.broken));
    fprintf(f, "serial_state_resends: %llu on the line, %llu held back (the line still had a "
            "copy)\n", (unsigned long long)B->repeats_sent, (unsigned long long)B->repeats_held);
    fprintf(f, "serial_theta_parts_held: %llu (a copy was still on the line)\n",
            (unsigned long long)B->theta_held);
    fprintf(f, "target_heartbeats_thinned: %llu\n", (unsigned long long)B->hb_thinned);
    fprintf(f, "heartbeats_not_relayed: %llu\n", (unsigned long long)B->hb_not_relayed);
    fprintf(f, "target_ignored_messages: %llu\n", (unsigned long long)s[COV_PS_IGNORED]);
    fprintf(f, "target_resent_answers: %llu\n", (unsigned long long)s[COV_PS_RESENT]);
    /* no valid MAC or replayed: what the firmware rejected on the line, and
     * what the bridge rejected on LCM (and never put on the line) */
    fprintf(f, "target_rejected_messages: %llu\n", (unsigned long long)s[COV_PS_REJECTED]);
    fprintf(f, "bridge_rejected_messages: %lld\n", (long long)B->node.rejected);
}

/* QEMU's CPUs (in its child, before the exec). covrun pins the run's
 * processes to one CPU (--cpu), for LCM's sake, and the bridge's child
 * would inherit it: the emulator's vCPU thread, which polls the UART and
 * never sleeps, and its I/O thread, which hands the UART every byte, would
 * share that CPU with the simulator, drone 0, the recorder and the bridge.
 * Pinned to one CPU, the emulator goes on the others (2 cores, exp1: 96-112
 * env steps/s on the run's CPU, 265 on the other, 230-263 on both). */
static void qemu_cpus(void)
{
    cpu_set_t mine, others;
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (ncpu < 2 || sched_getaffinity(0, sizeof mine, &mine) || CPU_COUNT(&mine) != 1)
        return;
    CPU_ZERO(&others);
    for (int c = 0; c < ncpu && c < CPU_SETSIZE; c++)
        if (!CPU_ISSET(c, &mine))
            CPU_SET(c, &others);
    sched_setaffinity(0, sizeof others, &others); /* none allowed: it stays */
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    cov_node_opts o;
    cov_node_default_opts(&o);
    const char *path = NULL, *fw = NULL, *qemu = "qemu-system-arm", *report_path = NULL;
    char *v;
    long id = -1;
    double corrupt = 0.0, boot_s = 20.0;
    unsigned long long corrupt_seed = 1;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int k; (k = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        char *end;
        switch (k) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_ID:
            if (cov_cli_int(&cli, "--id", v, 0, 100000000, "a non-negative integer", &id))
                return 2;
            break;
        case OPT_FIRMWARE:
            fw = v;
            break;
        case OPT_QEMU:
            qemu = v;
            break;
        case OPT_REPORT:
            report_path = v;
            break;
        case OPT_CORRUPT:
            corrupt = strtod(v, &end);
            if (*v == '\0' || *end != '\0' || !(corrupt >= 0.0 && corrupt < 1.0))
                return cov_cli_error(&cli, "--serial-corrupt: '%s' is not a fraction in [0, 1)", v);
            break;
        case OPT_CORRUPT_SEED:
            if (cov_parse_u64(v, (uint64_t *)&corrupt_seed))
                return cov_cli_error(&cli, "--serial-seed: '%s' is not a non-negative integer", v);
            break;
        case OPT_BOOT_TIMEOUT:
            boot_s = strtod(v, &end);
            if (*v == '\0' || *end != '\0' || !(boot_s > 0.0 && boot_s <= 3600.0))
                return cov_cli_error(&cli, "--boot-timeout: '%s' is not a time in (0, 3600] s", v);
            break;
        default:
            if (cov_node_take_opt(&o, k, v, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            break;
        }
    }
    if (!path || id < 0 || !fw)
        return cov_cli_usage_error(&cli, "%s", !path ? "missing CONFIG"
                                               : id < 0 ? "missing --id I" : "missing --firmware ELF");
    if (o.resume)
        return cov_cli_error(&cli, "the firmware cannot resume (--resume): its theta lives in "
                             "RAM and it reads no checkpoint");
    int st;
    if (report_path && (st = cov_cli_out_file(&cli, "--report", report_path)))
        return st;
    if (access(fw, R_OK) != 0) {
        fprintf(stderr, "covbridge: --firmware %s: %s\n", fw, strerror(errno));
        return 2;
    }
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covbridge: %s\n", e.msg);
        return 2;
    }
    if (cov_config_team_changes(&c)) {
        fprintf(stderr, "covbridge: %s: [change] drones: the firmware keeps one team (%d -> %d "
                "drones runs on the host's drone processes, covagent)\n", c.path,
                c.phase[0].drones, c.phase[1].drones);
        return 2;
    }
    if (id >= c.drones || id == 0) {
        fprintf(stderr, "covbridge: --id %ld: %s\n", id,
                id == 0 ? "drone 0 evaluates and writes the checkpoints: it runs on the host "
                          "(covagent)"
                        : "not a drone of this configuration");
        return 2;
    }
    o.id = (int)id;
    char name[32];
    snprintf(name, sizeof name, "covbridge %ld", id);

    /* the UART's socket, in a folder of our own */
    char dir[] = "/tmp/covbridge-XXXXXX";
    if (!mkdtemp(dir)) {
        fprintf(stderr, "%s: cannot create a folder for the UART socket: %s\n", name,
                strerror(errno));
        return 1;
    }
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    snprintf(sa.sun_path, sizeof sa.sun_path, "%s/uart0", dir);
    int ls = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (ls < 0 || bind(ls, (struct sockaddr *)&sa, sizeof sa) || listen(ls, 1)) {
        fprintf(stderr, "%s: %s: %s\n", name, sa.sun_path, strerror(errno));
        rmdir(dir);
        return 1;
    }
    cov_node_install_signals();
    signal(SIGPIPE, SIG_IGN);

    char chardev[sizeof sa.sun_path + 64];
    snprintf(chardev, sizeof chardev, "socket,id=uart0,path=%s", sa.sun_path);
    char *qemu_w = strdup(qemu), *fw_w = strdup(fw);
    char *qargv[] = {qemu_w, "-M", "mps2-an386", "-nographic", "-monitor", "none",
                     "-semihosting-config", "enable=on,target=native", "-icount", "shift=6",
                     "-chardev", chardev, "-serial", "chardev:uart0", "-kernel", fw_w, NULL};
    pid_t parent = getpid();
    pid_t qpid = fork();
    if (qpid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent)
            _exit(1);
        qemu_cpus();
        dup2(2, 1); /* the firmware's semihosting output (faults) goes to stderr */
        execvp(qargv[0], qargv);
        fprintf(stderr, "%s: cannot start %s: %s\n", name, qemu, strerror(errno));
        _exit(127);
    }
    int rc = 1, qstatus = 0, qdone = 0;
    int uart_closed = 0; /* the firmware's end of the UART closed: QEMU ended */
    bridge B;
    memset(&B, 0, sizeof B);
    B.fd = -1;
    B.corrupt = corrupt;
    B.in_hit = -1;
    cov_delta_init(&B.dtx);
    cov_delta_init(&B.drx);
    for (int j = 0; j < COV_MAX_DRONES; j++)
        B.peer_hb_us[j] = -1;
    cov_rng_seed(&B.corrupt_rng, corrupt_seed, COV_STREAM_SERIAL + (uint64_t)id);
    B.tx = malloc(COV_FRAME_ENCODED_MAX);
    B.q = malloc(QUEUE_CAP);
    uint8_t *rxm = malloc(COV_FRAME_ENCODED_MAX);
    cov_frame_rx rx;
    lcm_t *lcm = NULL, *state_bus = NULL, *action_bus = NULL;
    uint64_t stats[COV_PS_COUNT];
    int have_stats = 0, ready = 0;
    static uint8_t leftover[4096]; /* bytes read after READY in its read */
    size_t left = 0;
    free(qemu_w);
    free(fw_w);
    if (qpid < 0 || !B.tx || !B.q || !rxm) {
        fprintf(stderr, "%s: cannot start the emulator: %s\n", name, strerror(errno));
        goto out;
    }
    cov_frame_rx_init(&rx, rxm, COV_FRAME_ENCODED_MAX);
    int64_t t0 = cov_now_us();
    {   /* QEMU connects to the socket */
        struct pollfd p = {ls, POLLIN, 0};
        while (!cov_node_stop) {
            int r = poll(&p, 1, 50);
            if (r > 0) {
                B.fd = accept4(ls, NULL, NULL, SOCK_CLOEXEC | SOCK_NONBLOCK);
                break;
            }
            if (waitpid(qpid, &qstatus, WNOHANG) == qpid) {
                qdone = 1;
                fprintf(stderr, "%s: %s ended before it connected the UART\n", name, qemu);
                goto out;
            }
            if ((double)(cov_now_us() - t0) * 1e-6 > boot_s) {
                fprintf(stderr, "%s: %s did not connect the UART within %.0f s\n", name, qemu,
                        boot_s);
                goto out;
            }
        }
        if (B.fd < 0)
            goto out;
        /* connected: the socket's name is needed no more (nothing is left
         * behind even if this process is killed) */
        unlink(sa.sun_path);
        rmdir(dir);
    }
    /* boot: the record until the firmware answers */
    cov_pilboot boot;
    memset(&boot, 0, sizeof boot);
    cov_agent_params_from(&c, (int)id, &boot.p);
    boot.episodes = c.episodes;
    boot.run = o.run_id;
    boot.build = cov_pilboot_build_flags();
    boot.rejoin = o.rejoin; /* restarted: it asks a peer for the learning state */
    /* the run's key: the firmware signs and checks its messages itself, its
     * stamps above the wall clock now (a restarted firmware's above its
     * earlier ones) */
    boot.authed = o.has_key;
    memcpy(boot.key, o.key, sizeof boot.key);
    {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        boot.stamp_base = (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
    }
    uint8_t brec[COV_PILBOOT_SIZE];
    cov_pilboot_encode(&boot, brec);
    int64_t last_boot = 0;
    while (!ready && !cov_node_stop && !B.failed) {
        int64_t now = cov_now_us();
        if (now - last_boot > 200000) {
            to_target(&B, COV_CH_BOOT, brec, (int)sizeof brec);
            last_boot = now;
        }
        if ((double)(now - t0) * 1e-6 > boot_s) {
            fprintf(stderr, "%s: the firmware did not answer its boot record within %.0f s\n",
                    name, boot_s);
            goto out;
        }
        struct pollfd p = {B.fd, (short)(POLLIN | (B.qlen ? POLLOUT : 0)), 0};
        if (poll(&p, 1, 20) <= 0)
            continue;
        if (p.revents & POLLOUT)
            flush_queue(&B);
        if (!(p.revents & (POLLIN | POLLHUP | POLLERR)))
            continue;
        uint8_t buf[4096];
        ssize_t n = read(B.fd, buf, sizeof buf);
        if (n < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        if (n <= 0) {
            fprintf(stderr, "%s: the firmware closed the UART while booting\n", name);
            uart_closed = 1;
            goto out;
        }
        for (ssize_t k = 0; k < n; k++) {
            if (!cov_frame_rx_byte(&rx, buf[k]) || rx.channel != COV_CH_READY ||
                rx.payload_len < 2)
                continue;
            const char *text = (const char *)rx.payload + 1;
            if (rx.payload[0] != COV_PIL_READY) {
                fprintf(stderr, "%s: the firmware refused drone %ld of %s: %.*s\n", name, id,
                        c.path, rx.payload_len - 2, text);
                rc = 2;
                goto out;
            }
            if (!o.quiet)
                fprintf(stderr, "%s: booted: %.*s\n", name, rx.payload_len - 2, text);
            ready = 1;
            /* what followed READY in the same read is the run's first bytes */
            left = (size_t)(n - k - 1);
            memcpy(leftover, buf + k + 1, left);
            break;
        }
    }
    if (!ready)
        goto out;
    /* the run's buses, as covagent opens them (cov_lcm_open_buses) */
    if (cov_lcm_open_buses(&o, &lcm, &state_bus, &action_bus, &e)) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        lcm = NULL;
        goto out;
    }
    o.state_bus = state_bus;
    o.action_bus = action_bus;
    cov_node_init(&B.node, lcm, &o, name, (int)id, cov_now_us());
    if (cov_node_subscribe(&B.node, "COV_STATE", on_lcm, &B) ||
        cov_node_subscribe(&B.node, "COV_HEARTBEAT", on_lcm, &B) ||
        cov_node_subscribe(&B.node, "COV_THETA", on_lcm, &B)) {
        fprintf(stderr, "%s: cannot subscribe to the LCM channels\n", name);
        goto out;
    }
    /* relay until the firmware ends */
    /* the handles of the buses the node listens on (asking a handle for its
     * descriptor makes it receive: only those) */
    lcm_t *hs[3];
    int nh = 0;
    for (int b = 0; b < 3; b++) {
        lcm_t *h = b == COV_BUS_STATE ? B.node.state_bus
                   : b == COV_BUS_ACTION ? B.node.action_bus : B.node.lcm;
        int dup = 0;
        for (int k = 0; k < nh; k++)
            dup |= hs[k] == h;
        if (B.node.listens[b] && !dup)
            hs[nh++] = h;
    }
    int64_t last_hb_us = -1;
    /* the theta parts' seqs published lately (every part of a snapshot) */
#define THETA_SEEN 512
    static int64_t theta_seen[THETA_SEEN];
    int theta_seen_next = 0;
    for (int q = 0; q < THETA_SEEN; q++)
        theta_seen[q] = -1;
    char last_hb_status[COV_MSG_STATUS_MAX] = "";
    while (!cov_node_stop && !B.failed) {
        struct pollfd p[4] = {{B.fd, (short)(POLLIN | (B.qlen ? POLLOUT : 0)), 0}};
        for (int k = 0; k < nh; k++) {
            p[1 + k].fd = lcm_get_fileno(hs[k]);
            p[1 + k].events = POLLIN;
        }
        if (poll(p, (nfds_t)(1 + nh), 100) < 0 && errno != EINTR)
            break;
        for (int k = 0; k < nh; k++)
            if (p[1 + k].revents & POLLIN)
                lcm_handle(hs[k]);
        if (p[0].revents & POLLOUT)
            flush_queue(&B);
        uint8_t buf[4096];
        ssize_t n;
        if (left) { /* the bytes read with READY, first */
            memcpy(buf, leftover, left);
            n = (ssize_t)left;
            left = 0;
        } else {
            if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            n = read(B.fd, buf, sizeof buf);
            if (n < 0 && (errno == EAGAIN || errno == EINTR))
                continue;
            if (n <= 0) {
                uart_closed = 1;
                break; /* the firmware exited */
            }
        }
        for (ssize_t k = 0; k < n; k++) {
            maybe_corrupt_in(&B, &buf[k]);
            const int good = cov_frame_rx_byte(&rx, buf[k]);
            /* a frame's bytes: its body and its two zeros */
            const int fbytes = B.in_frame_bytes + 2;
            if (buf[k] != 0) {
                B.in_frame_bytes++;
                continue;
            }
            B.in_frame_bytes = 0;
            if (!good) {
                if (fbytes > 2)
                    B.in_bad_bytes += (uint64_t)fbytes;
                continue;
            }
            const uint8_t *msg;
            int mch;
            /* a signed LCM message: its trailer after the bytes (or delta) */
            int plen = rx.payload_len;
            const uint8_t *trailer = NULL;
            const int lch = rx.channel & ~COV_CH_DELTA;
            if (B.node.authed && lch >= 1 && lch <= COV_CH_LCM_LAST) {
                if (plen < COV_AUTH_TRAILER) {
                    B.in_bad_bytes += (uint64_t)fbytes;
                    continue;
                }
                plen -= COV_AUTH_TRAILER;
                trailer = rx.payload + plen;
            }
            const int mlen = cov_delta_unpack(&B.drx, rx.channel, rx.payload, plen, &msg, &mch);
            if (mlen < 0) {
                B.in_bad_bytes += (uint64_t)fbytes;
                continue; /* a delta without its base: as a lost frame */
            }
            const int kind = kind_of(mch);
            B.in.bytes[kind] += (uint64_t)fbytes;
            B.in.frames[kind]++;
            if (rx.channel & COV_CH_DELTA)
                B.in.deltas[kind]++;
            B.from_target++;
            const char *ch = cov_channel_name(mch);
            if (mch == COV_CH_THETA && mlen > 36) {
                /* acknowledged; published once (a resend has the same seq) */
                int64_t seq = 0;
                for (int b = 28; b < 36; b++)
                    seq = (int64_t)(((uint64_t)seq << 8) | msg[b]);
                to_target(&B, COV_CH_ACK, msg + 28, 8);
                /* each part once: a part lost on the line comes again among
                 * resends of parts already through, so not "seq <= last" */
                int dup = 0;
                for (int q = 0; q < THETA_SEEN; q++)
                    dup |= theta_seen[q] == seq;
                if (dup)
                    continue;
                theta_seen[theta_seen_next++ % THETA_SEEN] = seq;
            }
            if (mch == COV_CH_HEARTBEAT) {
                /* The board's clock is QEMU's virtual time (-icount): it
                 * runs ahead of real time while the firmware computes or
                 * polls its UART, and so do its heartbeats (26 a second in
                 * experiment 1 instead of 10). At most one a 100 ms passes,
                 * unless its status changed; every "done" passes (the
                 * simulator waits for one). */
                cov_msg_heartbeat hb;
                int64_t now = cov_now_us();
                if (cov_msg_heartbeat_decode(msg, mlen, &hb) == 0) {
                    if (strcmp(hb.status, "done") && !strcmp(hb.status, last_hb_status) &&
                        last_hb_us >= 0 && now - last_hb_us < 100000) {
                        B.hb_thinned++;
                        continue;
                    }
                    snprintf(last_hb_status, sizeof last_hb_status, "%s", hb.status);
                    last_hb_us = now;
                }
            }
            if (ch && trailer) {
                /* signed by the firmware: published as it signed it */
                static uint8_t whole[COV_FRAME_PAYLOAD_MAX + COV_AUTH_TRAILER];
                memcpy(whole, msg, (size_t)mlen);
                memcpy(whole + mlen, trailer, COV_AUTH_TRAILER);
                cov_node_publish_raw(&B.node, ch, whole, mlen + COV_AUTH_TRAILER);
            } else if (ch) {
                cov_node_publish(&B.node, ch, msg, mlen);
            } else if (mch == COV_CH_LOG) {
                fprintf(stderr, "%s: firmware: %.*s\n", name, mlen, (const char *)msg);
            } else if (mch == COV_CH_STATS && mlen == 8 * COV_PS_COUNT) {
                for (int s = 0; s < COV_PS_COUNT; s++)
                    stats[s] = get_u64(msg + 8 * s);
                have_stats = 1;
                to_target(&B, COV_CH_STATS, NULL, 0); /* the acknowledgement */
            }
        }
    }
    if (cov_node_stop) {
        rc = 130;
        goto out;
    }
    /* the firmware's exit status is the drone's */
    if (waitpid(qpid, &qstatus, 0) == qpid)
        qdone = 1;
    if (qdone && WIFSIGNALED(qstatus))
        goto out; /* the drone's death (below) */
    rc = qdone && WIFEXITED(qstatus) ? WEXITSTATUS(qstatus) : 1;
    if (rc != 0)
        fprintf(stderr, "%s: the firmware ended with status %d\n", name, rc);
    if (have_stats) {
        if (!o.quiet)
            report(stderr, stats, (int)id, &rx.st, &B);
        if (report_path) {
            FILE *f = fopen(report_path, "w");
            if (f)
                report(f, stats, (int)id, &rx.st, &B);
            if (!f || fclose(f)) {
                fprintf(stderr, "%s: %s: cannot write: %s\n", name, report_path, strerror(errno));
                rc = rc ? rc : 1;
            }
        }
    } else if (rc == 0) {
        fprintf(stderr, "%s: the firmware ended without its figures\n", name);
    }
out:
    /* the UART closed: QEMU is ending (its files close just before it
     * becomes a zombie) */
    for (int ms = 0; !qdone && qpid > 0 && uart_closed && ms < 2000; ms += 10) {
        if (waitpid(qpid, &qstatus, WNOHANG) == qpid)
            qdone = 1;
        else
            usleep(10000);
    }
    /* QEMU killed by a signal (not ours: we stop it only below) is the
     * drone's death, as a flight computer losing power: the bridge dies of
     * the same signal once its files are cleaned up, so that covrun
     * restarts it as it restarts any drone killed (--max-restarts) and the
     * new firmware rejoins with a peer's learning state */
    const int lost = qdone && WIFSIGNALED(qstatus) && !cov_node_stop ? WTERMSIG(qstatus) : 0;
    if (lost)
        fprintf(stderr, "%s: QEMU was killed by signal %d: the drone is down (it dies with "
                "it, to be restarted)\n", name, lost);
    /* a firmware that refused to boot ends by itself: give it a moment */
    for (int ms = 0; !qdone && qpid > 0 && rc == 2 && ms < 2000; ms += 10) {
        if (waitpid(qpid, &qstatus, WNOHANG) == qpid)
            qdone = 1;
        else
            usleep(10000);
    }
    if (!qdone && qpid > 0) {
        kill(qpid, SIGTERM);
        waitpid(qpid, &qstatus, 0);
    }
    if (lcm) {
        cov_node_fini(&B.node);
        if (action_bus)
            lcm_destroy(action_bus);
        if (state_bus)
            lcm_destroy(state_bus);
        lcm_destroy(lcm);
    }
    if (B.fd >= 0)
        close(B.fd);
    close(ls);
    unlink(sa.sun_path);
    rmdir(dir);
    free(B.tx);
    free(B.q);
    free(rxm);
    if (lost) {
        fflush(stderr);
        signal(lost, SIG_DFL);
        raise(lost);
    }
    return rc;
}
