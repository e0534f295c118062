/* viz.h: what people look at. Reading snapshots back (snapshot.c), the
 * time-series plots of the paper's Figures 4-7 (plot.c), the bed cut of
 * Figure 3 and the cluster pictures of Figures 1 and 2 (render.c).
 * Internal to the library; the tangle program's plot, render and shape
 * commands use it. Pictures are written with cairo: the file name's
 * extension picks the surface, ".png" or ".svg". */
#ifndef TG_VIZ_H
#define TG_VIZ_H

#include "tangle.h"
#include <cairo.h>
#include <stdint.h>

/* A cairo surface for path: ".png" (an image, width x height pixels) or
 * ".svg" (width x height points); NULL with err filled otherwise. */
cairo_surface_t *tg_viz_surface(const char *path, int width, int height, tg_error *err);
/* Checks the drawing, frees the context, writes the picture out and frees
 * the surface. */
tg_status tg_viz_finish(cairo_t *cr, cairo_surface_t *surf, const char *path, tg_error *err);

/* ---- snapshots (snapshot.c) ---------------------------------------------- */

/* A snapshot as written by tg_snapshot_write: one point per element sphere,
 * spheres of one cluster next to each other, clusters in insertion order. */
typedef struct tg_snap {
    double time;      /* simulated time, s (FieldData TimeValue) */
    double time_open; /* s when the outlet opened, -1 if not yet */
    int n;            /* spheres */
    double *pos;      /* 3n: centres, m */
    double *vel;      /* 3n: sphere velocities, m/s */
    double *radius;   /* n, m */
    int64_t *cluster; /* n: body id */
    int32_t *shape;   /* n: index into the case's shapes */
    int32_t *layer;   /* n: settled layer of the cluster, -1 if none */
    int32_t *entangled; /* n: the cluster's entanglement count; NULL in snapshots
                           written before it was measured */
} tg_snap;

/* Reads OUTDIR/snapshots/snap_NNNNN.vtp. */
tg_status tg_snap_read(const char *path, tg_snap *out, tg_error *err);
void tg_snap_free(tg_snap *s);

/* One entry of OUTDIR/snapshots.pvd. */
typedef struct tg_snap_entry {
    double time;     /* s, simulated */
    int index;       /* NNNNN of the file name */
    char file[256];  /* relative to the run folder */
} tg_snap_entry;
/* Lists the snapshots of a run folder in time order (*list is malloc'ed). */
tg_status tg_snap_list(const char *rundir, tg_snap_entry **list, int *n, tg_error *err);

/* The vessel's profile (r, z) as written into OUTDIR/vessel.vtp. Segment k
 * joins points k and k+1; segments below shutter_segs are the shutter. */
typedef struct tg_profile {
    int npts;
    double r[16], z[16];
    int shutter_segs;
} tg_profile;
tg_status tg_vessel_read(const char *rundir, tg_profile *out, tg_error *err);

/* ---- plots (plot.c) ------------------------------------------------------ */

/* One run's curves against time since the outlet opened. */
typedef struct tg_series {
    char label[256];  /* legend text */
    int n;
    double *t;        /* s since opening */
    double *resident; /* clusters */
    double *rate;     /* clusters/s */
} tg_series;

/* Reads RUN_DIR/timeseries.csv and RUN_DIR/summary.txt. Rows before the
 * discharge phase are left out. window > 0: the rate is the discharged
 * count's change over a centred window of that many seconds (clipped at
 * the ends); window = 0: the time series' own rate_clusters_per_s. */
tg_status tg_series_load(const char *rundir, double window, tg_series *out, tg_error *err);
void tg_series_free(tg_series *s);

/* The legend text for a run folder: its shapes and outlet from summary.txt
 * ("shapes", "outlet_diameter_m"), else the folder's name. */
void tg_plot_run_label(const char *rundir, char *out, size_t len);
/* time_open_s of RUN_DIR/summary.txt; -1 if there is none. */
double tg_plot_time_open(const char *rundir);

/* Where plot.c put things: panel p (0: resident, 1: rate) spans pixels
 * [px0, px1] x [py0, py1] (py0 at the top) and shows [x0, x1] x [y0, y1]. */
typedef struct tg_plot_map {
    double px0[2], px1[2], py0[2], py1[2];
    double x0[2], x1[2], y0[2], y1[2];
} tg_plot_map;
/* Pixel of the data point (x, y) in panel p. */
void tg_plot_to_pixel(const tg_plot_map *m, int p, double x, double y, double *px, double *py);

/* Draws both panels for n runs overlaid; width x height pixels (points for
 * SVG). map may be NULL. */
tg_status tg_plot_draw(const tg_series *runs, int n, const char *title, int width, int height,
                       const char *path, tg_plot_map *map, tg_error *err);
/* The colour of the k-th curve, components in [0, 1]. */
void tg_plot_colour(int k, double rgb[3]);

/* How a series is drawn: a line through filled points (with error bars),
 * a dashed curve without points (a fit), or hollow points without a line
 * (runs a fit left out). */
typedef enum { TG_XY_LINE = 0, TG_XY_CURVE = 1, TG_XY_HOLLOW = 2 } tg_xy_style;

/* One series, with error bars where err[i] is finite and > 0 (err may be
 * NULL); a NAN point is left out and breaks the line. colour 0 takes the
 * palette's entry for the series' index, k >= 1 entry k - 1, so that a fit
 * can share its data's colour. */
typedef struct tg_xy_series {
    char label[256];
    int n;
    double *x, *y, *err;
    tg_xy_style style;
    int colour;
} tg_xy_series;
/* The lines on one panel, axes from 0; PNG or SVG by the extension. */
tg_status tg_plot_xy(const tg_xy_series *s, int n, const char *title, const char *xlabel,
                     const char *ylabel, int width, int height, const char *path, tg_error *err);

/* ---- pictures (render.c) ------------------------------------------------- */

/* Where render.c put the bed: pixel (ox + s x, oy - s z) for the point (x, z)
 * of the plane y = 0. */
typedef struct tg_render_map {
    double ox, oy, s;
} tg_render_map;

/* The cut of the bed through its axis (the plane y = 0): each sphere that
 * the plane cuts is drawn as its circle of intersection, coloured by its
 * cluster's settled layer; the vessel outline (and the shutter, while it
 * is closed) in black. height in pixels; the width follows the vessel.
 * zmax > 0 crops the picture above that height. */
tg_status tg_render_bed(const tg_snap *snap, const tg_profile *vessel, const char *title,
                        int height, double zmax, const char *path, tg_render_map *map,
                        tg_error *err);
/* The colour of a layer (grey for -1), components in [0, 1]. */
void tg_layer_colour(int layer, double rgb[3]);

/* A shape spec for people: "u(2:6,90)" -> "u δ=2:6 β=90°" (UTF-8); other
 * specs as they are. */
void tg_plot_shape_label(const char *spec, char *out, size_t len);

/* An oblique view of a cluster with shaded spheres, size x size pixels. */
tg_status tg_render_shape(const tg_shape *s, int size, const char *path, tg_error *err);

#endif
