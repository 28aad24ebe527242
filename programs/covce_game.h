/* covce's input: one stage game as text (covce.c's usage), parsed apart from
 * the program so that the fuzz target (tests/fuzz/fuzz_covce.c) runs the
 * very parser covce does. */
#ifndef COVCE_GAME_H
#define COVCE_GAME_H

#include <stddef.h>
#include <stdio.h>

/* Parses text (len bytes, text[len] == '\0'; the bytes are modified while
 * parsing and restored): the number of drones n (1 .. COV_MAX_DRONES), then
 * the n * 6^n payoffs. 0 with *n, *need = n * 6^n and *payoff (malloc'd,
 * *need entries, the caller frees) set; -1 after writing the one-line reason
 * to err (and *payoff NULL). */
int covce_parse_game(char *text, size_t len, FILE *err, int *n, long *need, double **payoff);

#endif
