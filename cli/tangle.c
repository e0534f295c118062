/* tangle: the command-line program. Each command is a row of the table
 * below (name, handler, one-line help) and lives in its own cli/cmd_*.c. */
#include "cli.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_parse_double(const char *opt, const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    if (end == s || *end != '\0') {
        fprintf(stderr, "tangle: %s expects a number, got '%s'\n", opt, s);
        return -1;
    }
    return 0;
}

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *help;
} command;

static const command commands[] = {
    {"run", cmd_run, "run a case: fill, settle, discharge"},
    {"resume", cmd_resume, "carry on a run from its checkpoint"},
    {"shape", cmd_shape, "print a cluster's mass properties and sphere centres"},
    {"keys", cmd_keys, "list every case-file key with its default and range"},
    {"plot", cmd_plot, "plot resident clusters and discharge rate of runs (PNG, SVG)"},
    {"render", cmd_render, "picture of the bed's cut at a time, coloured by layer"},
    {"study", cmd_study, "run a study file's runs in turn, resuming where it was cut off"},
    {"entangle", cmd_entangle, "entanglement of a run's snapshot or checkpoint (docs/model.md)"},
};

int main(int argc, char **argv)
{
    size_t nc = sizeof commands / sizeof commands[0];
    if (argc >= 2 && (!strcmp(argv[1], "--version") || !strcmp(argv[1], "version"))) {
        printf("tangle %s\n", TG_VERSION);
        return 0;
    }
    if (argc >= 2)
        for (size_t k = 0; k < nc; k++)
            if (!strcmp(argv[1], commands[k].name))
                return commands[k].run(argc - 2, argv + 2);
    fprintf(stderr, "usage: tangle COMMAND [ARGS]\n\ncommands:\n");
    for (size_t k = 0; k < nc; k++)
        fprintf(stderr, "  %-8s %s\n", commands[k].name, commands[k].help);
    return 2;
}

