/* Plots and pictures (viz/plot.c, viz/render.c), drawn from known inputs
 * and read back as PNG pixels.
 *
 * (1) Two synthetic run folders with a known linear discharge: the outlet
 *     opens at t = 1 s; run A holds 200 clusters and loses 40 per second
 *     (empty at 5 s after opening), run B 150 clusters at 20 per second;
 *     rows every 0.02 s, fill rows before the opening. tg_series_load must
 *     drop the rows before the discharge phase, put t = 0 at the opening,
 *     give resident 120 at t = 2 s for A, and a rate of 40 (A) and 20 (B)
 *     clusters/s in the steady part (the windowed difference of a linear
 *     count is exact: relative 1e-9), and the legend labels from the
 *     summary ("u δ=2:6 β=90°, d_out=0.36 m"), or the folder's name when
 *     there is no summary.
 * (2) The two runs overlaid, 1000 x 420 PNG: the file's size; not blank
 *     (over 2% of pixels not white); the axes cover the data (time 0..6 s
 *     shown as 0..6, resident up to 250, rate up to 50); within 2 pixels of
 *     where the axis mapping puts A's (2 s, 120) and (3 s, 40 /s) and B's
 *     (2 s, 110) a pixel of that curve's colour (each channel within 12/255:
 *     antialiasing at the line's edge); a point far from every curve
 *     (0.55 s, 15) is background. The same plot as SVG is an SVG file.
 * (3) A known bed: four spheres, three cut by the plane y = 0 (layers 0, 3,
 *     -1) and one not (|y| > r), in a vessel profile with its shutter. The
 *     pixel at each cut sphere's centre has its layer's colour (each channel
 *     within 2/255, rounding); the uncut one's centre is background; the
 *     vessel wall (x = R, half way up) is dark; the shutter is drawn before
 *     the opening and not after.
 * (4) A cluster picture (u(2:6,90)): the size asked for and not blank
 *     (over 5% of pixels not white).
 */
#include "check.h"
#include "viz.h"
#include <cairo.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static char base[1024];

/* Under LeakSanitizer: fontconfig (which cairo's text uses) keeps its parsed
 * configuration for the life of the process and frees it only in FcFini,
 * which cairo never calls; those blocks are not ours. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libfontconfig.so\n"; }

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) { printf("FAIL cannot write %s\n", path); exit(1); }
    fputs(text, f);
    fclose(f);
}

/* A run folder: N0 clusters, rate q clusters/s from t_open = 1 s. */
static void make_run(const char *dir, int n0, double q, int with_summary)
{
    mkdir(dir, 0777);
    char path[2048];
    snprintf(path, sizeof path, "%s/timeseries.csv", dir);
    FILE *f = fopen(path, "w");
    if (!f) { printf("FAIL cannot write %s\n", path); exit(1); }
    fprintf(f, "time_s,phase,resident,inserted,falling,removed,discharged,discharged_mass_kg,"
               "rate_clusters_per_s,rate_kg_per_s,kinetic_energy_J,contacts,wall_contacts,"
               "max_overlap_per_radius,inserted_mass_kg,resident_mass_kg,falling_mass_kg,"
               "removed_mass_kg\n");
    for (int k = 0; k <= 350; k++) {
        double t = 0.02 * k, s = t - 1.0;
        const char *phase = t < 0.5 ? "fill" : (t < 1.0 - 1e-9 ? "settle" : "discharge");
        if (k == 350) phase = "done";
        double dis = s > 0 ? fmin(q * s, n0) : 0.0;
        double res = n0 - dis;
        double rate = s > 0 && dis < n0 ? q : 0.0;
        fprintf(f, "%.6f,%s,%.0f,%d,0,0,%.9g,%.9g,%.9g,0,0,0,0,0,0,0,0,0\n", t, phase, res, n0,
                dis, 0.2 * dis, rate);
    }
    fclose(f);
    if (with_summary) {
        snprintf(path, sizeof path, "%s/summary.txt", dir);
        write_file(path, "case (embedded quick.ini)\nname synthetic\nend_reason bed empty\n"
                         "shapes u(2:6,90) 1\nbed_diameter_m 0.6\noutlet_diameter_m 0.36\n"
                         "time_open_s 1.000000\n");
    }
}

