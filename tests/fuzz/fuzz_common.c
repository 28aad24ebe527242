/* The targets' shared helpers (tests/fuzz/fuzz.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cov/ckpt.h"
#include "fuzz.h"

static char dir[512];

static void remove_dir(void)
{
    if (!dir[0])
        return;
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "fuzz: cannot remove %s\n", dir);
}

const char *fuzz_dir(void)
{
    if (!dir[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/covfuzz-XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(dir)) {
            perror("fuzz: mkdtemp");
            abort();
        }
        atexit(remove_dir);
    }
    return dir;
}

const char *fuzz_path(const char *name)
{
    static char path[8][700];
    static int k;
    char *p = path[k++ % 8];
    snprintf(p, sizeof path[0], "%s/%s", fuzz_dir(), name);
    return p;
}

const char *fuzz_write(const char *name, const void *data, size_t len)
{
    const char *p = fuzz_path(name);
    FILE *f = fopen(p, "wb");
    if (!f || (len && fwrite(data, 1, len, f) != len) || fclose(f) != 0) {
        perror(p);
        abort();
    }
    return p;
}

void fuzz_seal_be(uint8_t *buf, size_t len)
{
    if (len < 4)
        return;
    uint32_t c = cov_crc32(0, buf, len - 4);
    for (int i = 0; i < 4; i++)
        buf[len - 4 + (size_t)i] = (uint8_t)(c >> (24 - 8 * i));
}

void fuzz_seal_le(uint8_t *buf, size_t len)
{
    if (len < 4)
        return;
    uint32_t c = cov_crc32(0, buf, len - 4);
    for (int i = 0; i < 4; i++)
        buf[len - 4 + (size_t)i] = (uint8_t)(c >> (8 * i));
}

const cov_config *fuzz_node_config(void)
{
    static cov_config c;
    static int loaded;
    if (loaded)
        return &c;
    static const char *const set[][2] = {
        {"experiment.episodes", "3"}, {"world.max_steps", "6"},   {"change.episode", "2"},
        {"evaluation.every", "1"},    {"evaluation.starts", "2"}, {"evaluation.max_steps", "6"},
    };
    cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    cov_error e;
    for (size_t k = 0; k < sizeof set / sizeof set[0]; k++)
        if (cov_overrides_add(&ov, set[k][0], set[k][1], &e)) {
            fprintf(stderr, "fuzz: %s\n", e.msg);
            abort();
        }
    if (cov_config_load(&c, COV_SOURCE_DIR "/experiments/exp2-foi.ini", &ov, &e)) {
        fprintf(stderr, "fuzz: %s\n", e.msg);
        abort();
    }
    loaded = 1;
    return &c;
}
