/* The command-line reader of every host program (cov/cli.h): the program's
 * table, a shared table and the configuration overrides merged into one
 * getopt_long table, read in order (the "-" mode: operands come back where
 * they stand, whatever POSIXLY_CORRECT says), with every usage error one
 * line and exit status 2. */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cov/cli.h"
#include "cov/parse.h"
#include "cov/cov_version.h"

/* ids the reader answers itself */
enum {
    ID_HELP = 0x7f00, ID_VERSION,
    ID_SEED, ID_EPISODES, ID_FIELD, ID_FOV, ID_DRONES, ID_REWARD, ID_METHOD, ID_SET
};

/* getopt_long's val of merged option k: above every character */
#define VAL_BASE 0x1000

static const cov_cli_opt builtin[] = {
    {"help", COV_CLI_FLAG, ID_HELP, NULL, "print this help and exit"},
    {"version", COV_CLI_FLAG, ID_VERSION, NULL, "print the version and exit"},
    {0},
};

static const cov_cli_opt override_opts[] = {
    {"seed", COV_CLI_VALUE, ID_SEED, "S", "experiment.seed"},
    {"episodes", COV_CLI_VALUE, ID_EPISODES, "N", "experiment.episodes"},
    {"field", COV_CLI_VALUE, ID_FIELD, "CSV",
     "world.field (a path relative to the working directory; random: a new field every "
     "episode)"},
    {"fov", COV_CLI_VALUE, ID_FOV, "DEG", "world.fov_deg"},
    {"drones", COV_CLI_VALUE, ID_DRONES, "N", "world.drones"},
    {"reward", COV_CLI_VALUE, ID_REWARD, "MODE",
     "learning.reward: global (Eq. 1, the default) or shaped"},
    {"method", COV_CLI_VALUE, ID_METHOD, "M",
     "learning.method: paper (Algorithm 1, the default) or improved"},
    {"set", COV_CLI_VALUE, ID_SET, "SEC.KEY=VAL", "any configuration key (repeatable)"},
    {0},
};

static const char *override_key(int id)
{
    switch (id) {
    case ID_SEED: return "experiment.seed";
    case ID_EPISODES: return "experiment.episodes";
    case ID_FIELD: return "world.field";
    case ID_FOV: return "world.fov_deg";
    case ID_DRONES: return "world.drones";
    case ID_REWARD: return "learning.reward";
    case ID_METHOD: return "learning.method";
    default: return NULL;
    }
}

const char *cov_cli_version_string(void)
{
    return COV_VERSION;
}

const char *cov_cli_commit(void)
{
    return COV_COMMIT;
}

void cov_cli_version(const char *prog, FILE *f)
{
    size_t len = strcspn(prog, " ");
    fprintf(f, "%.*s %s (commit %s)\n", (int)len, prog, COV_VERSION, COV_COMMIT);
}

/* A programming error in a table: no user can cause it. */
static void bad_table(const char *prog, const char *what, const char *name)
{
    fprintf(stderr, "%s: internal error: option table: %s '--%s'\n", prog, what, name);
    abort();
}

static void add_table(cov_cli *c, const cov_cli_opt *t, int internal)
{
    for (; t && t->name; t++) {
        if (c->n >= COV_CLI_MAX_OPTS)
            bad_table(c->spec->prog, "too many options at", t->name);
        if (t->id <= 0 || (!internal && t->id >= ID_HELP))
            bad_table(c->spec->prog, "an id out of range for", t->name);
        for (int k = 0; k < c->n; k++)
            if (!strcmp(c->opt[k]->name, t->name))
                bad_table(c->spec->prog, "two entries for", t->name);
        c->opt[c->n++] = t;
    }
}

