/* tangle render: a picture of the bed at a moment, the cut through its
 * axis coloured by settled layer (the paper's Figure 3), from the run's
 * snapshot nearest to that moment. */
#include "cli.h"
#include "viz.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage_render(void)
{
    fprintf(stderr,
            "usage: tangle render RUN_DIR (--time T | --since-open T) -o FILE.png|FILE.svg\n"
            "                     [--height PX] [--zmax Z] [--title TEXT]\n"
            "  --time T:       simulated seconds since the start of filling (as in\n"
            "                  snapshots.pvd; summary.txt's time_open_s is the opening)\n"
            "  --since-open T: seconds since the outlet opened (as in tangle plot)\n"
            "  the snapshot nearest to that moment is drawn (the run needs\n"
            "  run.snapshot_interval > 0)\n"
            "  --height:       picture height in pixels (default 900)\n"
            "  --zmax:         crop above this height, m above the outlet plane\n");
    return 2;
}

/* time_open_s from the last snapshot, for a run still going (no summary) */
static double open_from_snapshots(const char *rundir, const tg_snap_entry *e, int n)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", rundir, e[n - 1].file);
    tg_snap s;
    tg_error err;
    if (tg_snap_read(path, &s, &err) != TG_OK)
        return -1.0;
    double t = s.time_open;
    tg_snap_free(&s);
    return t;
}

/* A snapshot from before the opening has no layers yet (-1): take each
 * cluster's settled layer from RUN_DIR/clusters.csv (columns id, "shape",
 * x, y, z settled, layer, exit time), written at the end of the run.
 * Returns how many spheres got one. */
static int layers_from_clusters(const char *rundir, tg_snap *s)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/clusters.csv", rundir);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    int cap = 0, *layer = NULL;
    char line[1024];
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return 0;
    }
    while (fgets(line, sizeof line, f)) {
        char *p = line, *e;
        long id = strtol(p, &e, 10);
        if (e == p || *e != ',' || id < 0 || id > 100000000)
            continue;
        p = e + 1;
        if (*p == '"') { /* the shape spec, quoted: it has commas */
            p = strchr(p + 1, '"');
            if (!p) continue;
            p++;
        } else {
            p = strchr(p, ',');
            if (!p) continue;
        }
        for (int k = 0; k < 3 && p; k++) /* from the comma before x past y and z */
            p = strchr(p + 1, ',');
        if (!p)
            continue;
        long L = strtol(p + 1, &e, 10);
        if (e == p + 1)
            continue; /* never settled */
        if (id >= cap) {
            int nc = cap ? cap : 1024;
            while (nc <= id) nc *= 2;
            int *nl = realloc(layer, (size_t)nc * sizeof *nl);
            if (!nl) break;
            for (int k = cap; k < nc; k++) nl[k] = -1;
            layer = nl;
            cap = nc;
        }
        layer[id] = (int)L;
    }
    fclose(f);
    int got = 0;
    for (int i = 0; i < s->n; i++)
        if (s->cluster[i] >= 0 && s->cluster[i] < cap && layer[s->cluster[i]] >= 0) {
            s->layer[i] = layer[s->cluster[i]];
            got++;
        }
    free(layer);
    return got;
}

