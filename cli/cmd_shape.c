/* tangle shape: a cluster's mass properties, sphere centres and pictures. */
#include "cli.h"
#include "viz.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage_shape(void)
{
    fprintf(stderr, "usage: tangle shape SHAPE [--radius R] [--density RHO] [--vtk FILE]\n"
                    "                   [--png FILE] [--size PX]\n"
                    "  SHAPE: sphere | rod(n) | u(a:b,beta_deg) | z(a:b,theta_deg) | file:PATH\n"
                    "  defaults: --radius 0.015 (m), --density 1760 (kg/m^3)\n"
                    "  --png FILE: a picture of the cluster (.png, or .svg by the name);\n"
                    "              --size: its side in pixels (default 480)\n");
    return 2;
}

int cmd_shape(int argc, char **argv)
{
    const char *spec = NULL, *vtk = NULL, *png = NULL, *rv = NULL, *dv = NULL, *sv = NULL, *a;
    double radius = 0.015, density = 1760.0;
    int size = 480;
    if (argc == 0)
        return usage_shape();
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--radius")) {
            if (!(a = cli_value("shape", argc, argv, &i, "a radius in m", &rv)) ||
                cli_parse_double("--radius", a, &radius))
                return 2;
        } else if (!strcmp(argv[i], "--density")) {
            if (!(a = cli_value("shape", argc, argv, &i, "a density in kg/m^3", &dv)) ||
                cli_parse_double("--density", a, &density))
                return 2;
        } else if (!strcmp(argv[i], "--vtk")) {
            if (!cli_value("shape", argc, argv, &i, "a file name", &vtk)) return 2;
        } else if (!strcmp(argv[i], "--png")) {
            if (!cli_value("shape", argc, argv, &i, "a file name", &png)) return 2;
        } else if (!strcmp(argv[i], "--size")) {
            /* the range tg_render_shape draws */
            if (!(a = cli_value("shape", argc, argv, &i, "a size in pixels", &sv)) ||
                cli_parse_int("--size", a, 64, 8000, &size))
                return 2;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle shape: unknown option %s (options: --radius, --density, --vtk, --png, --size)\n",
                    argv[i]);
            return 2;
        } else if (spec) {
            fprintf(stderr, "tangle shape: one shape at a time (got %s and %s)\n", spec, argv[i]);
            return 2;
        } else {
            spec = argv[i];
        }
    }
    if (!spec) {
        fprintf(stderr, "tangle shape: no shape given\n");
        return 2;
    }
    if ((vtk && cli_check_output("shape", vtk)) || (png && cli_check_output("shape", png)))
        return 2;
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
    if (png) {
        tg_status st = tg_render_shape(s, size, png, &err);
        if (st != TG_OK) {
            fprintf(stderr, "tangle: %s\n", err.msg);
            rc = st == TG_EINPUT ? 2 : 1;
        }
    }
    tg_shape_free(s);
    return rc;
}

