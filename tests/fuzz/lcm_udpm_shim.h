/* The fuzz target lcmudpm's way into LCM's udpm receive path
 * (lcm_udpm_shim.c, which compiles the patched lcm/lcm_udpm.c). */
#ifndef COV_LCM_UDPM_SHIM_H
#define COV_LCM_UDPM_SHIM_H

#include <stddef.h>
#include <stdint.h>

typedef struct _lcm_t lcm_t;

/* One datagram as the socket would deliver it, from sender 0 .. 3 (each its
 * own source address and port: LCM reassembles fragments per sender). */
typedef struct lcm_shim_datagram {
    unsigned sender;
    const uint8_t *bytes;
    size_t len;
} lcm_shim_datagram;

typedef struct lcm_shim_feed {
    const lcm_shim_datagram *d;
    size_t n;
    size_t next;            /* the next datagram recvmsg hands out */
    int last;               /* the one it handed out last (-1: none yet) */
    uint32_t discarded_bad; /* LCM's count of datagrams it found bad */
} lcm_shim_feed;

/* Feeds every datagram of feed, in order, to a udpm receive side of
 * parent's (LCM's receive thread on this thread), dispatching each complete
 * message to parent's subscribers as soon as the datagram that completed
 * it is processed (feed->last names it then). */
int lcm_shim_run(lcm_t *parent, lcm_shim_feed *feed);

#endif
