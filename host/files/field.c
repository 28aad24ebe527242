/* Field-of-interest CSV files: rows of 0/1 values separated by commas. */
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cov/config.h"

void cov_error_set(cov_error *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->storage = 0;
}

void cov_error_storage(cov_error *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->storage = 1;
}

static void field_name(cov_field *f, const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(f->name, sizeof f->name, "%s", base);
    size_t len = strlen(f->name);
    if (len > 4 && !strcmp(f->name + len - 4, ".csv"))
        f->name[len - 4] = '\0';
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

    char line[4096];
    int lineno = 0, rows = 0, cols = -1, rc = 0;
    int blank_seen = 0;
    while (fgets(line, sizeof line, fp)) {
        lineno++;
        size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n') {
            cov_error_set(e, "%s:%d: line longer than %zu characters", path, lineno,
                          sizeof line - 2);
            rc = -1;
            break;
        }
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#')
            continue; /* comment line */
        if (*p == '\n' || *p == '\r' || *p == '\0') {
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
                int k = 0;
                while (p[k] && p[k] != ',' && p[k] != '\n' && p[k] != '\r' && k < 15) {
                    got[k] = p[k];
                    k++;
                }
                got[k] = '\0';
                cov_error_set(e, "%s:%d: column %d: expected 0 or 1, got '%s'", path,
                              lineno, col + 1, got);
                rc = -1;
                break;
            }
            p++;
            while (*p == ' ' || *p == '\t')
                p++;
            if (*p != ',' && *p != '\n' && *p != '\r' && *p != '\0') {
                cov_error_set(e, "%s:%d: column %d: expected 0 or 1, got '%c%c...'",
                              path, lineno, col + 1, v, *p);
                rc = -1;
                break;
            }
            if (rows < nx && col < ny)
                f->cell[rows * ny + col] = (uint8_t)(v == '1');
            col++;
            if (*p != ',')
                break;
            p++;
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
        cov_error_set(e, "%s: read error: %s", path, strerror(errno));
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
