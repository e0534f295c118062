/* tangle entangle: the entanglement measure (docs/model.md) of a run's
 * snapshot or checkpoint, as "key value" lines. */
#include "cli.h"
#include "viz.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage(void)
{
    fprintf(stderr, "usage: tangle entangle RUN_DIR [--time T | --checkpoint]\n"
                    "  --time T:      the snapshot nearest to simulated time T (s)\n"
                    "  --checkpoint:  the state in RUN_DIR/checkpoint.bin\n"
                    "  neither:       the settled bed (the snapshot taken when the outlet opened)\n");
    return 2;
}

static void print_stats(const char *source, double time, double t_open, const tg_entangle_stats *s)
{
    printf("source %s\ntime_s %.6f\n", source, time);
    if (t_open >= 0.0)
        printf("time_open_s %.6f\n", t_open);
    else
        printf("time_open_s - (the outlet had not opened)\n");
    printf("clusters %d\nresident %d\nentangled_pairs %ld\nentangled_mean %.6g\nentangled_fraction %.6g\n",
           s->clusters, s->resident, s->pairs, s->mean, s->fraction);
}

/* The run's shapes: from its case.ini, else from the shapes and element
 * radius that summary.txt names (runs written before case.ini). */
static int load_shapes(const char *dir, tg_shape **shapes, int *n)
{
    char path[2048];
    tg_case c;
    tg_error err = {0};
    snprintf(path, sizeof path, "%s/case.ini", dir);
    FILE *f = fopen(path, "r");
    if (f) {
        fclose(f);
        if (tg_case_load(path, 0, NULL, &c, &err) != TG_OK) {
            fprintf(stderr, "tangle entangle: %s\n", err.msg);
            return -1;
        }
    } else {
        snprintf(path, sizeof path, "%s/summary.txt", dir);
        f = fopen(path, "r");
        if (!f) {
            fprintf(stderr, "tangle entangle: %s has neither case.ini nor summary.txt: not a run folder\n", dir);
            return -1;
        }
        char line[2048], shapes[2048] = "", radius[64] = "";
        while (fgets(line, sizeof line, f)) {
            line[strcspn(line, "\n")] = '\0';
            if (!strncmp(line, "shapes ", 7)) snprintf(shapes, sizeof shapes, "%s", line + 7);
            if (!strncmp(line, "element_radius_m ", 17)) snprintf(radius, sizeof radius, "%s", line + 17);
        }
        fclose(f);
        char set_s[2100], set_r[100], *sets[2] = {set_s, set_r};
        snprintf(set_s, sizeof set_s, "particles.shapes=%s", shapes);
        snprintf(set_r, sizeof set_r, "particles.radius=%s", radius);
        if (!shapes[0] || !radius[0] || tg_case_load(NULL, 2, sets, &c, &err) != TG_OK) {
            fprintf(stderr, "tangle entangle: %s: no usable shapes and element_radius_m lines%s%s\n", path,
                    err.msg[0] ? ": " : "", err.msg);
            return -1;
        }
    }
    *n = 0;
    for (int k = 0; k < c.nshapes; k++) {
        if (tg_shape_create(c.shape[k], c.radius, c.particle.density, &shapes[k], &err) != TG_OK) {
            fprintf(stderr, "tangle entangle: %s\n", err.msg);
            for (int j = 0; j < k; j++)
                tg_shape_free(shapes[j]);
            return -1;
        }
        (*n)++;
    }
    return 0;
}

