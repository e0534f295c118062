/* plot.c: resident clusters and discharge rate against time since the
 * outlet opened, one run or several overlaid (the paper's Figures 4-7).
 *
 * Each run folder gives timeseries.csv (columns time_s, phase, resident,
 * discharged, rate_clusters_per_s) and summary.txt (time_open_s, shapes,
 * outlet_diameter_m). Rows before the discharge phase are left out; time
 * is time_s - time_open_s. The legend names each run by its shapes (kind,
 * aspect ratio, angle) and outlet diameter, or by its folder's name when
 * the summary does not say. The picture is two panels side by side drawn
 * with cairo, PNG or SVG by the file's extension.
 */
#include "core/error.h"
#include "viz.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define U_DELTA "\xce\xb4"
#define U_BETA "\xce\xb2"
#define U_THETA "\xce\xb8"
#define U_DEG "\xc2\xb0"

/* ---- reading a run ------------------------------------------------------------ */

/* The value of key in summary text ("key value" lines), or NULL. */
static const char *summary_value(const char *text, const char *key, char *out, size_t len)
{
    size_t kl = strlen(key);
    for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
        if (!strncmp(p, key, kl) && (p[kl] == ' ' || p[kl] == '\t')) {
            const char *v = p + kl;
            while (*v == ' ' || *v == '\t')
                v++;
            size_t n = strcspn(v, "\r\n");
            if (n >= len)
                n = len - 1;
            memcpy(out, v, n);
            out[n] = '\0';
            return out;
        }
    }
    return NULL;
}

void tg_plot_shape_label(const char *spec, char *out, size_t len)
{
    char kind[16];
    int a, b, used = 0;
    double ang;
    if (sscanf(spec, " %15[a-z] ( %d : %d , %lf ) %n", kind, &a, &b, &ang, &used) == 4 &&
        (!strcmp(kind, "u") || !strcmp(kind, "z")))
        snprintf(out, len, "%s " U_DELTA "=%d:%d %s=%g" U_DEG, kind, a, b,
                 kind[0] == 'u' ? U_BETA : U_THETA, ang);
    else if (!strcmp(spec, "sphere"))
        snprintf(out, len, "spheres");
    else
        snprintf(out, len, "%s", spec);
}

/* The legend label from summary's "shapes SPEC FRACTION[, SPEC FRACTION]..."
 * and "outlet_diameter_m D"; 0 if neither is there. */
static int make_label(const char *summary, char *out, size_t len)
{
    char shapes[1024], dout[64];
    int have_s = summary && summary_value(summary, "shapes", shapes, sizeof shapes);
    int have_d = summary && summary_value(summary, "outlet_diameter_m", dout, sizeof dout);
    if (!have_s && !have_d)
        return 0;
    out[0] = '\0';
    size_t n = 0;
    if (have_s) {
        /* entries are separated by commas outside parentheses */
        char *p = shapes;
        int first = 1, entries = 1, depth0 = 0;
        for (const char *q = shapes; *q; q++) {
            depth0 += (*q == '(') - (*q == ')');
            entries += *q == ',' && depth0 == 0;
        }
        while (*p) {
            char *e = p;
            int depth = 0;
            while (*e && !(*e == ',' && depth == 0)) {
                depth += (*e == '(') - (*e == ')');
                e++;
            }
            char item[256];
            size_t il = (size_t)(e - p) < sizeof item - 1 ? (size_t)(e - p) : sizeof item - 1;
            memcpy(item, p, il);
            item[il] = '\0';
            char *s = item;
            while (isspace((unsigned char)*s)) s++;
            char *end = s + strlen(s);
            while (end > s && isspace((unsigned char)end[-1])) *--end = '\0';
            /* "SPEC FRACTION": the fraction is the last word */
            char *sp = strrchr(s, ' ');
            double frac = -1.0;
            if (sp && sp > s) {
                char *fe;
                double f = strtod(sp + 1, &fe);
                if (fe != sp + 1 && *fe == '\0') {
                    frac = f;
                    *sp = '\0';
                }
            }
            char desc[256];
            tg_plot_shape_label(s, desc, sizeof desc);
            if (entries > 1 && frac >= 0.0)
                n += (size_t)snprintf(out + n, n < len ? len - n : 0, "%s%s %.0f%%",
                                      first ? "" : " + ", desc, 100.0 * frac);
            else
                n += (size_t)snprintf(out + n, n < len ? len - n : 0, "%s%s", first ? "" : " + ",
                                      desc);
            first = 0;
            p = *e ? e + 1 : e;
        }
    }
    if (have_d && n < len)
        snprintf(out + n, len - n, "%sd_out=%g m", n ? ", " : "", atof(dout));
    return 1;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 65536, n = 0;
    char *s = malloc(cap);
    while (s) {
        size_t got = fread(s + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0)
            break;
        if (n + 1 >= cap) {
            cap *= 2;
            char *ns = realloc(s, cap);
            if (!ns) { free(s); s = NULL; break; }
            s = ns;
        }
    }
    fclose(f);
    if (s)
        s[n] = '\0';
    return s;
}