void cov_cli_init(cov_cli *c, const cov_cli_spec *spec, int argc, char **argv,
                  cov_overrides *ov)
{
    memset(c, 0, sizeof *c);
    c->spec = spec;
    c->argc = argc;
    c->argv = argv;
    c->ov = ov;
    add_table(c, spec->opts, 0);
    add_table(c, spec->shared, 0);
    if (spec->overrides) {
        if (!ov)
            bad_table(spec->prog, "overrides without a cov_overrides for", "set");
        add_table(c, override_opts, 1);
    }
    add_table(c, builtin, 1);
    optind = 0; /* a fresh scan (glibc and newlib), also for a second reader */
    opterr = 0; /* the messages are ours */
}

static int vreport(cov_cli *c, int see_help, const char *fmt, va_list ap)
{
    fprintf(stderr, "%s: ", c->spec->prog);
    vfprintf(stderr, fmt, ap);
    if (see_help)
        fprintf(stderr, " (see %s --help)", c->spec->prog);
    fputc('\n', stderr);
    c->status = 2;
    return 2;
}

int cov_cli_error(cov_cli *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = vreport(c, 0, fmt, ap);
    va_end(ap);
    return r;
}

int cov_cli_usage_error(cov_cli *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = vreport(c, 1, fmt, ap);
    va_end(ap);
    return r;
}

/* An unknown long option, named as typed (without "=value"); or ambiguous. */
static int unknown_long(cov_cli *c, const char *arg)
{
    size_t len = strcspn(arg, "=");
    const char *name = arg + 2;
    size_t nlen = len - 2, matches = 0;
    char list[512] = "";
    for (int k = 0; k < c->n; k++) {
        if (nlen > 0 && !strncmp(c->opt[k]->name, name, nlen)) {
            size_t used = strlen(list);
            snprintf(list + used, sizeof list - used, "%s--%s", matches ? ", " : "",
                     c->opt[k]->name);
            matches++;
        }
    }
    if (matches > 1)
        return cov_cli_usage_error(c, "option '%.*s' is ambiguous: %s", (int)len, arg, list);
    return cov_cli_usage_error(c, "unknown option '%.*s'", (int)len, arg);
}

static int take_override(cov_cli *c, int id, const char *v)
{
    cov_error e;
    const char *key = override_key(id);
    if (key) {
        if (cov_overrides_add(c->ov, key, v, &e))
            return cov_cli_error(c, "%s", e.msg);
        return 0;
    }
    const char *eq = strchr(v, '=');
    char k2[256];
    if (!eq || eq == v || (size_t)(eq - v) >= sizeof k2)
        return cov_cli_error(c, "--set '%s': expected section.key=value", v);
    memcpy(k2, v, (size_t)(eq - v));
    k2[eq - v] = '\0';
    if (cov_overrides_add(c->ov, k2, eq + 1, &e))
        return cov_cli_error(c, "%s", e.msg);
    return 0;
}

