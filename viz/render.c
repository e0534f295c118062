/* render.c: pictures of the bed and of the clusters.
 *
 *  tg_render_bed    the paper's Figure 3: the cut of the bed by the plane
 *                   y = 0 through the vessel's axis. A sphere of radius r
 *                   whose centre is at distance |y| < r from the plane cuts
 *                   it in a circle of radius sqrt(r^2 - y^2) about (x, z);
 *                   each is filled with its cluster's settled-layer colour
 *                   (grey before the outlet opened), and the vessel's profile
 *                   is drawn on both sides, with the shutter while it is shut;
 *  tg_render_shape  the paper's Figures 1 and 2: an oblique view of a
 *                   cluster, spheres shaded as lit from the upper left and
 *                   drawn back to front (painter's algorithm).
 */
#include "core/error.h"
#include "viz.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tg_layer_colour(int layer, double rgb[3])
{
    /* neighbouring layers differ in hue and lightness */
    static const unsigned char pal[8][3] = {
        {213, 62, 79},  {50, 136, 189}, {253, 174, 97}, {102, 194, 165},
        {118, 42, 131}, {230, 245, 152}, {140, 81, 10}, {171, 221, 164}};
    if (layer < 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.72;
        return;
    }
    const unsigned char *c = pal[layer % 8];
    for (int d = 0; d < 3; d++)
        rgb[d] = c[d] / 255.0;
}

static void text_at(cairo_t *cr, const char *s, double x, double y, double ax, double ay)
{
    cairo_text_extents_t te;
    cairo_text_extents(cr, s, &te);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    cairo_move_to(cr, x - ax * te.x_advance, y - ay * fe.ascent + fe.ascent);
    cairo_show_text(cr, s);
}