void tg_series_free(tg_series *s)
{
    if (!s)
        return;
    free(s->t);
    free(s->resident);
    free(s->rate);
    s->t = s->resident = s->rate = NULL;
    s->n = 0;
}

/* Cumulative discharged count at time x, linearly between rows. */
static double interp(const double *t, const double *d, int n, double x)
{
    if (x <= t[0]) return d[0];
    if (x >= t[n - 1]) return d[n - 1];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (t[mid] <= x) lo = mid; else hi = mid;
    }
    double w = t[hi] > t[lo] ? (x - t[lo]) / (t[hi] - t[lo]) : 0.0;
    return d[lo] + w * (d[hi] - d[lo]);
}

void tg_plot_run_label(const char *rundir, char *out, size_t len)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/summary.txt", rundir);
    char *summary = slurp(path);
    if (!make_label(summary, out, len)) {
        /* the run folder's name */
        char d[1024];
        snprintf(d, sizeof d, "%s", rundir);
        size_t l = strlen(d);
        while (l > 1 && d[l - 1] == '/') d[--l] = '\0';
        const char *base = strrchr(d, '/');
        snprintf(out, len, "%s", base ? base + 1 : d);
    }
    free(summary);
}

double tg_plot_time_open(const char *rundir)
{
    char path[2048], val[256];
    snprintf(path, sizeof path, "%s/summary.txt", rundir);
    char *summary = slurp(path);
    double t = -1.0;
    if (summary && summary_value(summary, "time_open_s", val, sizeof val)) {
        char *e;
        t = strtod(val, &e);
        if (e == val || !(t >= 0.0)) t = -1.0;
    }
    free(summary);
    return t;
}

