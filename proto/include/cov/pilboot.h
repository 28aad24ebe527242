/* The serial link's own messages between the bridge (programs/covbridge.c)
 * and a drone's firmware (port/pil/): the boot record that tells the
 * firmware which drone it is and how it learns (the host reads the
 * configuration; the flight computer has no file system), its answer, and
 * the figures it reports at the end of the run. Little-endian, fixed
 * layouts; portable. */
#ifndef COV_PILBOOT_H
#define COV_PILBOOT_H

#include <stdint.h>

#include "cov/agent.h"
#include "cov/auth.h"

#define COV_PILBOOT_MAGIC 0x424C4950u /* "PILB" */
#define COV_PILBOOT_VERSION 6u /* 3: the improved method's flags at byte 172; 4: view;
                                * 5: cells, identical and the success reward;
                                * 6: the run's key (authenticated messages) */
#define COV_PILBOOT_SIZE 212

/* What the host's build computes with: the firmware must compute alike
 * (bit-identity), else it refuses to boot. */
#define COV_PILBOOT_LP_FLOAT 0x1u    /* COV_LP_FLOAT: the single-precision LP */
#define COV_PILBOOT_REAL_DOUBLE 0x2u /* COV_REAL_DOUBLE: theta in double */

typedef struct cov_pilboot {
    cov_agent_params p;  /* cov_agent_params_from(config, id) */
    int32_t episodes;    /* of the run */
    int64_t run;         /* the run id */
    uint32_t build;      /* COV_PILBOOT_* flags of the sender's build */
    int32_t rejoin;      /* 1: a restarted drone, which rejoins the run under way */
    /* authenticated messages (cov/auth.h): the firmware signs what it sends
     * and checks what it receives under the run's key; its stamps start
     * above stamp_base (the bridge's wall clock at boot, us), so that a
     * restarted firmware's stamps are newer than its earlier ones. The
     * serial line is the bridge's and the board's alone: the key crosses
     * it in this record. */
    int32_t authed;      /* 1: signed messages; 0: none (a bridge run without a key) */
    uint8_t key[COV_AUTH_KEY_SIZE];
    uint64_t stamp_base;
} cov_pilboot;

/* The flags of this build (cov/cov_config.h). */
uint32_t cov_pilboot_build_flags(void);

/* COV_PILBOOT_SIZE bytes into buf; returns that size. */
int cov_pilboot_encode(const cov_pilboot *b, uint8_t *buf);
/* 0, or -1 if len bytes are not a boot record of this version. */
int cov_pilboot_decode(const uint8_t *buf, int len, cov_pilboot *b);

/* COV_CH_READY: status 0 (running) or a refusal, and a NUL-terminated reason. */
enum { COV_PIL_READY = 0, COV_PIL_REFUSED = 1 };

/* COV_CH_STATS: the firmware's figures at the end of the run, as
 * little-endian uint64 in this order. */
enum cov_pilstat {
    COV_PS_DECISIONS, COV_PS_DECIDE_MEDIAN, COV_PS_DECIDE_MAX, COV_PS_DECIDE_MEAN,
    COV_PS_LP_DECISIONS, COV_PS_LP_MEDIAN, COV_PS_LP_MAX,
    COV_PS_STEPS, COV_PS_STEP_MEDIAN, COV_PS_STEP_MAX,
    COV_PS_STACK_USED, COV_PS_STACK_SIZE, COV_PS_AGENT_BYTES,
    COV_PS_RX_FRAMES, COV_PS_RX_CRC, COV_PS_RX_COBS, COV_PS_RX_SHORT, COV_PS_RX_OVERRUN,
    COV_PS_RX_LOST, COV_PS_IGNORED, COV_PS_RESENT, COV_PS_TICKS_PER_MI,
    COV_PS_RX_DELTAS, COV_PS_RX_DELTA_DROPPED, COV_PS_REJECTED,
    COV_PS_COUNT
};

#endif
