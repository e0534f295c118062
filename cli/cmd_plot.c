/* tangle plot: resident clusters and discharge rate against time since the
 * outlet opened, for one run folder or several overlaid (the paper's
 * Figures 4-7), as a PNG or SVG picture. */
#include "cli.h"
#include "viz.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage_plot(void)
{
    fprintf(stderr,
            "usage: tangle plot RUN_DIR... -o FILE.png|FILE.svg [--window S] [--size WxH]\n"
            "                   [--title TEXT] [--label TEXT]...\n"
            "  RUN_DIR:  folders written by tangle run (timeseries.csv, summary.txt)\n"
            "  --window: the rate is the discharged count's change over a centred window of\n"
            "            S seconds (default 0.5); 0 plots the time series' own rate\n"
            "  --size:   picture size in pixels (default 1400x560)\n"
            "  --label:  legend text of the next run in order (default: its shapes and\n"
            "            outlet from summary.txt, else the folder's name)\n");
    return 2;
}

int cmd_plot(int argc, char **argv)
{
    const char *out = NULL, *title = NULL;
    double window = 0.5;
    int width = 1400, height = 560, nrun = 0, nlab = 0;
    char **runs = calloc((size_t)argc + 1, sizeof *runs);
    char **labels = calloc((size_t)argc + 1, sizeof *labels);
    if (!runs || !labels) {
        free(runs);
        free(labels);
        fprintf(stderr, "tangle: out of memory\n");
        return 1;
    }
    if (argc == 0) {
        free(runs);
        free(labels);
        return usage_plot();
    }
    const char *wv = NULL, *sv = NULL, *v;
    int bad = 0;
    for (int i = 0; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "-o")) {
            bad = !cli_value("plot", argc, argv, &i, "the picture's file name", &out);
        } else if (!strcmp(argv[i], "--window")) {
            if (!(v = cli_value("plot", argc, argv, &i, "a number of seconds", &wv)) ||
                cli_parse_double("--window", v, &window))
                bad = 1;
            else if (!(window >= 0.0)) {
                fprintf(stderr, "tangle plot: --window must be >= 0 s, got %s\n", v);
                bad = 1;
            }
        } else if (!strcmp(argv[i], "--size")) {
            char tail;
            if (!(v = cli_value("plot", argc, argv, &i, "WxH", &sv))) {
                bad = 1;
            } else if (sscanf(v, "%dx%d%c", &width, &height, &tail) != 2) {
                fprintf(stderr, "tangle plot: --size expects WxH in pixels, got '%s'\n", v);
                bad = 1;
            }
        } else if (!strcmp(argv[i], "--title")) {
            bad = !cli_value("plot", argc, argv, &i, "a title", &title);
        } else if (!strcmp(argv[i], "--label")) {
            bad = !(labels[nlab] = (char *)cli_value("plot", argc, argv, &i, "a label", NULL));
            nlab++;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle plot: unknown option %s (options: -o, --window, --size, --title, --label)\n",
                    argv[i]);
            bad = 1;
        } else {
            runs[nrun++] = argv[i];
        }
    }
    if (!bad && nrun == 0) {
        fprintf(stderr, "tangle plot: no run folder given\n");
        bad = 1;
    }
    if (!bad && !out) {
        fprintf(stderr, "tangle plot: no picture to write; give -o FILE.png or FILE.svg\n");
        bad = 1;
    }
    if (!bad && nlab > nrun) {
        fprintf(stderr, "tangle plot: %d labels for %d run%s\n", nlab, nrun, nrun == 1 ? "" : "s");
        bad = 1;
    }
    if (bad || cli_check_output("plot", out)) {
        free(runs);
        free(labels);
        return 2;
    }
    tg_series *s = calloc((size_t)nrun, sizeof *s);
    tg_error err = {0};
    int rc = 0;
    if (!s) {
        fprintf(stderr, "tangle: out of memory\n");
        rc = 1;
    }
    int loaded = 0;
    for (; rc == 0 && loaded < nrun; loaded++) {
        if (tg_series_load(runs[loaded], window, &s[loaded], &err) != TG_OK) {
            fprintf(stderr, "tangle: %s\n", err.msg);
            rc = 2;
            break;
        }
        if (loaded < nlab)
            snprintf(s[loaded].label, sizeof s[loaded].label, "%s", labels[loaded]);
    }
    if (rc == 0) {
        tg_status st = tg_plot_draw(s, nrun, title, width, height, out, NULL, &err);
        if (st != TG_OK) {
            fprintf(stderr, "tangle: %s\n", err.msg);
            rc = st == TG_EINPUT ? 2 : 1;
        } else {
            fprintf(stderr, "tangle: wrote %s\n", out);
        }
    }
    for (int k = 0; s && k < loaded; k++)
        tg_series_free(&s[k]);
    free(s);
    free(runs);
    free(labels);
    return rc;
}