tg_status tg_series_load(const char *rundir, double window, tg_series *out, tg_error *err)
{
    memset(out, 0, sizeof *out);
    char path[2048];
    double t_open = tg_plot_time_open(rundir);
    tg_plot_run_label(rundir, out->label, sizeof out->label);

    snprintf(path, sizeof path, "%s/timeseries.csv", rundir);
    char *text = slurp(path);
    if (!text)
        return tg_error_set(err, TG_EINPUT, "%s: cannot read %s: %s", rundir, path, strerror(errno));
    /* header: find the columns */
    enum { C_TIME, C_PHASE, C_RES, C_DIS, C_RATE, C_N };
    static const char *names[C_N] = {"time_s", "phase", "resident", "discharged",
                                     "rate_clusters_per_s"};
    int col[C_N] = {-1, -1, -1, -1, -1};
    char *line = text, *nl = strchr(line, '\n');
    if (nl) *nl = '\0';
    {
        int k = 0;
        for (char *p = line; p; k++) {
            char *c = strchr(p, ',');
            size_t l = c ? (size_t)(c - p) : strcspn(p, "\r");
            for (int j = 0; j < C_N; j++)
                if (strlen(names[j]) == l && !strncmp(p, names[j], l)) col[j] = k;
            p = c ? c + 1 : NULL;
        }
    }
    for (int j = 0; j < C_N; j++)
        if (col[j] < 0 && !(j == C_DIS && window <= 0.0) && !(j == C_RATE && window > 0.0)) {
            free(text);
            return tg_error_set(err, TG_EINPUT, "%s: no column %s in the header", path, names[j]);
        }
    size_t cap = 1024;
    int n = 0;
    double *t = malloc(cap * sizeof *t), *res = malloc(cap * sizeof *res);
    double *dis = malloc(cap * sizeof *dis), *rate = malloc(cap * sizeof *rate);
    int first_discharge_row = 1;
    tg_status st = TG_OK;
    int lineno = 1;
    for (line = nl ? nl + 1 : NULL; line && *line && st == TG_OK; line = nl ? nl + 1 : NULL) {
        lineno++;
        nl = strchr(line, '\n');
        if (nl) *nl = '\0';
        if (line[0] == '\0' || line[0] == '\r')
            continue;
        double v[C_N] = {0, 0, 0, 0, 0};
        char phase[32] = "";
        int k = 0, cut = 0;
        for (char *p = line; p; k++) {
            char *c = strchr(p, ',');
            for (int j = 0; j < C_N; j++)
                if (col[j] == k) {
                    if (j == C_PHASE) {
                        size_t l = c ? (size_t)(c - p) : strcspn(p, "\r");
                        if (l >= sizeof phase) l = sizeof phase - 1;
                        memcpy(phase, p, l);
                        phase[l] = '\0';
                    } else {
                        char *e;
                        v[j] = strtod(p, &e);
                        if (e == p && nl) /* the last row may be cut short: skipped */
                            st = tg_error_set(err, TG_EINPUT, "%s:%d: column %s is not a number", path,
                                      lineno, names[j]);
                        else if (e == p)
                            cut = 1;
                    }
                }
            p = c ? c + 1 : NULL;
        }
        if (st != TG_OK)
            break;
        int need = 0;
        for (int j = 0; j < C_N; j++)
            if (col[j] >= need) need = col[j] + 1;
        if (k < need || cut)
            continue; /* a row cut short: the last one of a run still writing */
        if (strcmp(phase, "discharge") && strcmp(phase, "done"))
            continue;
        if (first_discharge_row) {
            first_discharge_row = 0;
            if (t_open < 0.0) t_open = v[C_TIME]; /* no summary: the first row of the phase */
        }
        if ((size_t)n == cap) {
            cap *= 2;
            double *a = realloc(t, cap * sizeof *t); if (a) t = a;
            double *b = realloc(res, cap * sizeof *res); if (b) res = b;
            double *c = realloc(dis, cap * sizeof *dis); if (c) dis = c;
            double *d = realloc(rate, cap * sizeof *rate); if (d) rate = d;
            if (!a || !b || !c || !d) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
        }
        if (!t || !res || !dis || !rate) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
        t[n] = v[C_TIME] - t_open;
        res[n] = v[C_RES];
        dis[n] = v[C_DIS];
        rate[n] = v[C_RATE];
        n++;
    }
    free(text);
    if (st == TG_OK && n == 0)
        st = tg_error_set(err, TG_EINPUT, "%s: no rows of the discharge phase (has the outlet opened?)", path);
    if (st != TG_OK) {
        free(t); free(res); free(dis); free(rate);
        return st;
    }
    if (window > 0.0) {
        for (int i = 0; i < n; i++) {
            double lo = fmax(t[0], t[i] - 0.5 * window), hi = fmin(t[n - 1], t[i] + 0.5 * window);
            rate[i] = hi > lo ? (interp(t, dis, n, hi) - interp(t, dis, n, lo)) / (hi - lo) : 0.0;
        }
    }
    free(dis);
    out->n = n;
    out->t = t;
    out->resident = res;
    out->rate = rate;
    return TG_OK;
}

