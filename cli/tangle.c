/* tangle: the command-line program. Each command is a row of the table
 * below (name, handler, one-line help) and lives in its own cli/cmd_*.c. */
#include "cli.h"
#ifdef TG_MPI
#include <mpi.h>
#endif
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int cli_parse_double(const char *opt, const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(*out)) {
        fprintf(stderr, "tangle: %s expects a number, got '%s'\n", opt, s);
        return -1;
    }
    return 0;
}

int cli_parse_int(const char *opt, const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
        fprintf(stderr, "tangle: %s expects a whole number in [%d, %d], got '%s'\n", opt, lo, hi, s);
        return -1;
    }
    *out = (int)v;
    return 0;
}

const char *cli_value(const char *cmd, int argc, char **argv, int *i, const char *what, const char **once)
{
    /* no value starts with "--": that is the next option, the value forgotten */
    if (*i + 1 >= argc || !strncmp(argv[*i + 1], "--", 2)) {
        fprintf(stderr, "tangle %s: %s needs %s after it\n", cmd, argv[*i], what);
        return NULL;
    }
    if (once && *once) {
        fprintf(stderr, "tangle %s: %s given twice (%s, then %s)\n", cmd, argv[*i], *once, argv[*i + 1]);
        return NULL;
    }
    const char *v = argv[++*i];
    if (once)
        *once = v;
    return v;
}

int cli_check_output(const char *cmd, const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        fprintf(stderr, "tangle %s: %s is a folder; give a file name\n", cmd, path);
        return -1;
    }
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else
        snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "tangle %s: cannot write %s: there is no folder %s\n", cmd, path, dir);
        return -1;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        fprintf(stderr, "tangle %s: cannot write %s: %s\n", cmd, path, strerror(errno));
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
    {"gather", cmd_gather, "gather a study's runs into results.csv, groups.csv and its figures"},
    {"entangle", cmd_entangle, "entanglement of a run's snapshot or checkpoint (docs/model.md)"},
};

/* Under LeakSanitizer: fontconfig (which cairo's text uses, in plot,
 * render, study and gather) keeps its parsed configuration for the life of
 * the process and frees it only in FcFini, which cairo never calls; those
 * blocks are not ours (tests/test_plot.c says the same for its process). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libfontconfig.so\n"; }

/* The program's ranks: made once in main (the MPI build), read by the
 * commands through cli_comm. */
static tg_comm *world = NULL;
tg_comm *cli_comm(void) { return world; }
int cli_speaks(void) { return tg_comm_rank(world) == 0; }

int cli_agree(int bad)
{
#ifdef TG_MPI
    if (world) {
        int any = bad != 0;
        MPI_Allreduce(MPI_IN_PLACE, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
        return any;
    }
#endif
    return bad != 0;
}

static int dispatch(int argc, char **argv);

int main(int argc, char **argv)
{
#ifdef TG_MPI
    MPI_Init(&argc, &argv);
    world = tg_comm_world();
    if (tg_comm_size(world) == 1) { /* one rank is one process: the plain path */
        tg_comm_free(world);
        world = NULL;
    }
    const int rc = dispatch(argc, argv);
    tg_comm_free(world);
    MPI_Finalize();
    return rc;
#else
    return dispatch(argc, argv);
#endif
}

static int dispatch(int argc, char **argv)
{
    size_t nc = sizeof commands / sizeof commands[0];
    if (argc >= 2 && (!strcmp(argv[1], "--version") || !strcmp(argv[1], "version"))) {
        printf("tangle %s\n", TG_VERSION);
        return 0;
    }
    if (argc >= 2)
        for (size_t k = 0; k < nc; k++)
            if (!strcmp(argv[1], commands[k].name)) {
                /* on ranks, only a run is spread over them: any other
                 * command would run once per rank, over the same files */
                if (world && commands[k].run != cmd_run && commands[k].run != cmd_resume) {
                    if (cli_speaks())
                        fprintf(stderr, "tangle %s: runs in one process, not on %d MPI ranks "
                                        "(only tangle run and tangle resume use ranks)\n",
                                argv[1], tg_comm_size(world));
                    return 2;
                }
                return commands[k].run(argc - 2, argv + 2);
            }
    int help = argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help"));
    if (argc >= 2 && !help)
        fprintf(stderr, "tangle: unknown command '%s'\n", argv[1]);
    fprintf(help ? stdout : stderr, "usage: tangle COMMAND [ARGS]\n\ncommands:\n");
    for (size_t k = 0; k < nc; k++)
        fprintf(help ? stdout : stderr, "  %-8s %s\n", commands[k].name, commands[k].help);
    return help ? 0 : 2;
}