int cov_cli_next(cov_cli *c, char **value)
{
    *value = NULL;
    for (;;) {
        if (c->operands) {
            if (c->next >= c->argc)
                return COV_CLI_END;
            c->last = c->next;
            *value = c->argv[c->next++];
            return COV_CLI_ARG;
        }
        struct option lo[COV_CLI_MAX_OPTS + 1];
        for (int k = 0; k < c->n; k++) {
            lo[k].name = c->opt[k]->name;
            lo[k].has_arg = c->opt[k]->has_value ? required_argument : no_argument;
            lo[k].flag = NULL;
            lo[k].val = VAL_BASE + k;
        }
        memset(&lo[c->n], 0, sizeof lo[0]);
        int r = getopt_long(c->argc, c->argv, "-:h", lo, NULL);
        if (r == -1) {
            if (optind < c->argc) { /* "--": the rest are operands */
                c->operands = 1;
                c->next = optind;
                continue;
            }
            return COV_CLI_END;
        }
        if (r == 1) {
            c->last = optind - 1;
            *value = optarg;
            return COV_CLI_ARG;
        }
        if (r == 'h') {
            cov_cli_help(c->spec, stdout);
            c->status = 0;
            return COV_CLI_EXIT;
        }
        if (r == ':') {
            if (optopt >= VAL_BASE && optopt < VAL_BASE + c->n)
                cov_cli_error(c, "--%s needs a value", c->opt[optopt - VAL_BASE]->name);
            else
                cov_cli_error(c, "-%c needs a value", optopt);
            return COV_CLI_EXIT;
        }
        if (r == '?') {
            if (optopt >= VAL_BASE && optopt < VAL_BASE + c->n)
                cov_cli_usage_error(c, "--%s takes no value", c->opt[optopt - VAL_BASE]->name);
            else if (optopt != 0)
                cov_cli_usage_error(c, "unknown option '-%c'", optopt);
            else
                unknown_long(c, c->argv[optind - 1]);
            return COV_CLI_EXIT;
        }
        if (r < VAL_BASE || r >= VAL_BASE + c->n) { /* not ours: cannot happen */
            cov_cli_error(c, "internal error: getopt_long returned %d", r);
            return COV_CLI_EXIT;
        }
        const cov_cli_opt *o = c->opt[r - VAL_BASE];
        if (o->id == ID_HELP) {
            cov_cli_help(c->spec, stdout);
            c->status = 0;
            return COV_CLI_EXIT;
        }
        if (o->id == ID_VERSION) {
            cov_cli_version(c->spec->prog, stdout);
            c->status = 0;
            return COV_CLI_EXIT;
        }
        if (o->id >= ID_SEED && o->id <= ID_SET) {
            if (take_override(c, o->id, optarg))
                return COV_CLI_EXIT;
            continue;
        }
        *value = o->has_value ? optarg : NULL;
        return o->id;
    }
}

void cov_cli_rest(const cov_cli *c, int *argc, char ***argv)
{
    *argc = c->argc - c->last;
    *argv = c->argv + c->last;
}

/* text with every '\n' followed by indent spaces */
static void put_indented(FILE *f, const char *text, int indent)
{
    for (const char *p = text; *p; p++) {
        fputc(*p, f);
        if (*p == '\n' && p[1])
            fprintf(f, "%*s", indent, "");
    }
}

enum { HELP_COLUMN = 24 };

static void put_table(FILE *f, const cov_cli_opt *t, int builtins)
{
    for (; t && t->name; t++) {
        char left[96];
        if (builtins && t->id == ID_HELP)
            snprintf(left, sizeof left, "  -h, --help");
        else
            snprintf(left, sizeof left, "  %s--%s%s%s", builtins ? "    " : "", t->name,
                     t->value ? " " : "", t->value ? t->value : "");
        int len = (int)strlen(left);
        if (len > HELP_COLUMN - 2)
            fprintf(f, "%s\n%*s", left, HELP_COLUMN, "");
        else
            fprintf(f, "%-*s", HELP_COLUMN, left);
        put_indented(f, t->help ? t->help : "", HELP_COLUMN);
        fputc('\n', f);
    }
}

void cov_cli_help(const cov_cli_spec *s, FILE *f)
{
    fprintf(f, "usage: ");
    put_indented(f, s->synopsis, 7);
    fprintf(f, "\n");
    if (s->about) {
        fprintf(f, "\n%s", s->about);
        if (s->about[0] && s->about[strlen(s->about) - 1] != '\n')
            fputc('\n', f);
    }
    fprintf(f, "\noptions:\n");
    put_table(f, s->opts, 0);
    put_table(f, builtin, 1);
    if (s->shared) {
        fprintf(f, "\n%s:\n", s->shared_title ? s->shared_title : "shared options");
        put_table(f, s->shared, 0);
    }
    if (s->overrides) {
        fprintf(f, "\nconfiguration overrides (checked like the file's values, docs/config.md):\n");
        put_table(f, override_opts, 0);
    }
    if (s->footer) {
        fprintf(f, "\n%s", s->footer);
        if (s->footer[0] && s->footer[strlen(s->footer) - 1] != '\n')
            fputc('\n', f);
    }
}

