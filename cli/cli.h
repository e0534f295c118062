/* cli.h: the commands of the tangle program, one file each. */
#ifndef TG_CLI_H
#define TG_CLI_H
#include "tangle.h"

/* Each takes the arguments after its name and returns the exit status:
 * 0 done, 1 failed while running, 2 bad input. */
int cmd_shape(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_keys(int argc, char **argv);
int cmd_resume(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_entangle(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_gather(int argc, char **argv);
/* These say what is wrong on stderr, in one line, and return -1 or NULL. */
int cli_parse_double(const char *opt, const char *s, double *out); /* finite */
int cli_parse_int(const char *opt, const char *s, int lo, int hi, int *out);
/* The value after option argv[*i] (*i moves on to it); what: what it should
 * be, for the message when it is missing. once: NULL for an option that may
 * be repeated, else where the value is kept, and a second one refused. */
const char *cli_value(const char *cmd, int argc, char **argv, int *i, const char *what, const char **once);
/* A picture or file that -o names can be written: not a folder, in a
 * folder that exists and can be written in. */
int cli_check_output(const char *cmd, const char *path);
/* Before a run is executed: its progress lines and notes go to stderr, and
 * the variables TG_SIMD, TG_BLOCK_PAIRS, TG_CUTS and TG_LANES of the
 * environment tune it (tg_sim_params_tune). */
void cli_attach(tg_run *run);
/* The ranks the program runs on (the MPI build under mpirun), or NULL:
 * tangle run and tangle resume spread their run over them, and rank 0
 * alone writes and speaks. */
tg_comm *cli_comm(void);
/* 1 on the rank that speaks (rank 0, or the one process). */
int cli_speaks(void);
/* 1 on every rank if bad is non-zero on any (before a run is spread over
 * them, so that none waits for one that gave up). */
int cli_agree(int bad);
#endif