static int from_snapshot(const char *dir, int have_time, double time)
{
    tg_snap_entry *list = NULL;
    int ns = 0;
    tg_error err = {0};
    if (tg_snap_list(dir, &list, &ns, &err) != TG_OK || ns == 0) {
        fprintf(stderr, "tangle entangle: %s: %s\n", dir, ns == 0 && !err.msg[0] ? "no snapshots" : err.msg);
        free(list);
        return 2;
    }
    /* the nearest to the time asked for; without one, the settled bed:
     * the first snapshot at or after the opening */
    int pick = -1;
    if (have_time) {
        for (int k = 0; k < ns; k++)
            if (pick < 0 || fabs(list[k].time - time) < fabs(list[pick].time - time))
                pick = k;
    } else {
        double t_open = tg_plot_time_open(dir);
        for (int k = 0; k < ns && pick < 0 && t_open >= 0.0; k++)
            if (list[k].time >= t_open - 1e-9)
                pick = k;
        if (pick < 0) {
            tg_snap probe;
            for (int k = 0; k < ns && pick < 0; k++) {
                char p[2400];
                snprintf(p, sizeof p, "%s/%s", dir, list[k].file);
                if (tg_snap_read(p, &probe, &err) == TG_OK) {
                    if (probe.time_open >= 0.0 && list[k].time >= probe.time_open - 1e-9)
                        pick = k;
                    tg_snap_free(&probe);
                }
            }
        }
        if (pick < 0) {
            fprintf(stderr, "tangle entangle: %s: no snapshot of the settled bed (the outlet has not "
                            "opened); give --time T or --checkpoint\n", dir);
            free(list);
            return 2;
        }
    }
    char path[2400];
    snprintf(path, sizeof path, "%s/%s", dir, list[pick].file);
    free(list);
    tg_snap snap;
    if (tg_snap_read(path, &snap, &err) != TG_OK) {
        fprintf(stderr, "tangle entangle: %s\n", err.msg);
        return 2;
    }
    tg_shape *shapes[TG_MAX_SHAPES];
    int nsh = 0, rc = 2;
    int *first = malloc((size_t)(snap.n + 1) * sizeof *first), *shape_of = malloc((size_t)(snap.n + 1) * sizeof *shape_of);
    if (!first || !shape_of) {
        fprintf(stderr, "tangle entangle: out of memory\n");
        goto done;
    }
    if (load_shapes(dir, shapes, &nsh))
        goto done_shapes;
    /* a cluster's spheres are consecutive, in its shape's order */
    int nc = 0;
    for (int i = 0; i < snap.n;) {
        int s = snap.shape[i];
        if (s < 0 || s >= nsh || i + shapes[s]->n > snap.n) {
            fprintf(stderr, "tangle entangle: %s: sphere %d has shape %d, which the run's case does not have\n",
                    path, i, s);
            goto done_shapes;
        }
        first[nc] = i;
        shape_of[nc++] = s;
        i += shapes[s]->n;
    }
    tg_entangle_stats st;
    double *x = snap.pos;
    if (tg_entangle_measure(nsh, shapes, nc, shape_of, first, x, NULL, &st, &err) != TG_OK) {
        fprintf(stderr, "tangle entangle: %s\n", err.msg);
        rc = 1;
    } else {
        print_stats(path, snap.time, snap.time_open, &st);
        rc = 0;
    }
done_shapes:
    for (int k = 0; k < nsh; k++)
        tg_shape_free(shapes[k]);
done:
    free(first);
    free(shape_of);
    tg_snap_free(&snap);
    return rc;
}

static int from_checkpoint(const char *dir)
{
    tg_run *run;
    tg_error err = {0};
    if (tg_run_resume(dir, &run, &err) != TG_OK) {
        fprintf(stderr, "tangle entangle: %s\n", err.msg);
        return 2;
    }
    tg_entangle_stats st;
    int rc = 0;
    if (tg_run_entanglement(run, &st, &err) != TG_OK) {
        fprintf(stderr, "tangle entangle: %s\n", err.msg);
        rc = 1;
    } else {
        char src[2100];
        tg_run_counts k;
        tg_run_get_counts(run, &k);
        snprintf(src, sizeof src, "%s/checkpoint.bin", dir);
        print_stats(src, tg_sim_time(tg_run_sim(run)), k.t_open, &st);
    }
    tg_run_free(run);
    return rc;
}

int cmd_entangle(int argc, char **argv)
{
    const char *dir = NULL, *tv = NULL;
    int have_time = 0, ckpt = 0;
    double time = 0.0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--time")) {
            const char *v = cli_value("entangle", argc, argv, &i, "a time in seconds", &tv);
            if (!v || cli_parse_double("--time", v, &time))
                return 2;
            have_time = 1;
        } else if (!strcmp(argv[i], "--checkpoint")) {
            ckpt = 1;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle entangle: unknown option %s\n", argv[i]);
            return usage();
        } else if (!dir) {
            dir = argv[i];
        } else {
            return usage();
        }
    }
    if (!dir || (ckpt && have_time))
        return usage();
    return ckpt ? from_checkpoint(dir) : from_snapshot(dir, have_time, time);
}