/* ---- drawing --------------------------------------------------------------------- */

void tg_plot_colour(int k, double rgb[3])
{
    /* well-separated hues (Tableau 10) */
    static const unsigned char pal[10][3] = {
        {31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
        {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
    const unsigned char *c = pal[((k % 10) + 10) % 10];
    for (int d = 0; d < 3; d++)
        rgb[d] = c[d] / 255.0;
}

void tg_plot_to_pixel(const tg_plot_map *m, int p, double x, double y, double *px, double *py)
{
    *px = m->px0[p] + (x - m->x0[p]) / (m->x1[p] - m->x0[p]) * (m->px1[p] - m->px0[p]);
    *py = m->py1[p] - (y - m->y0[p]) / (m->y1[p] - m->y0[p]) * (m->py1[p] - m->py0[p]);
}

/* A round tick step giving about target intervals over range. */
static double nice_step(double range, int target)
{
    double raw = range / target, mag = pow(10.0, floor(log10(raw))), f = raw / mag;
    double s = f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 2.5 ? 2.5 : f <= 5.0 ? 5.0 : 10.0;
    return s * mag;
}

static void nice_range(double hi, double *top, double *step)
{
    if (!(hi > 0.0) || !isfinite(hi))
        hi = 1.0;
    *step = nice_step(hi, 5);
    *top = ceil(hi / *step * (1.0 - 1e-12)) * *step;
}

static void text_at(cairo_t *cr, const char *s, double x, double y, double ax, double ay)
{
    /* ax, ay: 0 left/top, 0.5 centre, 1 right/bottom of the text's box */
    cairo_text_extents_t te;
    cairo_text_extents(cr, s, &te);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    double h = fe.ascent;
    cairo_move_to(cr, x - ax * te.x_advance, y - ay * h + h);
    cairo_show_text(cr, s);
}

static void draw_panel(cairo_t *cr, const tg_plot_map *m, int p, double xstep, double ystep,
                       double fs, const char *xlabel, const char *ylabel)
{
    double x0 = m->px0[p], x1 = m->px1[p], y0 = m->py0[p], y1 = m->py1[p];
    cairo_set_font_size(cr, fs);
    /* grid */
    cairo_set_line_width(cr, 1.0);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    int nx = (int)floor((m->x1[p] - m->x0[p]) / xstep + 1e-9);
    int ny = (int)floor((m->y1[p] - m->y0[p]) / ystep + 1e-9);
    for (int k = 1; k < nx; k++) {
        double px, py;
        tg_plot_to_pixel(m, p, m->x0[p] + k * xstep, m->y0[p], &px, &py);
        cairo_move_to(cr, floor(px) + 0.5, y0);
        cairo_line_to(cr, floor(px) + 0.5, y1);
    }
    for (int k = 1; k < ny; k++) {
        double px, py;
        tg_plot_to_pixel(m, p, m->x0[p], m->y0[p] + k * ystep, &px, &py);
        cairo_move_to(cr, x0, floor(py) + 0.5);
        cairo_line_to(cr, x1, floor(py) + 0.5);
    }
    cairo_stroke(cr);
    /* frame and ticks */
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.5);
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_stroke(cr);
    double tl = 0.4 * fs;
    char buf[64];
    for (int k = 0; k <= nx; k++) {
        double v = m->x0[p] + k * xstep, px, py;
        tg_plot_to_pixel(m, p, v, m->y0[p], &px, &py);
        cairo_move_to(cr, px, y1);
        cairo_line_to(cr, px, y1 - tl);
        cairo_stroke(cr);
        snprintf(buf, sizeof buf, "%.6g", fabs(v) < 1e-9 * xstep ? 0.0 : v);
        text_at(cr, buf, px, y1 + 0.35 * fs, 0.5, 0.0);
    }
    double wide = 0.0; /* the widest y tick label: the axis label goes left of it */
    for (int k = 0; k <= ny; k++) {
        double v = m->y0[p] + k * ystep, px, py;
        tg_plot_to_pixel(m, p, m->x0[p], v, &px, &py);
        cairo_move_to(cr, x0, py);
        cairo_line_to(cr, x0 + tl, py);
        cairo_stroke(cr);
        snprintf(buf, sizeof buf, "%.6g", fabs(v) < 1e-9 * ystep ? 0.0 : v);
        text_at(cr, buf, x0 - 0.4 * fs, py, 1.0, 0.5);
        cairo_text_extents_t te;
        cairo_text_extents(cr, buf, &te);
        wide = fmax(wide, te.x_advance);
    }
    /* axis labels */
    cairo_set_font_size(cr, 1.1 * fs);
    text_at(cr, xlabel, 0.5 * (x0 + x1), y1 + 1.75 * fs, 0.5, 0.0);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    cairo_save(cr);
    cairo_translate(cr, fmax(x0 - 0.8 * fs - wide - fe.ascent, x0 - 4.9 * fs), 0.5 * (y0 + y1));
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, ylabel, 0.0, 0.0, 0.5, 0.0);
    cairo_restore(cr);
}

/* A legend of n labels, label k at labels + k * stride (the label field of
 * an array of structs), in font size lfs: its box's width and height. */
static void legend_size(cairo_t *cr, const char *labels, size_t stride, int n, double lfs, double *bw,
                        double *bh)
{
    double tw = 0.0;
    for (int r = 0; r < n; r++) {
        cairo_text_extents_t te;
        cairo_text_extents(cr, labels + (size_t)r * stride, &te);
        if (te.x_advance > tw) tw = te.x_advance;
    }
    double row = 1.35 * lfs, sample = 2.2 * lfs, pad = 0.6 * lfs;
    *bw = pad + sample + 0.5 * lfs + tw + pad;
    *bh = 2 * pad + n * row - (row - lfs);
}

/* The legend drawn in its box at (bx, by): a sample of each curve (width
 * lw) and its label. xy, where given, says each row's style and colour
 * (tg_plot_xy); NULL: a plain line in the row's colour. */
static void legend_draw(cairo_t *cr, const char *labels, size_t stride, int n, double lfs, double lw,
                        double bx, double by, double bw, double bh, const tg_xy_series *xy)
{
    double row = 1.35 * lfs, sample = 2.2 * lfs, pad = 0.6 * lfs;
    cairo_rectangle(cr, bx, by, bw, bh);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    for (int r = 0; r < n; r++) {
        double yc = by + pad + r * row + 0.5 * lfs, rgb[3];
        tg_xy_style style = xy ? xy[r].style : TG_XY_LINE;
        tg_plot_colour(xy && xy[r].colour > 0 ? xy[r].colour - 1 : r, rgb);
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
        cairo_set_line_width(cr, lw);
        cairo_new_path(cr); /* the label's text leaves a current point */
        if (style == TG_XY_HOLLOW) {
            cairo_arc(cr, bx + pad + 0.5 * sample, yc, 1.6 * lw, 0, 2 * M_PI);
        } else {
            double dash[2] = {3.0 * lw, 2.0 * lw};
            cairo_set_dash(cr, dash, style == TG_XY_CURVE ? 2 : 0, 0.0);
            cairo_move_to(cr, bx + pad, yc);
            cairo_line_to(cr, bx + pad + sample, yc);
        }
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0.0);
        cairo_set_source_rgb(cr, 0, 0, 0);
        text_at(cr, labels + (size_t)r * stride, bx + pad + sample + 0.5 * lfs, yc, 0.0, 0.5);
    }
}

