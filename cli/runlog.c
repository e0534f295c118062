/* runlog.c: what the tangle program adds to every run it executes: the
 * run's lines on stderr, and the tuning variables of the environment. */
#include "cli.h"
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* On a terminal a progress line overwrites the one before. */
static void to_stderr(void *user, tg_log_kind kind, const char *line)
{
    const int tty = *(const int *)user;
    if (kind == TG_LOG_NOTE)
        fprintf(stderr, "%stangle: %s\n", tty ? "\n" : "", line);
    else
        fprintf(stderr, "%s%s%s", tty ? "\r" : "", line, tty && kind == TG_LOG_PROGRESS ? "   " : "\n");
    fflush(stderr);
}

void cli_attach(tg_run *run)
{
    static int tty;
    tty = isatty(STDERR_FILENO);
    tg_run_set_log(run, to_stderr, &tty, tty ? 0.5 : 0.0);
    static const char *const knobs[] = {"TG_SIMD", "TG_BLOCK_PAIRS", "TG_CUTS", "TG_LANES"};
    tg_sim_params p = tg_sim_params_default();
    for (size_t k = 0; k < sizeof knobs / sizeof knobs[0]; k++)
        tg_sim_params_tune(&p, knobs[k], getenv(knobs[k]));
    tg_sim_tune(tg_run_sim(run), &p);
}
