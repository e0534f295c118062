/* tangle run, tangle keys: run or check a case; list the case keys. */
#include "cli.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage_run(void)
{
    fprintf(stderr, "usage: tangle run CASE.ini [-o DIR] [--set section.key=value]... [--check]\n"
                    "  CASE.ini: a case file, or 'quick' for the embedded default case\n"
                    "  -o DIR:   output folder (default out/NAME)\n"
                    "  --check:  validate the case only, write nothing\n");
    return 2;
}

int cmd_run(int argc, char **argv)
{
    const char *path = NULL, *outdir = NULL;
    int check = 0, nset = 0;
    char **sets = calloc((size_t)argc + 1, sizeof *sets);
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-o") && i + 1 < argc) outdir = argv[++i];
        else if (!strcmp(argv[i], "--set") && i + 1 < argc) sets[nset++] = argv[++i];
        else if (!strcmp(argv[i], "--check")) check = 1;
        else if (argv[i][0] == '-') { fprintf(stderr, "tangle run: unknown option %s\n", argv[i]); free(sets); return usage_run(); }
        else if (!path) path = argv[i];
        else { free(sets); return usage_run(); }
    }
    if (!path) { free(sets); return usage_run(); }
    tg_case c;
    tg_error err = {0};
    tg_status st = tg_case_load(strcmp(path, "quick") ? path : NULL, nset, sets, &c, &err);
    free(sets);
    if (st != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 2;
    }
    if (check) {
        printf("%s: ok (%d clusters of %d shape%s, %.3g s)\n", c.path, c.count, c.nshapes,
               c.nshapes > 1 ? "s" : "", c.end_time);
        return 0;
    }
    char def[1200];
    if (!outdir) {
        snprintf(def, sizeof def, "out/%s", c.name);
        outdir = def;
    }
    tg_run *run;
    if ((st = tg_run_create(&c, outdir, &run, &err)) != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return st == TG_EINPUT ? 2 : 1;
    }
    st = tg_run_execute(run, 0.0, &err);
    if (st != TG_OK)
        fprintf(stderr, "tangle: %s\n", err.msg);
    else
        fprintf(stderr, "tangle: results in %s (summary.txt, timeseries.csv, clusters.csv)\n", outdir);
    tg_run_free(run);
    return st == TG_OK ? 0 : (st == TG_EINPUT ? 2 : 1);
}


int cmd_keys(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    tg_case_print_keys(stdout);
    return 0;
}
