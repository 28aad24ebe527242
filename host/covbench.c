/* covbench: the project's one benchmark program. Benchmarks, not tests: they
 * print figures (medians over repeats) as `name: value` lines. */
#define _POSIX_C_SOURCE 200809L
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cov/sim.h"

int64_t cov_bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double cov_bench_median(double *v, size_t n)
{
    if (n == 0)
        return 0.0;
    qsort(v, n, sizeof v[0], cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* sim: env steps per second (cov_step + cov_look on random joint actions) for
 * 2 drones on the paper's 7x7x4 grid with foi-0 at 30 degrees, one core. */
int cov_bench_sim(int argc, char **argv)
{
    (void)argc;
    (void)argv;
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
    printf("sim_steps_per_s: %.0f\n", cov_bench_median(rate, REPEATS));
    printf("sim_repeats: %d\n", REPEATS);
    printf("sim_steps_per_repeat: %d\n", STEPS);
    printf("sim_random_walk_successes: %ld\n", successes);
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: covbench SUBCOMMAND\n"
            "Prints benchmark figures as `name: value` lines (medians of repeats).\n"
            "  sim   env steps per second, 2 drones on 7x7x4 (sim_steps_per_s)\n"
            "  ce    correlated-equilibrium solve, own LP vs GLPK, and a whole decision\n"
            "  lcm   env steps per second over LCM (3 processes, private network\n"
            "        namespace: needs root), experiment 1 against covtrain and Python\n");
}

int main(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!strcmp(argv[1], "sim"))
        return cov_bench_sim(argc - 1, argv + 1);
    if (!strcmp(argv[1], "ce"))
        return cov_bench_ce(argc - 1, argv + 1);
    if (!strcmp(argv[1], "lcm"))
        return cov_bench_lcm(argc - 1, argv + 1);
    fprintf(stderr, "covbench: unknown subcommand '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
