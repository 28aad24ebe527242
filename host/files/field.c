/* Field-of-interest CSV files: rows of 0/1 values separated by commas. What
 * spreadsheets write is read as the plain file: a UTF-8 byte-order mark at
 * the start, CRLF line ends, a comma at the end of a line. */
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cov/config.h"

static void field_name(cov_field *f, const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(f->name, sizeof f->name, "%s", base);
    size_t len = strlen(f->name);
    if (len > 4 && !strcmp(f->name + len - 4, ".csv"))
        f->name[len - 4] = '\0';
}

#define LINE_MAX_CHARS 4094

/* One line of fp into line (without its '\n'), its length in *len: 1, 0 at
 * the end of the file, -1 if longer than LINE_MAX_CHARS. NUL bytes are kept
 * (and refused by the parser). */
static int read_line(FILE *fp, char *line, size_t *len)
{
    size_t n = 0;
    int ch, any = 0;
    while ((ch = getc(fp)) != EOF) {
        any = 1;
        if (ch == '\n')
            break;
        if (n == LINE_MAX_CHARS)
            return -1;
        line[n++] = (char)ch;
    }
    line[n] = '\0';
    *len = n;
    return any;
}

/* The bytes at p (at most 15, up to a separator), printable, for messages. */
static void shown(const char *p, const char *end, char got[16])
{
    int k = 0;
    while (p + k < end && p[k] != ',' && k < 15) {
        unsigned char u = (unsigned char)p[k];
        got[k] = (u >= 0x20 && u < 0x7f) ? (char)u : '?';
        k++;
    }
    got[k] = '\0';
}

int cov_field_load(cov_field *f, const char *path, int nx, int ny, cov_error *e)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        cov_error_set(e, "%s: cannot open field file: %s", path, strerror(errno));
        return -1;
    }
    memset(f, 0, sizeof *f);
    snprintf(f->path, sizeof f->path, "%s", path);
    field_name(f, path);

    char line[LINE_MAX_CHARS + 1];
    size_t len;
    int lineno = 0, rows = 0, cols = -1, rc = 0, got_line;
    int blank_seen = 0;
    while ((got_line = read_line(fp, line, &len)) != 0) {
        lineno++;
        if (got_line < 0) {
            cov_error_set(e, "%s:%d: line longer than %d characters", path, lineno,
                          LINE_MAX_CHARS);
            rc = -1;
            break;
        }
        char *p = line, *end = line + len;
        if (lineno == 1 && len >= 3 && !memcmp(p, "\xEF\xBB\xBF", 3))
            p += 3; /* a UTF-8 byte-order mark */
        if (end > p && end[-1] == '\r')
            *--end = '\0'; /* CRLF */
        if (memchr(p, '\0', (size_t)(end - p))) {
            cov_error_set(e, "%s:%d: a NUL byte: not a text file", path, lineno);
            rc = -1;
            break;
        }
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#')
            continue; /* comment line */
        if (p == end) {
            blank_seen = 1;
            continue;
        }
        if (blank_seen) {
            cov_error_set(e, "%s:%d: row after a blank line (rows must be contiguous)",
                          path, lineno);
            rc = -1;
            break;
        }
        int col = 0;
        for (;;) {
            while (*p == ' ' || *p == '\t')
                p++;
            char v = *p;
            if (v != '0' && v != '1') {
                char got[16];
                shown(p, end, got);
                cov_error_set(e, "%s:%d: column %d: expected 0 or 1, got '%s'", path,
                              lineno, col + 1, got);
                rc = -1;
                break;
            }
            p++;
            while (*p == ' ' || *p == '\t')
                p++;
            if (*p != ',' && p != end) {
                unsigned char u = (unsigned char)*p;
                cov_error_set(e, "%s:%d: column %d: expected 0 or 1, got '%c%c...'",
                              path, lineno, col + 1, v, (u >= 0x20 && u < 0x7f) ? u : '?');
                rc = -1;
                break;
            }
            if (rows < nx && col < ny)
                f->cell[rows * ny + col] = (uint8_t)(v == '1');
            col++;
            if (p == end)
                break;
            p++; /* the comma */
            while (*p == ' ' || *p == '\t')
                p++;
            if (p == end)
                break; /* a comma at the end of the line, as spreadsheets write */
        }
        if (rc)
            break;
        if (cols < 0) {
            cols = col;
        } else if (col != cols) {
            cov_error_set(e, "%s:%d: ragged row: %d values, the first row has %d", path,
                          lineno, col, cols);
            rc = -1;
            break;
        }
        rows++;
    }
    if (!rc && ferror(fp)) {
        cov_error_set(e, "%s: cannot read field file: %s", path, strerror(errno));
        rc = -1;
    }
    fclose(fp);
    if (rc)
        return -1;
    if (rows == 0) {
        cov_error_set(e, "%s: no rows: expected a CSV of 0/1 values", path);
        return -1;
    }
    if (rows > nx || cols > ny) {
        cov_error_set(e,
                      "%s: field is %d x %d (rows x columns), larger than the grid's "
                      "x = %d, y = %d",
                      path, rows, cols, nx, ny);
        return -1;
    }
    int ones = 0;
    for (int c = 0; c < nx * ny; c++)
        ones += f->cell[c];
    if (ones == 0) {
        cov_error_set(e, "%s: the field of interest is empty (no cell is 1)", path);
        return -1;
    }
    f->rows = rows;
    f->cols = cols;
    return 0;
}