/* Curve length (in samples along each segment) inside the box. */
static int curve_hits(const tg_series *runs, int n, const tg_plot_map *m, int p, double bx,
                      double by, double bw, double bh)
{
    int hits = 0;
    for (int r = 0; r < n; r++) {
        const double *y = p == 0 ? runs[r].resident : runs[r].rate;
        double qx = 0, qy = 0;
        for (int i = 0; i < runs[r].n; i++) {
            double px, py;
            tg_plot_to_pixel(m, p, runs[r].t[i], y[i], &px, &py);
            int steps = i == 0 ? 1 : 1 + (int)(fabs(px - qx) + fabs(py - qy)) / 2;
            for (int k = 1; k <= steps; k++) {
                double f = (double)k / steps;
                double x = i == 0 ? px : qx + f * (px - qx), yy = i == 0 ? py : qy + f * (py - qy);
                hits += x >= bx && x <= bx + bw && yy >= by && yy <= by + bh;
            }
            qx = px;
            qy = py;
        }
    }
    return hits;
}

/* The legend's corner: the first of top right, bottom left, top left,
 * bottom right of the resident panel, then of the rate panel, that no
 * curve crosses, else the one crossed least. */
static void place_legend(const tg_series *runs, int n, const tg_plot_map *m, double bw, double bh,
                         double inset, double *bx, double *by)
{
    int best = -1, best_hits = 0;
    for (int c = 0; c < 8; c++) {
        int p = c / 4, corner = c % 4;
        int right = corner == 0 || corner == 3, topc = corner == 0 || corner == 2;
        double x = right ? m->px1[p] - bw - inset : m->px0[p] + inset;
        double y = topc ? m->py0[p] + inset : m->py1[p] - bh - inset;
        if (x < m->px0[p]) x = m->px0[p];
        int h = curve_hits(runs, n, m, p, x, y, bw, bh);
        if (best < 0 || h < best_hits) {
            best = c;
            best_hits = h;
            *bx = x;
            *by = y;
        }
        if (h == 0)
            break;
    }
}

