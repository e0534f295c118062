/* tangle: the command-line program. Each command is a row of the table at
 * the bottom: name, handler, one-line help. */
#include "tangle.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage_shape(void)
{
    fprintf(stderr, "usage: tangle shape SHAPE [--radius R] [--density RHO] [--vtk FILE]\n"
                    "  SHAPE: sphere | rod(n) | u(a:b,beta_deg) | z(a:b,theta_deg) | file:PATH\n"
                    "  defaults: --radius 0.015 (m), --density 1760 (kg/m^3)\n");
    return 2;
}

static int parse_double(const char *opt, const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    if (end == s || *end != '\0') {
        fprintf(stderr, "tangle: %s expects a number, got '%s'\n", opt, s);
        return -1;
    }
    return 0;
}

static int cmd_shape(int argc, char **argv)
{
    const char *spec = NULL, *vtk = NULL;
    double radius = 0.015, density = 1760.0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--radius") && i + 1 < argc) {
            if (parse_double("--radius", argv[++i], &radius)) return 2;
        } else if (!strcmp(argv[i], "--density") && i + 1 < argc) {
            if (parse_double("--density", argv[++i], &density)) return 2;
        } else if (!strcmp(argv[i], "--vtk") && i + 1 < argc) {
            vtk = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1] == '-') {
            fprintf(stderr, "tangle shape: unknown option %s\n", argv[i]);
            return usage_shape();
        } else if (!spec) {
            spec = argv[i];
        } else {
            return usage_shape();
        }
    }
    if (!spec)
        return usage_shape();
    tg_shape *s;
    tg_error err = {0};
    if (tg_shape_create(spec, radius, density, &s, &err) != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 2;
    }
    printf("shape %s\n", s->name);
    printf("spheres %d\n", s->n);
    printf("density_kgm3 %.9g\n", s->density);
    printf("mass_kg %.9g\n", s->mass);
    printf("volume_m3 %.9g\n", s->volume);
    printf("com_m %.9g %.9g %.9g\n", s->com_input[0], s->com_input[1], s->com_input[2]);
    printf("principal_moments_kgm2 %.9g %.9g %.9g\n", s->inertia[0], s->inertia[1], s->inertia[2]);
    for (int a = 0; a < 3; a++)
        printf("principal_axis_%d %.9g %.9g %.9g\n", a + 1, s->axes[3 * a], s->axes[3 * a + 1],
               s->axes[3 * a + 2]);
    printf("mass_rel_error %.3g\n", s->rel_error);
    printf("bounding_radius_m %.9g\n", s->bound_radius);
    for (int k = 0; k < s->n; k++)
        printf("sphere_body_m %d %.9g %.9g %.9g %.9g\n", k + 1, s->pos[3 * k], s->pos[3 * k + 1],
               s->pos[3 * k + 2], s->rad[k]);
    int rc = 0;
    if (vtk) {
        if (tg_shape_write_vtk(s, vtk, &err) != TG_OK) {
            fprintf(stderr, "tangle: %s\n", err.msg);
            rc = 1;
        }
    }
    tg_shape_free(s);
    return rc;
}

static int usage_run(void)
{
    fprintf(stderr, "usage: tangle run CASE.ini [-o DIR] [--set section.key=value]... [--check]\n"
                    "  CASE.ini: a case file, or 'quick' for the embedded default case\n"
                    "  -o DIR:   output folder (default out/NAME)\n"
                    "  --check:  validate the case only, write nothing\n");
    return 2;
}

static int cmd_run(int argc, char **argv)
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

static int cmd_keys(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    tg_case_print_keys(stdout);
    return 0;
}

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *help;
} command;

static const command commands[] = {
    {"run", cmd_run, "run a case: fill, settle, discharge"},
    {"shape", cmd_shape, "print a cluster's mass properties and sphere centres"},
    {"keys", cmd_keys, "list every case-file key with its default and range"},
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
