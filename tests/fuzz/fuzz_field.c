/* libFuzzer target: the field CSV reader (cov_field_load) on a file written
 * from the input, on the paper's grid and on the largest this build allows.
 * And a property: a file that loads loads the same once saved as a
 * spreadsheet would (a UTF-8 byte-order mark, CRLF line ends). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_field f, g;
    cov_error e;
    const char *path = fuzz_write("in.csv", data, size);
    cov_field_load(&f, path, 7, 7, &e);
    int ok = cov_field_load(&f, path, COV_MAX_X, COV_MAX_Y, &e) == 0;
    if (!ok && !strstr(e.msg, "in.csv")) {
        fprintf(stderr, "fuzz: an error that does not name the file: %s\n", e.msg);
        abort();
    }
    if (!ok || memchr(data, '\r', size) || (size >= 3 && !memcmp(data, "\xEF\xBB\xBF", 3)) ||
        size > 65536)
        return 0;
    uint8_t *s = malloc(3 + 2 * size);
    if (!s)
        abort();
    size_t n = 0;
    memcpy(s, "\xEF\xBB\xBF", 3);
    n = 3;
    for (size_t k = 0; k < size; k++) {
        if (data[k] == '\n')
            s[n++] = '\r';
        s[n++] = data[k];
    }
    path = fuzz_write("sheet.csv", s, n);
    free(s);
    if (cov_field_load(&g, path, COV_MAX_X, COV_MAX_Y, &e) || g.rows != f.rows ||
        g.cols != f.cols || memcmp(g.cell, f.cell, sizeof f.cell)) {
        fprintf(stderr, "fuzz: the spreadsheet form reads differently: %s\n",
                g.rows ? "other cells" : e.msg);
        abort();
    }
    return 0;
}
