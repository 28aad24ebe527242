/* libFuzzer target: the INI configuration (cov_config_load) on a file
 * written from the input, then the worlds it describes (cov_config_world).
 * The experiments' field files are beside it under fields/ (so the
 * experiments' own INI files are seeds as they are); after a first NUL byte
 * the rest of the input is written as in.csv, a field the INI can name. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static void copy_fields(void)
{
    mkdir(fuzz_path("fields"), 0777);
    static const char *const names[] = {"foi-0.csv", "foi-1.csv", "foi-2.csv", "foi-3.csv"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        char src[1024], dst[64], buf[8192];
        snprintf(src, sizeof src, "%s/experiments/fields/%s", COV_SOURCE_DIR, names[k]);
        snprintf(dst, sizeof dst, "fields/%s", names[k]);
        FILE *f = fopen(src, "rb");
        size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
        if (!f || n == 0) {
            perror(src);
            abort();
        }
        fclose(f);
        fuzz_write(dst, buf, n);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int ready;
    static cov_config c;
    static cov_world w;
    if (!ready) {
        copy_fields();
        ready = 1;
    }
    const uint8_t *nul = memchr(data, 0, size);
    size_t ini = nul ? (size_t)(nul - data) : size;
    fuzz_write("in.csv", nul ? nul + 1 : (const uint8_t *)"0,1\n1,1\n",
               nul ? size - ini - 1 : 8);
    const char *path = fuzz_write("in.ini", data, ini);
    cov_error e;
    if (cov_config_load(&c, path, NULL, &e) == 0) {
        for (int p = 0; p < 2; p++)
            cov_config_world(&c, p, &w, &e);
    } else if ((!strstr(e.msg, "in.ini") && !strstr(e.msg, ".csv") &&
                !strstr(e.msg, "field file")) || strchr(e.msg, '\n')) {
        /* one line, naming the configuration, or the field file it names */
        fprintf(stderr, "fuzz: an error that names no file, or not on one line: %s\n", e.msg);
        abort();
    }
    return 0;
}