int cov_cli_int(cov_cli *c, const char *opt, const char *value, long lo, long hi,
                const char *what, long *out)
{
    if (cov_parse_int(value, lo, hi, out) == 0)
        return 0;
    if (what)
        return cov_cli_error(c, "%s: '%s' is not %s", opt, value, what);
    return cov_cli_error(c, "%s: '%s' is not an integer in %ld .. %ld", opt, value, lo, hi);
}

/* The directory a new entry `path` would go into: "." for a bare name. */
static void parent_of(const char *path, char *out, size_t size)
{
    snprintf(out, size, "%s", path);
    size_t n = strlen(out);
    while (n > 1 && out[n - 1] == '/')
        out[--n] = '\0';
    char *slash = strrchr(out, '/');
    if (!slash)
        snprintf(out, size, ".");
    else if (slash == out)
        out[1] = '\0';
    else
        *slash = '\0';
}

/* "OPT PATH" or "PATH" for messages */
static const char *named(char *buf, size_t size, const char *opt, const char *path)
{
    snprintf(buf, size, "%s%s%s", opt ? opt : "", opt ? " " : "", path);
    return buf;
}

/* path does not exist (errno after stat): may it be created? */
/* A file system that cannot take the output (read-only, full, failing) is a
 * storage failure, exit status 1, not bad input. */
static int storage_errno(int err)
{
    return err == EROFS || err == ENOSPC || err == EDQUOT || err == EIO;
}

static int path_error(cov_cli *c, int err, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int path_error(cov_cli *c, int err, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = vreport(c, 0, fmt, ap);
    va_end(ap);
    if (storage_errno(err))
        r = c->status = 1;
    return r;
}

static int creatable(cov_cli *c, const char *what, const char *path)
{
    if (errno != ENOENT)
        return path_error(c, errno, "%s: %s", what, strerror(errno));
    char parent[COV_PATH_MAX];
    parent_of(path, parent, sizeof parent);
    struct stat sb;
    if (stat(parent, &sb) != 0)
        return cov_cli_error(c, "%s: cannot be created: %s: %s", what, parent, strerror(errno));
    if (!S_ISDIR(sb.st_mode))
        return cov_cli_error(c, "%s: cannot be created: %s is not a directory", what, parent);
    if (access(parent, W_OK | X_OK) != 0)
        return path_error(c, errno, "%s: cannot be created in %s: %s", what, parent,
                          strerror(errno));
    return 0;
}

int cov_cli_out_dir(cov_cli *c, const char *opt, const char *dir)
{
    char what[COV_PATH_MAX + 64];
    named(what, sizeof what, opt, dir);
    if (!dir[0])
        return cov_cli_error(c, "%s: empty path", opt ? opt : "output directory");
    struct stat sb;
    if (stat(dir, &sb) != 0)
        return creatable(c, what, dir);
    if (!S_ISDIR(sb.st_mode))
        return cov_cli_error(c, "%s: exists and is not a directory", what);
    if (access(dir, W_OK | X_OK) != 0)
        return path_error(c, errno, "%s: cannot write there: %s", what, strerror(errno));
    return 0;
}

int cov_cli_out_file(cov_cli *c, const char *opt, const char *file)
{
    char what[COV_PATH_MAX + 64];
    named(what, sizeof what, opt, file);
    if (!file[0])
        return cov_cli_error(c, "%s: empty path", opt ? opt : "output file");
    struct stat sb;
    if (stat(file, &sb) != 0)
        return creatable(c, what, file);
    if (S_ISDIR(sb.st_mode))
        return cov_cli_error(c, "%s: is a directory", what);
    return 0;
}

int cov_overrides_add(cov_overrides *o, const char *key, const char *value, cov_error *e)
{
    if (o->n >= COV_OVERRIDES_MAX) {
        cov_error_set(e, "command line: more than %d overrides", COV_OVERRIDES_MAX);
        return -1;
    }
    int len = snprintf(o->item[o->n], sizeof o->item[0], "%s=%s", key, value);
    if (len < 0 || (size_t)len >= sizeof o->item[0]) {
        cov_error_set(e, "command line: override '%s' too long", key);
        return -1;
    }
    o->n++;
    return 0;
}