tg_status tg_render_bed(const tg_snap *snap, const tg_profile *vessel, const char *title,
                        int height, double zmax, const char *path, tg_render_map *map,
                        tg_error *err)
{
    if (height < 64 || height > 20000)
        return tg_error_set(err, TG_EINPUT, "picture height %d must be 64..20000 pixels", height);
    /* what to show: the vessel, and whatever spheres are cut */
    double xr = 0.0, zlo = 0.0, zhi = 0.0;
    if (vessel)
        for (int k = 0; k < vessel->npts; k++) {
            if (vessel->r[k] > xr) xr = vessel->r[k];
            if (vessel->z[k] > zhi) zhi = vessel->z[k];
            if (vessel->z[k] < zlo) zlo = vessel->z[k];
        }
    int maxlayer = -1, grey = 0;
    for (int i = 0; i < snap->n; i++) {
        double x = snap->pos[3 * i], y = snap->pos[3 * i + 1], z = snap->pos[3 * i + 2];
        double r = snap->radius[i];
        if (fabs(y) >= r)
            continue;
        if (fabs(x) + r > xr) xr = fabs(x) + r;
        if (z + r > zhi && !vessel) zhi = z + r;
        if (z - r < zlo) zlo = z - r;
        if (snap->layer[i] > maxlayer) maxlayer = snap->layer[i];
        if (snap->layer[i] < 0) grey = 1;
    }
    if (zmax > 0.0)
        zhi = zmax;
    if (!(xr > 0.0) || !(zhi > zlo))
        return tg_error_set(err, TG_EINPUT, "nothing to draw: no vessel and no sphere cut by the plane y = 0");
    double H = height, fs = fmax(10.0, H * 0.022);
    double top = title && title[0] ? 2.8 * fs : 1.0 * fs, bottom = 1.0 * fs, side = 1.0 * fs;
    int nkey = maxlayer + 1 + grey;
    double keyw = nkey > 0 ? 7.5 * fs : 0.0;
    double s = (H - top - bottom) / (zhi - zlo);
    double W = ceil(2.0 * xr * s + 2 * side + keyw);
    if (title && title[0] && W < 22.0 * fs)
        W = ceil(22.0 * fs);
    tg_render_map m = {side + xr * s, top + zhi * s, s};
    cairo_surface_t *surf = tg_viz_surface(path, (int)W, height, err);
    if (!surf)
        return err->code;
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

    /* the cut spheres */
    cairo_save(cr);
    cairo_rectangle(cr, 0, top, W - keyw, H - top);
    cairo_clip(cr);
    for (int i = 0; i < snap->n; i++) {
        double x = snap->pos[3 * i], y = snap->pos[3 * i + 1], z = snap->pos[3 * i + 2];
        double r = snap->radius[i];
        if (fabs(y) >= r)
            continue;
        double rc = sqrt(r * r - y * y) * s, rgb[3];
        tg_layer_colour(snap->layer[i], rgb);
        cairo_new_path(cr);
        cairo_arc(cr, m.ox + s * x, m.oy - s * z, rc, 0, 2 * M_PI);
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.45 * rgb[0], 0.45 * rgb[1], 0.45 * rgb[2]);
        cairo_set_line_width(cr, fmin(1.0, 0.12 * rc));
        cairo_stroke(cr);
    }
    /* the vessel, both sides; the shutter while it is shut */
    if (vessel && vessel->npts >= 2) {
        int shut = snap->time_open < 0.0 || snap->time < snap->time_open;
        int k0 = shut ? 0 : vessel->shutter_segs;
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, fmax(2.0, H / 400.0));
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
        for (int side_sign = -1; side_sign <= 1; side_sign += 2) {
            cairo_new_path(cr);
            for (int k = k0; k < vessel->npts; k++) {
                double px = m.ox + side_sign * s * vessel->r[k], py = m.oy - s * vessel->z[k];
                if (k == k0) cairo_move_to(cr, px, py);
                else cairo_line_to(cr, px, py);
            }
            cairo_stroke(cr);
        }
    }
    cairo_restore(cr);

    /* key: one swatch per layer, bottom layer at the bottom */
    cairo_set_font_size(cr, 0.85 * fs);
    double row = 1.4 * fs, kx = W - keyw + 0.8 * fs;
    double ky = top + 0.5 * fs;
    if (nkey > 0) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        text_at(cr, grey && maxlayer < 0 ? "clusters" : "settled layer", kx, ky, 0.0, 0.0);
        ky += 1.4 * fs;
    }
    for (int q = 0; q < nkey; q++) {
        int L = q <= maxlayer ? maxlayer - q : -1; /* top layer first, grey last */
        double rgb[3];
        tg_layer_colour(L, rgb);
        cairo_rectangle(cr, kx, ky + q * row, 0.9 * fs, 0.9 * fs);
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
        cairo_set_line_width(cr, 0.8);
        cairo_stroke(cr);
        char lab[64];
        if (L < 0) snprintf(lab, sizeof lab, "not settled");
        else snprintf(lab, sizeof lab, "%d%s", L, L == 0 ? " (bottom)" : "");
        cairo_set_source_rgb(cr, 0, 0, 0);
        text_at(cr, lab, kx + 1.3 * fs, ky + q * row + 0.45 * fs, 0.0, 0.5);
    }
    if (title && title[0]) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_font_size(cr, 1.1 * fs);
        cairo_text_extents_t te;
        cairo_text_extents(cr, title, &te);
        if (te.x_advance > W - fs) /* shrink a long title to fit */
            cairo_set_font_size(cr, 1.1 * fs * (W - fs) / te.x_advance);
        text_at(cr, title, 0.5 * W, 0.8 * fs, 0.5, 0.0);
    }
    if (map)
        *map = m;
    return tg_viz_finish(cr, surf, path, err);
}

/* ---- a cluster ------------------------------------------------------------- */

typedef struct {
    double X, Y, depth, r;
    int arm;
} disc;

static int cmp_depth(const void *a, const void *b)
{
    const disc *x = a, *y = b;
    return (x->depth > y->depth) - (x->depth < y->depth);
}