/* A white picture of width x height for path, its font chosen; NULL with
 * err filled when the surface cannot be made. */
static cairo_t *blank_page(const char *path, int width, int height, cairo_surface_t **surf, tg_error *err)
{
    *surf = tg_viz_surface(path, width, height, err);
    if (!*surf)
        return NULL;
    cairo_t *cr = cairo_create(*surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    return cr;
}

tg_status tg_plot_draw(const tg_series *runs, int n, const char *title, int width, int height,
                       const char *path, tg_plot_map *map, tg_error *err)
{
    if (n < 1)
        return tg_error_set(err, TG_EINPUT, "nothing to plot");
    cairo_surface_t *surf;
    cairo_t *cr = blank_page(path, width, height, &surf, err);
    if (!cr)
        return err->code;

    double W = width, H = height;
    double fs = fmax(10.0, fmin(H * 0.03, W * 0.016));
    double top = title && title[0] ? 2.6 * fs : 1.2 * fs, bottom = 3.4 * fs;
    double left = 5.0 * fs, right = 1.2 * fs, gap = 5.6 * fs;
    double pw = (W - left - right - gap) / 2.0;

    double tmax = 0.0, rmax = 0.0, qmax = 0.0;
    for (int r = 0; r < n; r++)
        for (int i = 0; i < runs[r].n; i++) {
            if (runs[r].t[i] > tmax) tmax = runs[r].t[i];
            if (runs[r].resident[i] > rmax) rmax = runs[r].resident[i];
            if (runs[r].rate[i] > qmax) qmax = runs[r].rate[i];
        }
    double xtop, xstep, ytop[2], ystep[2];
    nice_range(tmax, &xtop, &xstep);
    nice_range(rmax * 1.05, &ytop[0], &ystep[0]);
    nice_range(qmax * 1.05, &ytop[1], &ystep[1]);
    tg_plot_map m;
    for (int p = 0; p < 2; p++) {
        m.px0[p] = floor(left + p * (pw + gap));
        m.px1[p] = floor(left + p * (pw + gap) + pw);
        m.py0[p] = floor(top);
        m.py1[p] = floor(H - bottom);
        m.x0[p] = 0.0;
        m.x1[p] = xtop;
        m.y0[p] = 0.0;
        m.y1[p] = ytop[p];
    }
    draw_panel(cr, &m, 0, xstep, ystep[0], fs, "time since opening (s)", "resident clusters");
    draw_panel(cr, &m, 1, xstep, ystep[1], fs, "time since opening (s)",
               "discharge rate (clusters/s)");

    /* curves, clipped to their panels */
    double lw = fmax(2.0, H / 260.0);
    for (int p = 0; p < 2; p++) {
        cairo_save(cr);
        cairo_rectangle(cr, m.px0[p], m.py0[p], m.px1[p] - m.px0[p], m.py1[p] - m.py0[p]);
        cairo_clip(cr);
        cairo_set_line_width(cr, lw);
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
        for (int r = 0; r < n; r++) {
            double rgb[3];
            tg_plot_colour(r, rgb);
            cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
            const double *y = p == 0 ? runs[r].resident : runs[r].rate;
            for (int i = 0; i < runs[r].n; i++) {
                double px, py;
                tg_plot_to_pixel(&m, p, runs[r].t[i], y[i], &px, &py);
                if (i == 0) cairo_move_to(cr, px, py);
                else cairo_line_to(cr, px, py);
            }
            cairo_stroke(cr);
        }
        cairo_restore(cr);
    }

    /* legend, in the panel corner that the curves cross least */
    double lfs = fs * (n > 8 ? 0.75 : 0.9);
    cairo_set_font_size(cr, lfs);
    double bw, bh, bx = 0.0, by = 0.0;
    legend_size(cr, runs[0].label, sizeof runs[0], n, lfs, &bw, &bh);
    place_legend(runs, n, &m, bw, bh, 0.6 * fs, &bx, &by);
    legend_draw(cr, runs[0].label, sizeof runs[0], n, lfs, lw, bx, by, bw, bh, NULL);

    if (title && title[0]) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_font_size(cr, 1.2 * fs);
        text_at(cr, title, 0.5 * W, 0.6 * fs, 0.5, 0.0);
    }
    if (map)
        *map = m;
    return tg_viz_finish(cr, surf, path, err);
}

