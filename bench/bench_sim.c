/* covbench sim: the simulator core's env steps per second. */
#include <stdint.h>
#include <stdio.h>

#include "bench.h"
#include "cov/cli.h"
#include "cov/sim.h"

/* sim: env steps per second (cov_step + cov_look on random joint actions) for
 * 2 drones on the paper's 7x7x4 grid with foi-0 at 30 degrees, one core. */
int cov_bench_sim(int argc, char **argv)
{
    static const cov_cli_spec spec = {
        .prog = "covbench sim",
        .synopsis = "covbench sim",
        .about = "Env steps per second (cov_step + cov_look on random joint actions) for 2\n"
                 "drones on the paper's 7x7x4 grid with foi-0 at 30 degrees, one core.\n",
        .footer = "Exit status: 0 ok, 1 the benchmark failed, 2 bad input.\n",
    };
    cov_cli cli;
    char *arg;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        return cov_cli_error(&cli, "unexpected argument '%s'", arg);
    }
    static const char *foi0[7] = {"0000000", "0010000", "0011110", "0011110",
                                  "0000010", "0000000", "0000000"};
    uint8_t foi[49];
    for (int x = 0; x < 7; x++)
        for (int y = 0; y < 7; y++)
            foi[x * 7 + y] = (uint8_t)(foi0[x][y] == '1');
    static cov_world w;
    if (cov_world_init(&w, 7, 7, 4, 2, 30.0, foi, COV_DEFAULT_MAX_STEPS) != COV_OK) {
        fprintf(stderr, "covbench sim: world setup failed\n");
        return 1;
    }
    cov_rng rng;
    cov_rng_seed(&rng, 42, COV_STREAM_STARTS);
    cov_state s;
    cov_reset(&w, &s, &rng);
    enum { REPEATS = 9, STEPS = 2000000 };
    double rate[REPEATS];
    long successes = 0;
    for (int r = 0; r < REPEATS; r++) {
        int64_t t0 = cov_bench_now_ns();
        for (int k = 0; k < STEPS; k++) {
            uint32_t a = cov_rng_next(&rng);
            uint8_t act[2] = {(uint8_t)(a % 6u), (uint8_t)((a >> 8) % 6u)};
            cov_view v;
            cov_step(&w, &s, act);
            cov_look(&w, &s, &v);
            successes += v.success;
        }
        int64_t t1 = cov_bench_now_ns();
        rate[r] = (double)STEPS / ((double)(t1 - t0) * 1e-9);
    }
    printf("sim_steps_per_s: %.0f\n", cov_median(rate, REPEATS));
    printf("sim_repeats: %d\n", REPEATS);
    printf("sim_steps_per_repeat: %d\n", STEPS);
    printf("sim_random_walk_successes: %ld\n", successes);
    return 0;
}