static cairo_surface_t *load_png(const char *path)
{
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return NULL;
    }
    cairo_surface_flush(s);
    return s;
}

static void pixel(cairo_surface_t *s, int x, int y, int rgb[3])
{
    const unsigned char *d = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    uint32_t v;
    memcpy(&v, d + (size_t)y * stride + 4 * (size_t)x, 4);
    rgb[0] = (v >> 16) & 255;
    rgb[1] = (v >> 8) & 255;
    rgb[2] = v & 255;
}

static double nonwhite_fraction(cairo_surface_t *s)
{
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    long count = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int c[3];
            pixel(s, x, y, c);
            count += c[0] < 250 || c[1] < 250 || c[2] < 250;
        }
    return (double)count / ((double)w * h);
}

/* Largest channel difference between the colour and the closest pixel to
 * it within r pixels of (px, py). */
static int nearest_colour(cairo_surface_t *s, double px, double py, int r, const double want[3])
{
    int best = 999;
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    for (int y = (int)py - r; y <= (int)py + r; y++)
        for (int x = (int)px - r; x <= (int)px + r; x++) {
            if (x < 0 || y < 0 || x >= w || y >= h) continue;
            int c[3], d = 0;
            pixel(s, x, y, c);
            for (int k = 0; k < 3; k++) {
                int e = abs(c[k] - (int)lround(255 * want[k]));
                if (e > d) d = e;
            }
            if (d < best) best = d;
        }
    return best;
}