int cmd_render(int argc, char **argv)
{
    const char *rundir = NULL, *out = NULL, *title = NULL, *tv = NULL, *hv = NULL, *zv = NULL, *a;
    double t = 0.0, zmax = 0.0;
    int height = 900, since_open = 0;
    if (argc == 0)
        return usage_render();
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-o")) {
            if (!cli_value("render", argc, argv, &i, "the picture's file name", &out)) return 2;
        } else if (!strcmp(argv[i], "--time") || !strcmp(argv[i], "--since-open")) {
            if (tv) {
                fprintf(stderr, "tangle render: give one moment: --time or --since-open, once\n");
                return 2;
            }
            since_open = !strcmp(argv[i], "--since-open");
            if (!(a = cli_value("render", argc, argv, &i, "a time in seconds", &tv)) ||
                cli_parse_double(argv[i - 1], a, &t))
                return 2;
        } else if (!strcmp(argv[i], "--height")) {
            if (!(a = cli_value("render", argc, argv, &i, "a height in pixels", &hv)) ||
                cli_parse_int("--height", a, 64, 20000, &height))
                return 2;
        } else if (!strcmp(argv[i], "--zmax")) {
            if (!(a = cli_value("render", argc, argv, &i, "a height in m", &zv)) ||
                cli_parse_double("--zmax", a, &zmax))
                return 2;
            if (!(zmax > 0.0)) {
                fprintf(stderr, "tangle render: --zmax must be > 0 m (above the outlet plane), got %s\n", a);
                return 2;
            }
        } else if (!strcmp(argv[i], "--title")) {
            if (!cli_value("render", argc, argv, &i, "a title", &title)) return 2;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle render: unknown option %s (options: --time, --since-open, -o, --height, "
                            "--zmax, --title)\n", argv[i]);
            return 2;
        } else if (rundir) {
            fprintf(stderr, "tangle render: one run folder at a time (got %s and %s)\n", rundir, argv[i]);
            return 2;
        } else {
            rundir = argv[i];
        }
    }
    if (!rundir) {
        fprintf(stderr, "tangle render: no run folder given\n");
        return 2;
    }
    if (!tv) {
        fprintf(stderr, "tangle render: no moment given; give --time T or --since-open T\n");
        return 2;
    }
    if (!out) {
        fprintf(stderr, "tangle render: no picture to write; give -o FILE.png or FILE.svg\n");
        return 2;
    }
    if (cli_check_output("render", out))
        return 2;
    tg_error err = {0};
    tg_snap_entry *e;
    int n;
    if (tg_snap_list(rundir, &e, &n, &err) != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 2;
    }
    double t_open = tg_plot_time_open(rundir);
    if (t_open < 0.0)
        t_open = open_from_snapshots(rundir, e, n);
    double want = t;
    if (since_open) {
        if (t_open < 0.0) {
            fprintf(stderr, "tangle: %s: the outlet has not opened in the snapshots so far; "
                            "use --time (simulated time)\n", rundir);
            free(e);
            return 2;
        }
        want = t_open + t;
    }
    int best = 0;
    for (int k = 1; k < n; k++)
        if (fabs(e[k].time - want) < fabs(e[best].time - want))
            best = k;
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", rundir, e[best].file);
    double got = e[best].time;
    free(e);
    tg_snap s;
    if (tg_snap_read(path, &s, &err) != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 1;
    }
    tg_profile v, *vp = &v;
    if (tg_vessel_read(rundir, &v, &err) != TG_OK) {
        fprintf(stderr, "tangle: warning: %s; drawing without the vessel\n", err.msg);
        vp = NULL;
    }
    char label[256], head[512];
    tg_plot_run_label(rundir, label, sizeof label);
    if (s.time_open >= 0.0) {
        snprintf(head, sizeof head, "%s   t = %.2f s after opening", label, s.time - s.time_open);
    } else {
        int from_csv = layers_from_clusters(rundir, &s) > 0;
        snprintf(head, sizeof head, "%s   t = %.2f s, %s", label, s.time,
                 t_open >= 0.0 ? (from_csv ? "before opening (layers as settled)" : "before opening")
                               : "outlet shut");
    }
    if (fabs(got - want) > 1e-9)
        fprintf(stderr, "tangle: nearest snapshot is at simulated t = %.4f s (asked %.4f s)\n", got,
                want);
    tg_status st = tg_render_bed(&s, vp, title ? title : head, height, zmax, out, NULL, &err);
    tg_snap_free(&s);
    if (st != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return st == TG_EINPUT ? 2 : 1;
    }
    fprintf(stderr, "tangle: wrote %s (%s)\n", out, path);
    return 0;
}
