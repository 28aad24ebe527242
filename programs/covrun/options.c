/* covrun's command line. */
#define _GNU_SOURCE
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "covrun.h"

enum { OPT_OUT = 1, OPT_CPU, OPT_NO_PIN, OPT_LOGGER, OPT_NO_LOGGER, OPT_FORCE,
       OPT_MAX_RESTARTS, OPT_RESUME, OPT_CHECKPOINT_EVERY, OPT_PIL, OPT_PIL_FIRMWARE,
       OPT_PIL_CORRUPT };

static const cov_cli_opt opts[] = {
    {"out", COV_CLI_VALUE, OPT_OUT, "DIR",
     "where log.lcm, theta.ckpt and summary.txt go\n(default runs/NAME-TIMESTAMP)"},
    {"lcm-url", COV_CLI_VALUE, COV_NODE_OPT_LCM_URL, "URL",
     "the LCM network (default $LCM_DEFAULT_URL, else\n" COV_DEFAULT_LCM_URL ":\n"
     "this host only)"},
    {"one-bus", COV_CLI_FLAG, COV_NODE_OPT_ONE_BUS, NULL,
     "every channel on the --lcm-url bus (default: COV_STATE\non its port + 1, COV_ACTION on "
     "port + 2: each process\nreceives only what it reads; lcm-spy on the URL then\nsees every "
     "message; implied by a --logger other than covlog)"},
    {"cpu", COV_CLI_VALUE, OPT_CPU, "N",
     "run every child on CPU N (default 0): LCM 1.3.1 hands\n"
     "each packet to a receive thread in every process, and\n"
     "waking those across CPUs costs ~100 us per hop here,\n"
     "~10 us on one (this is for one host; on drones each\n"
     "process has its own)"},
    {"no-pin", COV_CLI_FLAG, OPT_NO_PIN, NULL, "leave CPU placement to the kernel"},
    {"logger", COV_CLI_VALUE, OPT_LOGGER, "PROG",
     "the recorder of DIR/log.lcm: covlog (default, next to\n"
     "covrun) or lcm-logger (loses messages at full speed in\n"
     "LCM 1.3.1: its subscription queue overflows)"},
    {"no-logger", COV_CLI_FLAG, OPT_NO_LOGGER, NULL, "do not record (no DIR/log.lcm)"},
    {"force", COV_CLI_FLAG, OPT_FORCE, NULL,
     "start again in a DIR that holds a run: its files move to\nDIR/replaced-TIMESTAMP/ (nothing is deleted)"},
    {"resume", COV_CLI_VALUE, OPT_RESUME, "DIR",
     "continue the run in DIR from its checkpoint (after Ctrl-C\nor a crash); CONFIG may be "
     "left out: DIR/run.ini"},
    {"checkpoint-every", COV_CLI_VALUE, OPT_CHECKPOINT_EVERY, "N",
     "write DIR/theta.ckpt every N episodes (default 50), and\nat the last episode boundary "
     "when stopped"},
    {"max-restarts", COV_CLI_VALUE, OPT_MAX_RESTARTS, "N",
     "a process that dies is started again (it rejoins the\nrun) at most N times a "
     "minute (default 5; 0: never)"},
    {"run-id", COV_CLI_VALUE, COV_NODE_OPT_RUN_ID, "ID",
     "this run's id (default: drawn at random): every message\ncarries it, other runs' are ignored"},
    {"drop", COV_CLI_VALUE, COV_NODE_OPT_DROP, "F",
     "test only: every process drops F of the messages it\nreceives"},
    {"quiet", COV_CLI_FLAG, COV_NODE_OPT_QUIET, NULL,
     "no progress output (the closing summary is still printed)"},
    {"pil", COV_CLI_VALUE, OPT_PIL, "I",
     "processor in the loop: drone I (1 .. drones - 1) is the\n"
     "Cortex-M4F firmware under QEMU (covbridge, covpil-m4.elf);\n"
     "its figures go to DIR/target.txt (a resumed run's to\nDIR/target.N.txt)"},
    {"pil-firmware", COV_CLI_VALUE, OPT_PIL_FIRMWARE, "ELF",
     "the firmware of --pil (default covpil-m4.elf next to\ncovrun)"},
    {"pil-corrupt", COV_CLI_VALUE, OPT_PIL_CORRUPT, "P",
     "test only: flip a bit in a fraction P of the serial\nframes of --pil"},
    {"key", COV_CLI_VALUE, COV_NODE_OPT_KEY, "FILE",
     "sign every message with the key in FILE (16 bytes,\nmode 0600; default: a fresh key "
     "for this run, in a\nprivate folder, removed at the end): README,\nAuthenticated messages"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covrun",
    .synopsis = "covrun CONFIG [--out DIR] [overrides] [--lcm-url URL] [--one-bus]\n"
                "       [--cpu N | --no-pin] [--logger PROG | --no-logger] [--force]\n"
                "       [--max-restarts N] [--run-id ID] [--drop F] [--quiet]\n"
                "       [--pil I [--pil-firmware ELF]]",
    .about = "Runs the experiment of CONFIG as the real system: the simulator node\n"
             "(covsim run), one agent process per drone (covagent --id I) and a logger\n"
             "(covlog), talking only over LCM. Writes DIR/log.lcm (all traffic),\n"
             "DIR/theta.ckpt and DIR/summary.txt. The overrides go to every process.\n",
    .opts = opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 a process failed, 2 bad input, 130 interrupted.\n",
};

int covrun_options(covrun_opts *o, int argc, char **argv)
{
    cov_error e;
    char *arg;
    memset(o, 0, sizeof *o);
    o->cpu = 0;
    o->logger = 1;
    o->max_restarts = 5;
    o->pil = -1;
    snprintf(o->every, sizeof o->every, "50");
    cov_node_default_opts(&o->node); /* --lcm-url and --drop are checked as the nodes check them */
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &o->ov);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        long l;
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (o->path)
                return cov_cli_error(&cli, "unexpected argument '%s'", arg);
            o->path = arg;
            break;
        case OPT_OUT:
            o->out = arg;
            break;
        case OPT_CPU:
            if (cov_cli_int(&cli, "--cpu", arg, 0, CPU_SETSIZE - 1, "a CPU number", &l))
                return 2;
            o->cpu = (int)l;
            break;
        case OPT_NO_PIN:
            o->cpu = -1;
            break;
        case OPT_LOGGER:
            o->logger_bin = arg;
            break;
        case OPT_NO_LOGGER:
            o->logger = 0;
            break;
        case OPT_FORCE:
            o->force = 1;
            break;
        case OPT_RESUME:
            o->resume = arg;
            break;
        case OPT_CHECKPOINT_EVERY:
            if (cov_cli_int(&cli, "--checkpoint-every", arg, 1, 100000000, "a positive count",
                            &l))
                return 2;
            snprintf(o->every, sizeof o->every, "%ld", l);
            break;
        case OPT_PIL:
            if (cov_cli_int(&cli, "--pil", arg, 0, 100000000, "a drone id", &o->pil))
                return 2;
            break;
        case OPT_PIL_FIRMWARE:
            o->pil_fw = arg;
            break;
        case OPT_PIL_CORRUPT: {
            char *end;
            double pc = strtod(arg, &end);
            if (*arg == '\0' || *end != '\0' || !(pc >= 0.0 && pc < 1.0))
                return cov_cli_error(&cli, "--pil-corrupt: '%s' is not a fraction in [0, 1)", arg);
            o->pil_corrupt = arg;
            break;
        }
        case OPT_MAX_RESTARTS:
            if (cov_cli_int(&cli, "--max-restarts", arg, 0, 16, "a count", &l))
                return 2;
            o->max_restarts = (int)l;
            break;
        case COV_NODE_OPT_QUIET:
            o->quiet = 1;
            break;
        case COV_NODE_OPT_ONE_BUS:
            o->one_bus = 1;
            break;
        case COV_NODE_OPT_RUN_ID:
            if (cov_node_take_opt(&o->node, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            o->fixed_run = arg;
            break;
        case COV_NODE_OPT_KEY: /* checked now: a bad key file refuses the run (exit 2) */
            if (cov_node_take_opt(&o->node, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            break;
        case COV_NODE_OPT_LCM_URL:
        case COV_NODE_OPT_DROP:
            if (cov_node_take_opt(&o->node, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            if (id == COV_NODE_OPT_DROP)
                o->drop = arg;
            break;
        }
    }
    if (o->pil == 0)
        return cov_cli_error(&cli, "--pil 0: drone 0 evaluates and writes the checkpoints, so "
                             "it stays on the host; choose another drone");
    if ((o->pil_fw || o->pil_corrupt) && o->pil < 0)
        return cov_cli_error(&cli, "--pil-firmware and --pil-corrupt need --pil I");
    if (o->resume) {
        if (o->out || o->force)
            return cov_cli_error(&cli, "--resume DIR continues in DIR: no --out, no --force");
        o->out = o->resume;
    }
    if (!o->path && !o->resume)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    int ost;
    if (o->out && !o->resume && (ost = cov_cli_out_dir(&cli, "--out", o->out)))
        return ost;
    return -1;
}