int main(void)
{
    const char *bd = getenv("TG_BINARY_DIR");
    snprintf(base, sizeof base, "%s/test_plot.out", bd ? bd : ".");
    mkdir(base, 0777);
    char runa[1100], runb[1100], path[2048];
    snprintf(runa, sizeof runa, "%s/run-a", base);
    snprintf(runb, sizeof runb, "%s/linear-b", base);
    make_run(runa, 200, 40.0, 1);
    make_run(runb, 150, 20.0, 0);
    tg_error err = {0};

    /* (1) reading */
    tg_series s[2];
    tg_status st = tg_series_load(runa, 0.5, &s[0], &err);
    CHECK("load run A", st == TG_OK);
    if (st != TG_OK) { printf("  %s\n", err.msg); return 1; }
    st = tg_series_load(runb, 0.5, &s[1], &err);
    CHECK("load run B (no summary)", st == TG_OK);
    if (st != TG_OK) { printf("  %s\n", err.msg); return 1; }
    CHECK_ABS("rows from the opening on (t = 1 .. 7 s, every 0.02 s)", s[0].n, 301, 0);
    CHECK_ABS("first row at t = 0 since opening", s[0].t[0], 0.0, 1e-9);
    int i2 = 100; /* t = 2 s after opening */
    CHECK_ABS("row 100 is 2 s after opening", s[0].t[i2], 2.0, 1e-9);
    CHECK_ABS("A resident at 2 s", s[0].resident[i2], 120.0, 0.0);
    CHECK_REL("A rate at 2 s (window 0.5 s)", s[0].rate[i2], 40.0, 1e-9);
    CHECK_REL("B rate at 2 s", s[1].rate[i2], 20.0, 1e-9);
    CHECK_ABS("A rate after it emptied (6 s)", s[0].rate[300], 0.0, 1e-9);
    printf("label A: %s\nlabel B: %s\n", s[0].label, s[1].label);
    CHECK("A label from the summary",
          !strcmp(s[0].label, "u \xce\xb4=2:6 \xce\xb2=90\xc2\xb0, d_out=0.36 m"));
    CHECK("B label is the folder's name", !strcmp(s[1].label, "linear-b"));
    tg_series raw;
    st = tg_series_load(runa, 0.0, &raw, &err);
    CHECK_REL("window 0: the time series' own rate at 2 s", st == TG_OK ? raw.rate[i2] : NAN, 40.0, 1e-9);
    if (st == TG_OK) tg_series_free(&raw);

    /* (2) the plot */
    snprintf(path, sizeof path, "%s/plot.png", base);
    tg_plot_map m;
    st = tg_plot_draw(s, 2, "test", 1000, 420, path, &m, &err);
    CHECK("plot drawn", st == TG_OK);
    if (st != TG_OK) printf("  %s\n", err.msg);
    cairo_surface_t *img = load_png(path);
    CHECK("plot.png reads back", img != NULL);
    if (img) {
        CHECK_ABS("plot width", cairo_image_surface_get_width(img), 1000, 0);
        CHECK_ABS("plot height", cairo_image_surface_get_height(img), 420, 0);
        double fr = nonwhite_fraction(img);
        printf("plot: non-white share %.3f\n", fr);
        CHECK("not blank: share of non-white pixels > 0.02", fr > 0.02);
        CHECK_ABS("time axis from 0", m.x0[0], 0.0, 0.0);
        CHECK_ABS("time axis to 6 s", m.x1[0], 6.0, 1e-12);
        CHECK_ABS("resident axis to 250", m.y1[0], 250.0, 1e-12);
        CHECK_ABS("rate axis to 50 /s", m.y1[1], 50.0, 1e-12);
        double ca[3], cb[3], px, py;
        tg_plot_colour(0, ca);
        tg_plot_colour(1, cb);
        tg_plot_to_pixel(&m, 0, 2.0, 120.0, &px, &py);
        printf("A (2 s, 120) at pixel (%.1f, %.1f)\n", px, py);
        CHECK_ABS("A's colour within 2 px of (2 s, 120) (max channel error)",
                  nearest_colour(img, px, py, 2, ca), 0, 12);
        tg_plot_to_pixel(&m, 1, 3.0, 40.0, &px, &py);
        CHECK_ABS("A's colour within 2 px of (3 s, 40 /s)", nearest_colour(img, px, py, 2, ca), 0, 12);
        tg_plot_to_pixel(&m, 0, 2.0, 110.0, &px, &py);
        CHECK_ABS("B's colour within 2 px of (2 s, 110)", nearest_colour(img, px, py, 2, cb), 0, 12);
        tg_plot_to_pixel(&m, 0, 0.55, 15.0, &px, &py);
        int c[3];
        pixel(img, (int)px, (int)py, c);
        CHECK("(0.55 s, 15) is background", c[0] == 255 && c[1] == 255 && c[2] == 255);
        cairo_surface_destroy(img);
    }
    snprintf(path, sizeof path, "%s/plot.svg", base);
    st = tg_plot_draw(s, 2, NULL, 1000, 420, path, NULL, &err);
    char head[256] = "";
    FILE *f = fopen(path, "r");
    if (f) {
        size_t got = fread(head, 1, sizeof head - 1, f);
        head[got] = '\0';
        fclose(f);
    }
    CHECK("plot.svg is an SVG file", st == TG_OK && strstr(head, "<svg") != NULL);
    st = tg_plot_draw(s, 2, NULL, 1000, 420, "plot.jpg", NULL, &err);
    CHECK("a .jpg name is refused as bad input", st == TG_EINPUT);
    tg_series_free(&s[0]);
    tg_series_free(&s[1]);

    /* (3) a known bed */
    double pos[12] = {-0.15, 0.0, 0.2,  0.1, 0.004, 0.5,  0.0, -0.005, 0.9,  0.15, 0.05, 0.3};
    double vel[12] = {0};
    double rad[4] = {0.03, 0.03, 0.03, 0.03};
    int64_t cl[4] = {0, 1, 2, 3};
    int32_t shp[4] = {0, 0, 0, 0}, lay[4] = {0, 3, -1, 1};
    tg_snap sn = {2.0, 1.0, 4, pos, vel, rad, cl, shp, lay, NULL};
    tg_profile v = {4, {0.0, 0.1, 0.3, 0.3}, {0.0, 0.0, 0.1155, 1.2}, 1};
    tg_render_map rm;
    snprintf(path, sizeof path, "%s/bed.png", base);
    st = tg_render_bed(&sn, &v, "bed", 600, 0.0, path, &rm, &err);
    CHECK("bed drawn", st == TG_OK);
    if (st != TG_OK) printf("  %s\n", err.msg);
    img = load_png(path);
    CHECK("bed.png reads back", img != NULL);
    if (img) {
        CHECK_ABS("bed height", cairo_image_surface_get_height(img), 600, 0);
        for (int k = 0; k < 4; k++) {
            int c[3], d = 0;
            double want[3], px = rm.ox + rm.s * pos[3 * k], py = rm.oy - rm.s * pos[3 * k + 2];
            pixel(img, (int)floor(px), (int)floor(py), c);
            char msg[128];
            if (k < 3) {
                tg_layer_colour(lay[k], want);
                for (int q = 0; q < 3; q++) {
                    int e = abs(c[q] - (int)lround(255 * want[q]));
                    if (e > d) d = e;
                }
                snprintf(msg, sizeof msg, "sphere %d (layer %d): centre pixel colour (max channel error)",
                         k, lay[k]);
                CHECK_ABS(msg, d, 0, 2);
            } else {
                CHECK("uncut sphere (|y| > r): its centre is background",
                      c[0] == 255 && c[1] == 255 && c[2] == 255);
            }
        }
        int c[3];
        pixel(img, (int)floor(rm.ox + rm.s * 0.3), (int)floor(rm.oy - rm.s * 0.6), c);
        CHECK("vessel wall at x = R, z = 0.6 m is dark", c[0] < 80 && c[1] < 80 && c[2] < 80);
        pixel(img, (int)floor(rm.ox + rm.s * 0.05), (int)floor(rm.oy), c);
        CHECK("shutter not drawn after the opening", c[0] == 255 && c[1] == 255 && c[2] == 255);
        cairo_surface_destroy(img);
    }
    sn.time = 0.5;
    st = tg_render_bed(&sn, &v, NULL, 600, 0.0, path, &rm, &err);
    img = st == TG_OK ? load_png(path) : NULL;
    if (img) {
        int c[3];
        pixel(img, (int)floor(rm.ox + rm.s * 0.05), (int)floor(rm.oy), c);
        CHECK("shutter drawn before the opening", c[0] < 80 && c[1] < 80 && c[2] < 80);
        cairo_surface_destroy(img);
    } else {
        CHECK("bed before the opening drawn", 0);
    }

    /* (4) a cluster */
    tg_shape *sh;
    st = tg_shape_create("u(2:6,90)", 0.015, 1760.0, &sh, &err);
    snprintf(path, sizeof path, "%s/shape.png", base);
    if (st == TG_OK) {
        st = tg_render_shape(sh, 300, path, &err);
        tg_shape_free(sh);
    }
    CHECK("shape drawn", st == TG_OK);
    img = st == TG_OK ? load_png(path) : NULL;
    CHECK("shape.png reads back", img != NULL);
    if (img) {
        CHECK_ABS("shape picture width", cairo_image_surface_get_width(img), 300, 0);
        CHECK_ABS("shape picture height", cairo_image_surface_get_height(img), 300, 0);
        double fr = nonwhite_fraction(img);
        printf("shape: non-white share %.3f\n", fr);
        CHECK("shape not blank: share of non-white pixels > 0.05", fr > 0.05);
        cairo_surface_destroy(img);
    }
    cairo_debug_reset_static_data(); /* cairo's font caches, for the leak checker */
    return check_done();
}
