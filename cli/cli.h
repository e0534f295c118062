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
int cli_parse_double(const char *opt, const char *s, double *out);
#endif
