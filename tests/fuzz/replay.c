/* Outside the fuzz build, each target is this program: it feeds every file
 * of the folders (or the files) it is given to the target once, so that the
 * normal test suite (and its AddressSanitizer build) replays every seed and
 * every regression input of tests/fuzz/corpus. A target that describes the
 * outcome of its last input (fuzz_outcome) gets every input twice, and the
 * two outcomes must agree: no state leaks from one input into the next. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

/* optional: the target's description of its last input's outcome */
const char *fuzz_outcome(void) __attribute__((weak));

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return -1;
    }
    size_t cap = 1 << 16, n = 0, got;
    uint8_t *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            uint8_t *grown = realloc(buf, cap *= 2);
            if (!grown)
                free(buf);
            buf = grown;
        }
    }
    fclose(f);
    if (!buf) {
        fprintf(stderr, "%s: out of memory\n", path);
        return -1;
    }
    /* an exact copy: reads past the input's end are caught under ASan */
    uint8_t *exact = malloc(n ? n : 1);
    if (!exact) {
        free(buf);
        return -1;
    }
    memcpy(exact, buf, n);
    free(buf);
    LLVMFuzzerTestOneInput(exact, n);
    int rc = 0;
    if (fuzz_outcome) {
        char first[512];
        snprintf(first, sizeof first, "%s", fuzz_outcome());
        LLVMFuzzerTestOneInput(exact, n);
        if (strcmp(first, fuzz_outcome()) != 0) {
            fprintf(stderr, "%s: the same input gave two outcomes:\n  %s\n  %s\n", path, first,
                    fuzz_outcome());
            rc = -1;
        }
    }
    free(exact);
    return rc;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
    int files = 0;
    for (int i = 1; i < argc; i++) {
        struct stat sb;
        if (stat(argv[i], &sb) != 0) {
            perror(argv[i]);
            return 1;
        }
        if (!S_ISDIR(sb.st_mode)) {
            if (run_file(argv[i]))
                return 1;
            files++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        if (!d) {
            perror(argv[i]);
            return 1;
        }
        char **names = NULL;
        size_t n = 0;
        struct dirent *de;
        while ((de = readdir(d)) != NULL) {
            if (de->d_name[0] == '.')
                continue;
            char **grown = realloc(names, (n + 1) * sizeof *names);
            if (!grown)
                return 1;
            names = grown;
            size_t len = strlen(argv[i]) + strlen(de->d_name) + 2;
            names[n] = malloc(len);
            if (!names[n])
                return 1;
            snprintf(names[n++], len, "%s/%s", argv[i], de->d_name);
        }
        closedir(d);
        qsort(names, n, sizeof *names, by_name);
        for (size_t k = 0; k < n; k++) {
            if (run_file(names[k]))
                return 1;
            free(names[k]);
            files++;
        }
        free(names);
    }
    printf("%s: %d inputs replayed\n", argv[0], files);
    return files > 0 ? 0 : 1;
}
