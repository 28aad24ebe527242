/* The node targets' driver: an input as a sequence of received messages and
 * polls on a fake clock (the record format of fuzz.h), played into one node
 * on its own LCM memq:// handle. */
#ifndef COV_FUZZ_NODE_H
#define COV_FUZZ_NODE_H

#include <lcm/lcm.h>

#include "cov/node.h"
#include "fuzz.h"

typedef struct fuzz_node {
    const char *const *channels; /* chosen by the op byte's upper bits, modulo count */
    int nchannels;
    void *node;
    void (*handle)(void *node, const char *channel, const void *data, int len);
    void (*poll)(void *node, int64_t now_us);
    int (*running)(void *node);
    lcm_t *lcm;
} fuzz_node;

/* Options of every node in the node targets and their seeds. */
void fuzz_node_opts(cov_node_opts *o, int id, const char *ckpt);
/* Plays the input; returns when it ends or the node has an outcome. */
void fuzz_node_play(const fuzz_node *f, fuzz_in *in);

#endif
