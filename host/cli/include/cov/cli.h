/* The one command-line reader of every host program: getopt_long behind a
 * table. A program declares its options (long name, whether it takes a value,
 * the value's name and one line of help, an id) and reads them in order:
 *
 *   static const cov_cli_opt opts[] = {
 *       {"out", COV_CLI_VALUE, OPT_OUT, "DIR", "where the results go"},
 *       {0}};
 *   static const cov_cli_spec spec = {"covtrain", "covtrain CONFIG --out DIR [options]",
 *                                     "Trains ...", opts, NULL, NULL, 1, "Exit status: ..."};
 *   cov_cli cli;
 *   cov_cli_init(&cli, &spec, argc, argv, &overrides);
 *   for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;)
 *       switch (id) { case COV_CLI_EXIT: return cli.status; case COV_CLI_ARG: ...; }
 *
 * The reader itself answers --help / -h (the usage on stdout, exit 0),
 * --version ("covtrain 0.1.0 (commit abc1234)", exit 0), the configuration
 * overrides (--seed, --episodes, --field, --fov, --drones, --reward, --set
 * section.key=value, into a cov_overrides) and every usage error, with one
 * line on stderr and exit status 2:
 *   covtrain: unknown option '--bogus' (see covtrain --help)
 *   covtrain: --out needs a value
 *   covtrain: --force takes no value
 * Options and operands may come in any order; "--" ends the options; a value
 * may follow its option or be attached with '='; unique prefixes of long
 * names are accepted (getopt_long). Host only: stdio. */
#ifndef COV_CLI_H
#define COV_CLI_H

#include <stdio.h>

#include "cov/error.h"
#include "cov/overrides.h"
#include "cov/parse.h"

enum { COV_CLI_FLAG = 0, COV_CLI_VALUE = 1 };

/* One option. id > 0; program ids below COV_CLI_ID_SHARED, shared tables
 * (cov/node.h's node options) from there up. A table ends with {0}. */
typedef struct cov_cli_opt {
    const char *name;  /* long name without "--" */
    int has_value;     /* COV_CLI_FLAG or COV_CLI_VALUE */
    int id;
    const char *value; /* the value's name in the help ("N", "DIR"), NULL for a flag */
    const char *help;  /* help text; '\n' starts an indented continuation line */
} cov_cli_opt;

#define COV_CLI_ID_SHARED 0x100
#define COV_CLI_MAX_OPTS 64

/* What a program declares. */
typedef struct cov_cli_spec {
    const char *prog;       /* "covtrain", "covsim check": messages, --help, --version */
    const char *synopsis;   /* the usage lines after "usage: " ('\n' between lines) */
    const char *about;      /* paragraphs after the synopsis, or NULL */
    const cov_cli_opt *opts;       /* the program's own options, or NULL */
    const cov_cli_opt *shared;     /* a shared table (cov_node_cli_opts), or NULL */
    const char *shared_title;      /* its heading in the help */
    int overrides;          /* 1: the configuration overrides (cov_cli_init's ov) */
    const char *footer;     /* after the options: the exit statuses, or NULL */
} cov_cli_spec;

typedef struct cov_cli {
    const cov_cli_spec *spec;
    int argc;
    char **argv;
    cov_overrides *ov;
    int status;             /* the exit status once cov_cli_next returned COV_CLI_EXIT */
    int operands;           /* after "--": the rest are operands from argv[next] */
    int next;               /* after "--": index of the next operand */
    int last;               /* argv index of the operand returned last */
    int n;
    const cov_cli_opt *opt[COV_CLI_MAX_OPTS];
} cov_cli;

/* What cov_cli_next returns besides an option's id. */
enum {
    COV_CLI_END = 0,   /* every argument has been read */
    COV_CLI_ARG = -1,  /* an operand (CONFIG, FILE, a subcommand) in *value */
    COV_CLI_EXIT = -2  /* --help or --version answered, or a usage error reported:
                          the program exits with cli->status (0 or 2) */
};

/* Starts reading argv[1 ..]. ov receives the overrides when spec->overrides
 * is set (it is not cleared: several readers may add to one). */
void cov_cli_init(cov_cli *c, const cov_cli_spec *spec, int argc, char **argv,
                  cov_overrides *ov);

/* The next option (its id, its value in *value or NULL for a flag), operand
 * (COV_CLI_ARG), COV_CLI_END or COV_CLI_EXIT. */
int cov_cli_next(cov_cli *c, char **value);

/* The arguments from the operand returned last on (a subcommand and what
 * follows it), for a second reader: (*argv)[0] is the operand. */
void cov_cli_rest(const cov_cli *c, int *argc, char ***argv);

/* A usage error: prints "PROG: MESSAGE" on stderr and returns 2 (and sets
 * c->status). cov_cli_usage_error adds " (see PROG --help)". */
int cov_cli_error(cov_cli *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int cov_cli_usage_error(cov_cli *c, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The help: synopsis, about, every option of the tables, footer. */
void cov_cli_help(const cov_cli_spec *spec, FILE *f);

/* "NAME VERSION (commit HASH)" with NAME the first word of prog; the commit
 * is the source tree's at configure time, "unknown" outside a git checkout. */
void cov_cli_version(const char *prog, FILE *f);
const char *cov_cli_version_string(void); /* "0.1.0" */
const char *cov_cli_commit(void);         /* "abc1234" or "unknown" */

/* Value checks that print the usage error themselves: 0 if fine, else 2.
 * cov_cli_int: an integer in lo .. hi ("OPT: 'V' is not an integer in lo .. hi"
 * unless what names the expectation, e.g. "a positive integer").
 * cov_cli_out_dir: DIR may be created or is a directory (not a file, its
 * parent exists and is a directory). cov_cli_out_file: FILE may be written
 * (not a directory, its directory exists). */
int cov_cli_int(cov_cli *c, const char *opt, const char *value, long lo, long hi,
                const char *what, long *out);
/* Both return 0, or the exit status after one message: 2 for bad input, 1
 * for a file system that cannot take the output (read-only, full). */
int cov_cli_out_dir(cov_cli *c, const char *opt, const char *dir);
int cov_cli_out_file(cov_cli *c, const char *opt, const char *file);

#endif