tg_status tg_render_shape(const tg_shape *sh, int size, const char *path, tg_error *err)
{
    if (size < 64 || size > 8000)
        return tg_error_set(err, TG_EINPUT, "picture size %d must be 64..8000 pixels", size);
    disc *d = malloc((size_t)sh->n * sizeof *d);
    if (!d)
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    /* the frame the spheres were given in (u, z: base along x, arms towards
     * +y), about the centre of mass, turned for an oblique view: about y by
     * az, then about x by el; the viewer looks down -z */
    double az = -28.0 * M_PI / 180.0, el = 24.0 * M_PI / 180.0;
    int nbase = sh->n;
    {
        char kind[16] = "";
        int a, b, used = 0;
        double ang;
        if (sscanf(sh->name, " %15[a-z] ( %d : %d , %lf ) %n", kind, &a, &b, &ang, &used) == 4 &&
            (!strcmp(kind, "u") || !strcmp(kind, "z")) && b <= sh->n)
            nbase = b; /* shape.c lists the base's spheres first */
        if (!strcmp(kind, "z"))
            az = 40.0 * M_PI / 180.0; /* the second arm turns out towards the viewer */
    }
    const double ca = cos(az), sa = sin(az), ce = cos(el), se = sin(el);
    double rmax = 0.0, bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
    for (int i = 0; i < sh->n; i++) {
        double p[3] = {0, 0, 0};
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 3; c++)
                p[c] += sh->pos[3 * i + a] * sh->axes[3 * a + c];
        double x1 = ca * p[0] + sa * p[2], z1 = -sa * p[0] + ca * p[2];
        double y2 = ce * p[1] - se * z1, z2 = se * p[1] + ce * z1;
        d[i].X = x1;
        d[i].Y = y2;
        d[i].depth = z2;
        d[i].r = sh->rad[i];
        d[i].arm = i >= nbase;
        if (sh->rad[i] > rmax) rmax = sh->rad[i];
        bx0 = fmin(bx0, x1 - sh->rad[i]); bx1 = fmax(bx1, x1 + sh->rad[i]);
        by0 = fmin(by0, y2 - sh->rad[i]); by1 = fmax(by1, y2 + sh->rad[i]);
    }
    qsort(d, (size_t)sh->n, sizeof *d, cmp_depth);
    double S = size, fs = fmax(10.0, S * 0.05);
    double label_h = 2.0 * fs, avail = S - label_h - 0.1 * S;
    /* one scale for every cluster of the same sphere count, so that pictures
     * of different shapes compare; larger clusters are shrunk to fit */
    double ref = fmax(1.35 * sh->n * rmax, fmax(bx1 - bx0, by1 - by0));
    double sc = avail / ref;
    double cx = 0.5 * S - sc * 0.5 * (bx0 + bx1), cy = 0.05 * S + 0.5 * avail + sc * 0.5 * (by0 + by1);

    cairo_surface_t *surf = tg_viz_surface(path, size, size, err);
    if (!surf) {
        free(d);
        return err->code;
    }
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    static const double base_rgb[3] = {0.20, 0.42, 0.68}, arm_rgb[3] = {0.86, 0.45, 0.16};
    for (int i = 0; i < sh->n; i++) {
        const double *c = d[i].arm ? arm_rgb : base_rgb;
        double px = cx + sc * d[i].X, py = cy - sc * d[i].Y, rr = sc * d[i].r;
        cairo_pattern_t *g = cairo_pattern_create_radial(px - 0.38 * rr, py - 0.42 * rr, 0.05 * rr,
                                                         px, py, rr);
        cairo_pattern_add_color_stop_rgb(g, 0.0, 0.55 + 0.45 * c[0], 0.55 + 0.45 * c[1],
                                         0.55 + 0.45 * c[2]);
        cairo_pattern_add_color_stop_rgb(g, 0.45, c[0], c[1], c[2]);
        cairo_pattern_add_color_stop_rgb(g, 1.0, 0.35 * c[0], 0.35 * c[1], 0.35 * c[2]);
        cairo_new_path(cr);
        cairo_arc(cr, px, py, rr, 0, 2 * M_PI);
        cairo_set_source(cr, g);
        cairo_fill_preserve(cr);
        cairo_pattern_destroy(g);
        cairo_set_source_rgb(cr, 0.15 * c[0], 0.15 * c[1], 0.15 * c[2]);
        cairo_set_line_width(cr, fmax(0.8, 0.02 * rr));
        cairo_stroke(cr);
    }
    free(d);
    char label[256];
    tg_plot_shape_label(sh->name, label, sizeof label);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, fs);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, label, 0.5 * S, S - 1.6 * fs, 0.5, 0.0);
    return tg_viz_finish(cr, surf, path, err);
}
