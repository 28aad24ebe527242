/* Seeds for the node targets: a short run of the simulator node and both
 * drone nodes, each on its own LCM memq:// handle, joined here on a fake
 * clock; every message a node received and every poll, in the order it saw
 * them, written in the targets' input format (fuzz.h), as sealed messages
 * (so that a mutation inside one still passes its CRC and reaches the
 * decoder):
 *   fuzz_mkseeds DIR  ->  DIR/simnode/run, DIR/dronenode/drone0, drone1
 * The run is the targets' configuration, so a seed replays a whole run. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cov/cli.h"
#include "fuzz_node.h"

#define NODES 3
static const char *const sim_ch[] = {"COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT", "COV_STATE",
                                     "COV_EPISODE"};
static const char *const drone_ch[] = {"COV_STATE", "COV_ACTION", "COV_HEARTBEAT",
                                       "COV_THETA"};

typedef struct stream {
    uint8_t *b;
    size_t n, cap;
} stream;

static cov_simnode S;
static cov_dronenode D[2];
static lcm_t *lcm[NODES];
static stream out[NODES];
static int src;

static void put(stream *s, const void *d, size_t len)
{
    if (s->n + len > s->cap) {
        s->cap = 2 * (s->n + len);
        s->b = realloc(s->b, s->cap);
        if (!s->b)
            abort();
    }
    memcpy(s->b + s->n, d, len);
    s->n += len;
}

static void record_msg(int dst, const char *channel, const void *data, int len)
{
    const char *const *chs = dst ? drone_ch : sim_ch;
    int nch = dst ? 4 : 5;
    for (int k = 0; k < nch; k++) {
        if (strcmp(chs[k], channel))
            continue;
        uint8_t h[3] = {(uint8_t)(k << 2 | FUZZ_OP_SEALED), (uint8_t)len, (uint8_t)(len >> 8)};
        put(&out[dst], h, 3);
        put(&out[dst], data, (size_t)len);
        return;
    }
}

static void on_publish(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    (void)user;
    int len = (int)rb->data_size;
    if (len > FUZZ_MSG_MAX)
        return; /* theta snapshots: not a handler's input */
    for (int d = 0; d < NODES; d++) {
        if (d == src)
            continue;
        record_msg(d, channel, rb->data, len);
        if (d == 0)
            cov_simnode_handle(&S, channel, rb->data, len);
        else
            cov_dronenode_handle(&D[d - 1], channel, rb->data, len);
    }
}

static int running(void)
{
    return S.rc == COV_NODE_RUNNING || D[0].rc == COV_NODE_RUNNING ||
           D[1].rc == COV_NODE_RUNNING;
}

static void save(const char *dir, const char *sub, const char *name, const stream *s,
                 const uint8_t *first, size_t nfirst)
{
    char path[1024];
    mkdir(dir, 0777);
    snprintf(path, sizeof path, "%s/%s", dir, sub);
    mkdir(path, 0777);
    snprintf(path, sizeof path, "%s/%s/%s", dir, sub, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(first, 1, nfirst, f) != nfirst || fwrite(s->b, 1, s->n, f) != s->n ||
        fclose(f)) {
        perror(path);
        exit(1);
    }
    printf("%s: %zu bytes\n", path, nfirst + s->n);
}

static const cov_cli_opt opts[] = {{0}};

static const cov_cli_spec spec = {
    .prog = "fuzz_mkseeds",
    .synopsis = "fuzz_mkseeds DIR",
    .about = "Writes the node fuzz targets' seeds into DIR (created): a short run of the\n"
             "simulator and two drones over memq://, each node's input recorded.\n",
    .opts = opts,
    .footer = "Exit status: 0 written, 1 failed, 2 bad usage.\n",
};

int main(int argc, char **argv)
{
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    char *arg, *dir = NULL;
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        if (id == COV_CLI_ARG) {
            if (dir)
                return cov_cli_error(&cli, "unexpected argument '%s'", arg);
            dir = arg;
        }
    }
    if (!dir)
        return cov_cli_usage_error(&cli, "missing DIR");
    const cov_config *c = fuzz_node_config();
    static cov_node_opts o[NODES];
    cov_error e;
    for (int k = 0; k < NODES; k++) {
        lcm[k] = lcm_create("memq://");
        if (!lcm[k] || !lcm_subscribe(lcm[k], ".*", on_publish, NULL))
            return 1;
    }
    fuzz_node_opts(&o[0], 0, NULL);
    if (cov_simnode_init(&S, c, &o[0], lcm[0], 0, &e))
        goto fail;
    for (int i = 0; i < 2; i++) {
        fuzz_node_opts(&o[i + 1], i, fuzz_path(i ? "seed1.ckpt" : "seed0.ckpt"));
        if (cov_dronenode_init(&D[i], c, &o[i + 1], lcm[i + 1], 0, &e))
            goto fail;
    }
    int64_t now = 0;
    while (running() && now < 60LL * 1000000) {
        now += 200;
        for (int k = 0; k < NODES; k++) {
            uint8_t p[2] = {FUZZ_OP_POLL, 1}; /* (1 + 1) x 100 us */
            put(&out[k], p, 2);
            if (k == 0)
                cov_simnode_poll(&S, now);
            else
                cov_dronenode_poll(&D[k - 1], now);
        }
        int moved = 1;
        while (moved) {
            moved = 0;
            for (src = 0; src < NODES; src++)
                while (lcm_handle_timeout(lcm[src], 0) > 0)
                    moved = 1;
        }
    }
    if (S.rc != 0 || D[0].rc != 0 || D[1].rc != 0) {
        fprintf(stderr, "fuzz_mkseeds: the run failed (%d %d %d)\n", S.rc, D[0].rc, D[1].rc);
        return 1;
    }
    save(dir, "simnode", "run", &out[0], NULL, 0);
    for (int i = 0; i < 2; i++) {
        uint8_t id = (uint8_t)i;
        save(dir, "dronenode", i ? "drone1" : "drone0", &out[i + 1], &id, 1);
    }
    cov_simnode_fini(&S);
    for (int i = 0; i < 2; i++)
        cov_dronenode_fini(&D[i]);
    for (int k = 0; k < NODES; k++)
        lcm_destroy(lcm[k]);
    return 0;
fail:
    fprintf(stderr, "fuzz_mkseeds: %s\n", e.msg);
    return 1;
}