/* ---- one panel of points -------------------------------------------------------- */

tg_status tg_plot_xy(const tg_xy_series *s, int n, const char *title, const char *xlabel,
                     const char *ylabel, int width, int height, const char *path, tg_error *err)
{
    if (n < 1)
        return tg_error_set(err, TG_EINPUT, "nothing to plot");
    cairo_surface_t *surf;
    cairo_t *cr = blank_page(path, width, height, &surf, err);
    if (!cr)
        return err->code;
    double W = width, H = height;
    double fs = fmax(10.0, fmin(H * 0.035, W * 0.025));
    double top = title && title[0] ? 2.6 * fs : 1.2 * fs, bottom = 3.4 * fs;
    double left = 5.8 * fs, right = 1.2 * fs;
    double xmax = 0.0, ymax = 0.0;
    for (int r = 0; r < n; r++)
        for (int i = 0; i < s[r].n; i++) {
            double e = s[r].err && isfinite(s[r].err[i]) ? s[r].err[i] : 0.0;
            if (isfinite(s[r].x[i]) && s[r].x[i] > xmax) xmax = s[r].x[i];
            if (isfinite(s[r].y[i]) && s[r].y[i] + e > ymax) ymax = s[r].y[i] + e;
        }
    tg_plot_map m;
    double xstep, ystep;
    m.x0[0] = m.y0[0] = 0.0;
    nice_range(xmax * 1.05, &m.x1[0], &xstep);
    nice_range(ymax * 1.05, &m.y1[0], &ystep);
    m.px0[0] = floor(left);
    m.px1[0] = floor(W - right);
    m.py0[0] = floor(top);
    m.py1[0] = floor(H - bottom);
    draw_panel(cr, &m, 0, xstep, ystep, fs, xlabel, ylabel);
    double lw = fmax(2.0, H / 300.0), mk = 1.6 * lw, cap = 2.5 * lw;
    cairo_save(cr);
    cairo_rectangle(cr, m.px0[0], m.py0[0], m.px1[0] - m.px0[0], m.py1[0] - m.py0[0]);
    cairo_clip(cr);
    for (int r = 0; r < n; r++) {
        double rgb[3];
        tg_plot_colour(s[r].colour > 0 ? s[r].colour - 1 : r, rgb);
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
        cairo_set_line_width(cr, lw);
        if (s[r].style == TG_XY_HOLLOW) {
            for (int i = 0; i < s[r].n; i++) {
                if (!isfinite(s[r].x[i]) || !isfinite(s[r].y[i]))
                    continue;
                double px, py;
                tg_plot_to_pixel(&m, 0, s[r].x[i], s[r].y[i], &px, &py);
                cairo_new_sub_path(cr);
                cairo_arc(cr, px, py, mk, 0, 2 * M_PI);
            }
            cairo_stroke(cr);
            continue;
        }
        double dash[2] = {3.0 * lw, 2.0 * lw};
        cairo_set_dash(cr, dash, s[r].style == TG_XY_CURVE ? 2 : 0, 0.0);
        int pen = 0;
        for (int i = 0; i < s[r].n; i++) {
            if (!isfinite(s[r].x[i]) || !isfinite(s[r].y[i])) {
                pen = 0; /* a missing point breaks the line */
                continue;
            }
            double px, py;
            tg_plot_to_pixel(&m, 0, s[r].x[i], s[r].y[i], &px, &py);
            if (pen) cairo_line_to(cr, px, py);
            else cairo_move_to(cr, px, py);
            pen = 1;
        }
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0.0);
        if (s[r].style == TG_XY_CURVE)
            continue;
        for (int i = 0; i < s[r].n; i++) {
            if (!isfinite(s[r].x[i]) || !isfinite(s[r].y[i]))
                continue;
            double px, py, qx, qy;
            tg_plot_to_pixel(&m, 0, s[r].x[i], s[r].y[i], &px, &py);
            cairo_arc(cr, px, py, mk, 0, 2 * M_PI);
            cairo_fill(cr);
            double e = s[r].err ? s[r].err[i] : NAN;
            if (isfinite(e) && e > 0.0) {
                tg_plot_to_pixel(&m, 0, s[r].x[i], s[r].y[i] + e, &qx, &qy);
                double dy = py - qy;
                cairo_set_line_width(cr, 0.6 * lw);
                cairo_move_to(cr, px, py - dy);
                cairo_line_to(cr, px, py + dy);
                cairo_move_to(cr, px - cap, py - dy);
                cairo_line_to(cr, px + cap, py - dy);
                cairo_move_to(cr, px - cap, py + dy);
                cairo_line_to(cr, px + cap, py + dy);
                cairo_stroke(cr);
            }
        }
    }
    cairo_restore(cr);
    /* legend, top right */
    double lfs = 0.8 * fs;
    cairo_set_font_size(cr, lfs);
    double bw, bh;
    legend_size(cr, s[0].label, sizeof s[0], n, lfs, &bw, &bh);
    legend_draw(cr, s[0].label, sizeof s[0], n, lfs, lw, m.px1[0] - bw - 0.6 * fs, m.py0[0] + 0.6 * fs, bw, bh,
                s);
    if (title && title[0]) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_font_size(cr, 1.1 * fs);
        text_at(cr, title, 0.5 * W, 0.6 * fs, 0.5, 0.0);
    }
    return tg_viz_finish(cr, surf, path, err);
}
