/* tangle gather: a study's finished runs (the copies tangle study keeps in
 * RESULTS/runs/) into RESULTS/results.csv, RESULTS/groups.csv and the
 * figures (docs/study-files.md). */
#include "cli.h"
#include "study.h"
#include "viz.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The steady window: from [study] window_start after the opening (1 s:
 * the stream below the outlet forms) to the earliest of the run's end, the
 * time 80 % of the settled bed had left, and, for a run that arched, its
 * last exit. */

typedef struct {
    char name[160], dir[2300], family[32], fam_file[32], delta[16], shapes[256], settle_end[64],
        end_reason[128], commit[64], hash[32];
    double angle, outlet;  /* angle NAN for spheres */
    long seed;
    int clusters, discharged, arched;
    double height, packing, t_open, t_after, t50, t90, rate2080, rate10, mass_per;
    double f5, f10, f20, fend, m10, t_arch, ent_mean, ent_frac, wall, ssps;
    double t_last;        /* the last exit, s after opening: a flow that stopped shows here */
    double w0, w1, wrate; /* the steady window and its rate, clusters/s */
    double d_v;           /* volume-equivalent diameter of the shape, m */
    double rho_b;         /* settled bulk density: packing x particle density, kg/m^3 */
} row;

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = '\0';
    fclose(f);
    return s;
}

/* "key value" of a summary: the value's text ("" if absent). */
static void value_text(const char *text, const char *key, char *out, size_t n)
{
    size_t l = strlen(key);
    out[0] = '\0';
    for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
        if (!strncmp(p, key, l) && p[l] == ' ') {
            snprintf(out, n, "%.*s", (int)strcspn(p + l + 1, "\n"), p + l + 1);
            return;
        }
}

/* Its number; NAN where the summary says "-" (it does not exist) or has no such key. */
static double value(const char *text, const char *key)
{
    char v[256], *end;
    value_text(text, key, v, sizeof v);
    double d = strtod(v, &end);
    return end == v ? NAN : d;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The exit times of clusters.csv (column exit_time_s), sorted; their count. */
static int exit_times(const char *dir, double **out)
{
    char path[2400];
    snprintf(path, sizeof path, "%s/clusters.csv", dir);
    char *text = slurp(path);
    *out = NULL;
    if (!text)
        return -1;
    int col = -1, k = 0;
    for (char *p = text; *p && *p != '\n'; k++) {
        if (!strncmp(p, "exit_time_s", 11) && (p[11] == ',' || p[11] == '\n'))
            col = k;
        p += strcspn(p, ",\n");
        if (*p == ',') p++;
    }
    int n = 0, cap = 1024;
    double *t = malloc((size_t)cap * sizeof *t);
    for (char *p = strchr(text, '\n'); col >= 0 && t && p && *++p; p = strchr(p, '\n')) {
        /* the shape column is quoted and holds commas */
        char *q = p;
        int f = 0, quoted = 0;
        while (*q && *q != '\n' && f < col) {
            if (*q == '"') quoted = !quoted;
            else if (*q == ',' && !quoted) f++;
            q++;
        }
        if (f == col && *q != ',' && *q != '\n' && *q) {
            if (n == cap) {
                double *nt = realloc(t, (size_t)(cap *= 2) * sizeof *t);
                if (!nt) break;
                t = nt;
            }
            t[n++] = atof(q);
        }
    }
    free(text);
    if (t)
        qsort(t, (size_t)n, sizeof *t, cmp_double);
    *out = t;
    return t ? n : -1;
}

/* Exits at or before time x (s after opening). */
static int exits_by(const double *t, int n, double x)
{
    int k = 0;
    while (k < n && t[k] <= x)
        k++;
    return k;
}

/* family, aspect ratio and angle from a summary's shapes line ("u(2:6,90) 1") */
static void classify(row *r)
{
    char kind[8] = "";
    int a = 0, b = 0;
    double ang = NAN;
    r->angle = NAN;
    snprintf(r->delta, sizeof r->delta, "-");
    if (sscanf(r->shapes, " %7[a-z] ( %d : %d , %lf )", kind, &a, &b, &ang) == 4 &&
        (!strcmp(kind, "u") || !strcmp(kind, "z"))) {
        snprintf(r->family, sizeof r->family, "%s %d:%d", kind, a, b);
        snprintf(r->fam_file, sizeof r->fam_file, "%s-%d-%d", kind, a, b);
        snprintf(r->delta, sizeof r->delta, "%d:%d", a, b);
        r->angle = ang;
    } else if (!strncmp(r->shapes, "sphere", 6)) {
        snprintf(r->family, sizeof r->family, "spheres");
        snprintf(r->fam_file, sizeof r->fam_file, "spheres");
    } else {
        snprintf(r->family, sizeof r->family, "%.*s", (int)strcspn(r->shapes, " "), r->shapes);
        snprintf(r->fam_file, sizeof r->fam_file, "other");
    }
}

/* One finished run's row; -1 if its files are not there or not whole. */
static int read_row(const char *kd, const char *name, double window_start, row *r)
{
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->dir, sizeof r->dir, "%s", kd);
    char path[2400];
    snprintf(path, sizeof path, "%s/summary.txt", kd);
    char *s = slurp(path);
    snprintf(path, sizeof path, "%s/study.txt", kd);
    char *st = slurp(path);
    if (!s || !st) {
        free(s);
        free(st);
        return -1;
    }
    value_text(s, "shapes", r->shapes, sizeof r->shapes);
    value_text(s, "settle_end", r->settle_end, sizeof r->settle_end);
    value_text(s, "end_reason", r->end_reason, sizeof r->end_reason);
    value_text(st, "case_hash", r->hash, sizeof r->hash);
    value_text(st, "commit", r->commit, sizeof r->commit);
    r->commit[strcspn(r->commit, " ")] = '\0';
    r->seed = (long)value(st, "seed");
    classify(r);
    r->outlet = value(s, "outlet_diameter_m");
    r->clusters = (int)value(s, "settled_clusters");
    r->discharged = (int)value(s, "discharged_clusters");
    r->height = value(s, "settled_bed_height_m");
    r->packing = value(s, "settled_packing_fraction");
    r->t_open = value(s, "time_open_s");
    r->t_after = value(s, "time_after_opening_s");
    r->t50 = value(s, "time_to_50pc_s");
    r->t90 = value(s, "time_to_90pc_s");
    r->rate2080 = value(s, "mean_discharge_rate_clusters_per_s");
    r->rate10 = value(s, "rate_first_10s_clusters_per_s");
    r->f5 = value(s, "discharged_fraction_5s");
    r->f10 = value(s, "discharged_fraction_10s");
    r->f20 = value(s, "discharged_fraction_20s");
    r->fend = value(s, "discharged_fraction_end");
    r->m10 = value(s, "discharged_mass_10s_kg");
    char arched[16];
    value_text(s, "arched", arched, sizeof arched);
    r->arched = !strcmp(arched, "yes");
    r->t_arch = value(s, "time_arched_s");
    r->ent_mean = value(s, "settled_entangled_mean");
    r->ent_frac = value(s, "settled_entangled_fraction");
    r->wall = value(s, "wall_time_s");
    r->ssps = value(s, "sphere_steps_per_s");
    double md = value(s, "discharged_mass_kg");
    r->mass_per = r->discharged > 0 ? md / r->discharged : NAN;
    /* the shape's volume-equivalent diameter and the bulk density, from
     * the case the run ran (its case.ini) */
    r->d_v = r->rho_b = NAN;
    tg_case c;
    tg_error err = {0};
    snprintf(path, sizeof path, "%s/case.ini", kd);
    if (tg_case_load(path, 0, NULL, &c, &err) == TG_OK) {
        tg_shape *sh;
        if (tg_shape_create(c.shape[0], c.radius, c.particle.density, &sh, &err) == TG_OK) {
            r->d_v = cbrt(6.0 * sh->volume / M_PI);
            tg_shape_free(sh);
        }
        r->rho_b = r->packing * c.particle.density;
    }
    free(s);
    free(st);
    double *t;
    int n = exit_times(kd, &t);
    if (n < 0)
        return -1;
    r->t_last = n > 0 ? t[n - 1] : NAN;
    /* the steady window */
    r->w0 = window_start;
    r->w1 = r->t_after;
    int i80 = (int)ceil(0.8 * r->clusters) - 1;
    if (i80 >= 0 && i80 < n && t[i80] < r->w1)
        r->w1 = t[i80];
    if (r->arched && n > 0 && r->t_last < r->w1)
        r->w1 = r->t_last;
    r->wrate = r->w1 > r->w0 ? (exits_by(t, n, r->w1) - exits_by(t, n, r->w0)) / (r->w1 - r->w0) : NAN;
    free(t);
    return 0;
}

/* A text field, quoted (RFC 4180) if it holds a comma or a quote. */
static void put_text(char **p, size_t *left, const char *t)
{
    int w;
    if (strpbrk(t, ",\"")) {
        char q[600];
        size_t m = 0;
        for (const char *c = t; *c && m + 2 < sizeof q; c++) {
            if (*c == '"') q[m++] = '"';
            q[m++] = *c;
        }
        q[m] = '\0';
        w = snprintf(*p, *left, "\"%s\",", q);
    } else {
        w = snprintf(*p, *left, "%s,", t);
    }
    if (w < 0 || (size_t)w >= *left)
        w = (int)*left - 1;
    *p += w;
    *left -= (size_t)w;
}

static void put_num(char **p, size_t *left, double v, const char *fmt)
{
    int w = isfinite(v) ? snprintf(*p, *left, fmt, v) : snprintf(*p, *left, "-");
    if (w < 0 || (size_t)w >= *left)
        w = (int)*left - 1;
    *p += w;
    *left -= (size_t)w;
    int c = snprintf(*p, *left, ",");
    *p += c;
    *left -= (size_t)c;
}

static const char *results_header =
    "run,family,delta,angle_deg,outlet_m,seed,clusters,settled_bed_height_m,packing_fraction,settle_end,"
    "window_start_s,window_end_s,rate_window_clusters_per_s,rate_window_kg_per_s,rate_20_80_clusters_per_s,"
    "rate_first_10s_clusters_per_s,t50_s,t90_s,discharged_fraction_5s,discharged_fraction_10s,"
    "discharged_fraction_20s,discharged_fraction_end,discharged_mass_10s_kg,time_after_opening_s,arched,"
    "time_arched_s,last_exit_s,end_reason,settled_entangled_mean,settled_entangled_fraction,wall_time_s,"
    "sphere_steps_per_s,commit,case_hash\n";

static void row_csv(const row *r, char *out, size_t n)
{
    char *p = out;
    size_t left = n;
    put_text(&p, &left, r->name);
    put_text(&p, &left, r->family);
    put_text(&p, &left, r->delta);
    put_num(&p, &left, r->angle, "%.6g");
    put_num(&p, &left, r->outlet, "%.6g");
    put_num(&p, &left, (double)r->seed, "%.0f");
    put_num(&p, &left, (double)r->clusters, "%.0f");
    put_num(&p, &left, r->height, "%.6g");
    put_num(&p, &left, r->packing, "%.6g");
    put_text(&p, &left, r->settle_end);
    put_num(&p, &left, r->w0, "%.6g");
    put_num(&p, &left, r->w1, "%.6g");
    put_num(&p, &left, r->wrate, "%.6g");
    put_num(&p, &left, r->wrate * r->mass_per, "%.6g");
    put_num(&p, &left, r->rate2080, "%.6g");
    put_num(&p, &left, r->rate10, "%.6g");
    put_num(&p, &left, r->t50, "%.6g");
    put_num(&p, &left, r->t90, "%.6g");
    put_num(&p, &left, r->f5, "%.6g");
    put_num(&p, &left, r->f10, "%.6g");
    put_num(&p, &left, r->f20, "%.6g");
    put_num(&p, &left, r->fend, "%.6g");
    put_num(&p, &left, r->m10, "%.6g");
    put_num(&p, &left, r->t_after, "%.6g");
    put_text(&p, &left, r->arched ? "yes" : "no");
    put_num(&p, &left, r->t_arch, "%.6g");
    put_num(&p, &left, r->t_last, "%.6g");
    put_text(&p, &left, r->end_reason);
    put_num(&p, &left, r->ent_mean, "%.6g");
    put_num(&p, &left, r->ent_frac, "%.6g");
    put_num(&p, &left, r->wall, "%.6g");
    put_num(&p, &left, r->ssps, "%.4g");
    snprintf(p, left, "%s,%s\n", r->commit, r->hash);
}

/* Runs of one shape: family and angle alike. */
static int same_shape(const row *a, const row *b)
{
    return !strcmp(a->family, b->family) &&
           ((isnan(a->angle) && isnan(b->angle)) || a->angle == b->angle);
}

/* Runs of one case over seeds: the shape and the outlet alike. */
static int same_group(const row *a, const row *b)
{
    return same_shape(a, b) && a->outlet == b->outlet;
}

typedef struct {
    row *first;
    int n, arched;
    double mean, sd, lo, hi, ent;
} group;

static int make_groups(row *rows, int nr, group *g)
{
    int ng = 0;
    for (int i = 0; i < nr; i++) {
        int k = 0;
        while (k < ng && !same_group(g[k].first, &rows[i]))
            k++;
        if (k == ng)
            g[ng++] = (group){&rows[i], 0, 0, 0, 0, INFINITY, -INFINITY, 0};
    }
    for (int k = 0; k < ng; k++) {
        double sum = 0.0, sq = 0.0, es = 0.0;
        int ne = 0;
        for (int i = 0; i < nr; i++) {
            if (!same_group(g[k].first, &rows[i]) || !isfinite(rows[i].wrate))
                continue;
            double v = rows[i].wrate;
            g[k].n++;
            g[k].arched += rows[i].arched;
            sum += v;
            sq += v * v;
            if (v < g[k].lo) g[k].lo = v;
            if (v > g[k].hi) g[k].hi = v;
            if (isfinite(rows[i].ent_mean)) {
                es += rows[i].ent_mean;
                ne++;
            }
        }
        g[k].mean = g[k].n ? sum / g[k].n : NAN;
        g[k].sd = g[k].n > 1 ? sqrt(fmax(0.0, (sq - sum * sum / g[k].n) / (g[k].n - 1))) : NAN;
        g[k].ent = ne ? es / ne : NAN;
    }
    return ng;
}

static int write_text(const char *path, const char *text)
{
    tg_error err = {0};
    if (tg_write_atomic(path, text, strlen(text), &err) != TG_OK) {
        fprintf(stderr, "tangle gather: %s\n", err.msg);
        return -1;
    }
    return 0;
}

/* Figures 4-7: resident clusters of a family at one outlet, the angles
 * overlaid, each run of the lowest seed, and the spheres at that outlet. */
static int plot_family(const char *res, row *rows, int nr, const char *fam, const char *fam_file, double outlet)
{
    tg_series ser[16];
    int ns = 0;
    tg_error err = {0};
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < nr && ns < 16; i++) {
            row *r = &rows[i];
            int mine = pass == 0 ? !strcmp(r->family, fam) : !strcmp(r->family, "spheres");
            if (!mine || r->outlet != outlet)
                continue;
            int lowest = 1; /* the lowest seed of its case */
            for (int j = 0; j < nr; j++)
                if (same_group(r, &rows[j]) && rows[j].seed < r->seed)
                    lowest = 0;
            if (!lowest || tg_series_load(r->dir, 0.5, &ser[ns], &err) != TG_OK)
                continue;
            ns++;
        }
    int rc = 0;
    if (ns > 0) {
        char path[2400], title[128];
        snprintf(path, sizeof path, "%s/resident-%s-out%g.png", res, fam_file, outlet);
        snprintf(title, sizeof title, "%s, outlet %g m", fam, outlet);
        if (tg_plot_draw(ser, ns, title, 1400, 560, path, NULL, &err) != TG_OK) {
            fprintf(stderr, "tangle gather: %s\n", err.msg);
            rc = -1;
        }
    }
    for (int k = 0; k < ns; k++)
        tg_series_free(&ser[k]);
    return rc;
}

/* Two-sided 95 % quantiles of Student's t for 1 .. 30 degrees of freedom. */
static double t95(int dof)
{
    static const double t[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
    return dof < 1 ? NAN : dof <= 30 ? t[dof - 1] : 1.96;
}

/* Beverloo's W = C rho_b sqrt(g) (D - k d)^(5/2), fitted for one shape. */
typedef struct {
    const row *first;     /* a run of the shape: its family and angle */
    int runs, outlets;    /* the runs and outlets fitted (arched ones left out) */
    double d, rho;        /* volume-equivalent diameter, m; mean settled bulk density, kg/m^3 */
    double C, C_lo, C_hi; /* C and its 95 % interval */
    double k, k_lo, k_hi; /* k and its 95 % interval */
    double arch_min;      /* the smallest outlet that arched, m; NAN if none */
    double mass_per;      /* kg a cluster, to draw the fit in clusters/s */
} bev_fit;

static const double gravity = 9.81;

/* The fit for each shape with three outlets or more that flowed (did not
 * arch): W^(2/5) is a straight line a D + b in D, with a = (C rho_b
 * sqrt(g))^(2/5) and b = -a k d, fitted by least squares over every run
 * (seeds too), W in kg/s over the steady window. 95 % intervals: a's from
 * Student's t, mapped to C; k's by the delta method from a's and b's
 * covariance. d is the volume-equivalent diameter, rho_b the mean settled
 * bulk density. Returns the number of fits written to fit (at most cap). */
static int beverloo_fits(const row *rows, int nr, bev_fit *fit, int cap)
{
    int nf = 0;
    for (int i = 0; i < nr && nf < cap; i++) {
        int first = 1;
        for (int j = 0; j < i; j++)
            if (same_shape(&rows[j], &rows[i]))
                first = 0;
        if (!first)
            continue;
        double sx = 0, sy = 0, sxx = 0, sxy = 0, rho = 0, d = NAN, arch_min = INFINITY, mass = NAN;
        int m = 0, nrho = 0, outlets = 0;
        double seen[64];
        for (int j = 0; j < nr; j++) {
            const row *r = &rows[j];
            if (!same_shape(r, &rows[i]))
                continue;
            if (r->arched && r->outlet < arch_min)
                arch_min = r->outlet;
            double w = r->wrate * r->mass_per;
            if (r->arched || !isfinite(w) || w <= 0.0)
                continue;
            double x = r->outlet, y = pow(w, 0.4);
            sx += x; sy += y; sxx += x * x; sxy += x * y;
            m++;
            int dup = 0;
            for (int k = 0; k < outlets; k++)
                dup |= seen[k] == x;
            if (!dup && outlets < 64)
                seen[outlets++] = x;
            if (isfinite(r->rho_b)) {
                rho += r->rho_b;
                nrho++;
            }
            d = r->d_v;
            mass = r->mass_per;
        }
        if (outlets < 3 || nrho == 0)
            continue;
        rho /= nrho;
        double den = m * sxx - sx * sx, a = (m * sxy - sx * sy) / den, b = (sy - a * sx) / m;
        double sse = 0.0;
        for (int j = 0; j < nr; j++) {
            const row *r = &rows[j];
            double w = r->wrate * r->mass_per;
            if (!same_shape(r, &rows[i]) || r->arched || !isfinite(w) || w <= 0.0)
                continue;
            double e = pow(w, 0.4) - (a * r->outlet + b);
            sse += e * e;
        }
        double s2 = m > 2 ? sse / (m - 2) : NAN, mx = sx / m;
        double var_a = s2 / (sxx - m * mx * mx), var_b = s2 * (1.0 / m + mx * mx / (sxx - m * mx * mx));
        double cov = -mx * var_a, tq = t95(m - 2);
        double scale = rho * sqrt(gravity);
        /* k = -b / (a d): dk/da = b / (a^2 d), dk/db = -1 / (a d) */
        double ka = b / (a * a * d), kb = -1.0 / (a * d);
        double sk = sqrt(fmax(0.0, ka * ka * var_a + kb * kb * var_b + 2 * ka * kb * cov));
        bev_fit *f = &fit[nf++];
        f->first = &rows[i];
        f->runs = m;
        f->outlets = outlets;
        f->d = d;
        f->rho = rho;
        f->C = pow(a, 2.5) / scale;
        f->C_lo = pow(fmax(0.0, a - tq * sqrt(var_a)), 2.5) / scale;
        f->C_hi = pow(a + tq * sqrt(var_a), 2.5) / scale;
        f->k = -b / (a * d);
        f->k_lo = f->k - tq * sk;
        f->k_hi = f->k + tq * sk;
        f->arch_min = isfinite(arch_min) ? arch_min : NAN;
        f->mass_per = mass;
    }
    return nf;
}

/* beverloo.csv's rows, appended to out. */
static void beverloo_csv(const bev_fit *fit, int nf, char *out, size_t n)
{
    for (int i = 0; i < nf; i++) {
        const bev_fit *f = &fit[i];
        size_t l = strlen(out);
        char *p = out + l;
        size_t left = n - l;
        put_text(&p, &left, f->first->family);
        put_num(&p, &left, f->first->angle, "%.6g");
        put_num(&p, &left, f->runs, "%.0f");
        put_num(&p, &left, f->outlets, "%.0f");
        put_num(&p, &left, f->d, "%.6g");
        put_num(&p, &left, f->rho, "%.6g");
        put_num(&p, &left, f->C, "%.4g");
        put_num(&p, &left, f->C_lo, "%.4g");
        put_num(&p, &left, f->C_hi, "%.4g");
        put_num(&p, &left, f->k, "%.4g");
        put_num(&p, &left, f->k_lo, "%.4g");
        put_num(&p, &left, f->k_hi, "%.4g");
        put_num(&p, &left, f->arch_min, "%.6g");
        p[-1] = '\n';
    }
}

/* The rate against the angle, a line per aspect ratio and outlet, of one
 * kind (u or z); or, by_outlet, against the outlet, a line per shape run
 * at three outlets or more, with its Beverloo fit (fit, nf) dashed and the
 * outlets where every run arched as hollow points, which the fit leaves
 * out. */
static int plot_rates(const char *path, const char *title, const char *xlabel, group *g, int ng, char kind,
                      int by_outlet, const bev_fit *fit, int nf)
{
    enum { NS = 16, NP = 64 };
    tg_xy_series s[NS];
    const row *shape[NS];
    int n = 0, hn[NS], src[NS]; /* src: the storage row of series j once compacted */
    double xs[NS][NP], ys[NS][NP], es[NS][NP], hx[NS][NP], hy[NS][NP];
    for (int k = 0; k < ng; k++) {
        const row *f = g[k].first;
        if (!by_outlet && (f->family[0] != kind || isnan(f->angle)))
            continue;
        char label[256];
        if (!by_outlet)
            snprintf(label, sizeof label, "%s, outlet %g m", f->family, f->outlet);
        else if (isnan(f->angle))
            snprintf(label, sizeof label, "%s", f->family);
        else
            snprintf(label, sizeof label, "%s %.0f", f->family, f->angle);
        int j = 0;
        while (j < n && strcmp(s[j].label, label))
            j++;
        if (j == n) {
            if (n == NS)
                continue;
            memset(&s[n], 0, sizeof s[n]);
            snprintf(s[n].label, sizeof s[n].label, "%s", label);
            s[n].x = xs[n];
            s[n].y = ys[n];
            s[n].err = es[n];
            shape[n] = f;
            hn[n] = 0;
            n++;
        }
        if (by_outlet && g[k].n > 0 && g[k].arched == g[k].n) {
            if (hn[j] < NP) { /* every run arched: a hollow point, left out of the fit */
                hx[j][hn[j]] = f->outlet;
                hy[j][hn[j]] = g[k].mean;
                hn[j]++;
            }
        } else if (s[j].n < NP) {
            xs[j][s[j].n] = by_outlet ? f->outlet : f->angle;
            ys[j][s[j].n] = g[k].mean;
            es[j][s[j].n] = g[k].sd;
            s[j].n++;
        }
    }
    int keep = 0; /* by outlet: only the shapes swept over three outlets or more */
    for (int j = 0; j < n; j++)
        if (!by_outlet || s[j].n + hn[j] >= 3) {
            s[keep] = s[j];
            shape[keep] = shape[j];
            src[keep++] = j;
        }
    n = keep;
    for (int j = 0; j < n; j++) /* in x order */
        for (int a = 1; a < s[j].n; a++)
            for (int b = a; b > 0 && s[j].x[b - 1] > s[j].x[b]; b--) {
                double t;
                t = s[j].x[b]; s[j].x[b] = s[j].x[b - 1]; s[j].x[b - 1] = t;
                t = s[j].y[b]; s[j].y[b] = s[j].y[b - 1]; s[j].y[b - 1] = t;
                t = s[j].err[b]; s[j].err[b] = s[j].err[b - 1]; s[j].err[b - 1] = t;
            }
    /* by outlet, after the lines: each one's arched outlets, and its fit
     * in clusters/s from D = k d to its largest outlet */
    double fx[NS][NP], fy[NS][NP];
    int lines = n;
    for (int j = 0; by_outlet && j < lines; j++) {
        char name[sizeof s[j].label]; /* a copy: s[j] and s[n] are one array */
        memcpy(name, s[j].label, sizeof name);
        name[sizeof name - 1] = '\0';
        if (hn[src[j]] > 0 && n < NS) {
            memset(&s[n], 0, sizeof s[n]);
            snprintf(s[n].label, sizeof s[n].label, "%.200s, arched (not fitted)", name);
            s[n].x = hx[src[j]];
            s[n].y = hy[src[j]];
            s[n].n = hn[src[j]];
            s[n].style = TG_XY_HOLLOW;
            s[n].colour = j + 1;
            n++;
        }
        for (int i = 0; i < nf && n < NS; i++) {
            const bev_fit *f = &fit[i];
            if (!same_shape(f->first, shape[j]) || !(f->mass_per > 0) || !isfinite(f->C) ||
                !isfinite(f->k) || s[j].n == 0)
                continue;
            double d0 = fmax(0.0, f->k * f->d), d1 = s[j].x[s[j].n - 1];
            if (!(d1 > d0))
                continue;
            memset(&s[n], 0, sizeof s[n]);
            snprintf(s[n].label, sizeof s[n].label, "%.200s, Beverloo fit", name);
            for (int q = 0; q < NP; q++) {
                double D = d0 + (d1 - d0) * q / (NP - 1.0);
                fx[j][q] = D;
                fy[j][q] = f->C * f->rho * sqrt(gravity) * pow(fmax(0.0, D - f->k * f->d), 2.5) / f->mass_per;
            }
            s[n].x = fx[j];
            s[n].y = fy[j];
            s[n].n = NP;
            s[n].style = TG_XY_CURVE;
            s[n].colour = j + 1;
            n++;
        }
    }
    if (n == 0) { /* nothing to draw: no figure, nor one left from an earlier gather */
        if (unlink(path) != 0 && errno != ENOENT) {
            fprintf(stderr, "tangle gather: cannot remove %s: %s\n", path, strerror(errno));
            return -1;
        }
        return 0;
    }
    tg_error err = {0};
    if (tg_plot_xy(s, n, title, xlabel, "steady-window rate (clusters/s)", 1000, 640, path,
                   &err) != TG_OK) {
        fprintf(stderr, "tangle gather: %s\n", err.msg);
        return -1;
    }
    return 0;
}

static int usage(void)
{
    fprintf(stderr, "usage: tangle gather STUDY.ini\n"
                    "  gathers the study's finished runs (RESULTS/runs/) into RESULTS/results.csv,\n"
                    "  RESULTS/groups.csv and its figures (docs/study-files.md)\n");
    return 2;
}

int cmd_gather(int argc, char **argv)
{
    if (argc != 1 || argv[0][0] == '-')
        return usage();
    study *s = malloc(sizeof *s);
    if (!s || study_load(argv[0], s)) {
        free(s);
        return 2;
    }
    int cap = 0;
    for (int r = 0; r < s->nruns; r++)
        cap += s->run[r].nseeds;
    row *rows = calloc((size_t)cap, sizeof *rows);
    group *g = calloc((size_t)cap, sizeof *g);
    char *csv = malloc(600 + (size_t)cap * 1200);
    int nr = 0, missing = 0, rc = 0;
    if (!rows || !g || !csv) {
        fprintf(stderr, "tangle gather: out of memory\n");
        rc = 1;
        goto done;
    }
    for (int r = 0; r < s->nruns; r++)
        for (int k = 0; k < s->run[r].nseeds; k++) {
            tg_case c;
            char dir[2048], kd[2300], name[200];
            if (study_case(s, r, k, &c, dir, sizeof dir)) {
                rc = 2;
                goto done;
            }
            const char *base = strrchr(dir, '/');
            snprintf(name, sizeof name, "%s", base ? base + 1 : dir);
            snprintf(kd, sizeof kd, "%s/runs/%s", s->results_dir, name);
            if (read_row(kd, name, s->window_start, &rows[nr]) == 0)
                nr++;
            else
                fprintf(stderr, "%s%s", missing++ ? ", " : "tangle gather: not finished (tangle study runs them): ",
                        name);
        }
    if (missing)
        fprintf(stderr, "\n");
    strcpy(csv, results_header);
    for (int i = 0; i < nr; i++)
        row_csv(&rows[i], csv + strlen(csv), 1200);
    char path[2400];
    snprintf(path, sizeof path, "%s/results.csv", s->results_dir);
    if (tg_mkdir_p(s->results_dir) || write_text(path, csv)) {
        rc = 1;
        goto done;
    }
    int ng = make_groups(rows, nr, g);
    strcpy(csv, "family,delta,angle_deg,outlet_m,runs,rate_mean_clusters_per_s,rate_sd_clusters_per_s,"
                "rate_min,rate_max,arched_runs,settled_entangled_mean\n");
    for (int k = 0; k < ng; k++) {
        char *p = csv + strlen(csv);
        size_t left = 1200;
        const row *f = g[k].first;
        put_text(&p, &left, f->family);
        put_text(&p, &left, f->delta);
        put_num(&p, &left, f->angle, "%.6g");
        put_num(&p, &left, f->outlet, "%.6g");
        put_num(&p, &left, g[k].n, "%.0f");
        put_num(&p, &left, g[k].mean, "%.6g");
        put_num(&p, &left, g[k].sd, "%.6g");
        put_num(&p, &left, g[k].n ? g[k].lo : NAN, "%.6g");
        put_num(&p, &left, g[k].n ? g[k].hi : NAN, "%.6g");
        put_num(&p, &left, g[k].arched, "%.0f");
        put_num(&p, &left, g[k].ent, "%.6g");
        p[-1] = '\n';
    }
    snprintf(path, sizeof path, "%s/groups.csv", s->results_dir);
    if (write_text(path, csv)) {
        rc = 1;
        goto done;
    }
    strcpy(csv, "family,angle_deg,runs,outlets,d_v_m,rho_b_kg_per_m3,C,C_lo95,C_hi95,k,k_lo95,k_hi95,"
                "smallest_arched_outlet_m\n");
    bev_fit fit[64];
    int nf = beverloo_fits(rows, nr, fit, 64);
    beverloo_csv(fit, nf, csv, 600 + (size_t)cap * 1200);
    snprintf(path, sizeof path, "%s/beverloo.csv", s->results_dir);
    if (strchr(strchr(csv, '\n') + 1, '\n') && write_text(path, csv)) {
        rc = 1;
        goto done;
    }
    /* figures: per family and outlet, rate against angle, against outlet,
     * and each family's settled bed */
    for (int i = 0; i < nr; i++) {
        int seen = 0;
        for (int j = 0; j < i; j++)
            seen |= !strcmp(rows[j].family, rows[i].family) && rows[j].outlet == rows[i].outlet;
        if (!seen && strcmp(rows[i].family, "spheres") &&
            plot_family(s->results_dir, rows, nr, rows[i].family, rows[i].fam_file, rows[i].outlet))
            rc = 1;
        seen = 0;
        for (int j = 0; j < i; j++)
            seen |= !strcmp(rows[j].family, rows[i].family);
        char from[2400], to[2400];
        snprintf(from, sizeof from, "%s/settled.png", rows[i].dir);
        snprintf(to, sizeof to, "%s/settled-%s.png", s->results_dir, rows[i].fam_file);
        struct stat st;
        if (!seen && stat(from, &st) == 0) {
            char *png = NULL;
            FILE *f = fopen(from, "rb");
            size_t len = 0;
            if (f) {
                png = malloc((size_t)st.st_size + 1);
                len = png ? fread(png, 1, (size_t)st.st_size, f) : 0;
                fclose(f);
            }
            tg_error err = {0};
            if (!png || len != (size_t)st.st_size || tg_write_atomic(to, png, len, &err) != TG_OK) {
                fprintf(stderr, "tangle gather: cannot copy %s to %s\n", from, to);
                rc = 1;
            }
            free(png);
        }
    }
    snprintf(path, sizeof path, "%s/rate-vs-angle-u.png", s->results_dir);
    if (plot_rates(path, "u-particles: rate against the included angle", "included angle (degrees)", g, ng,
                   'u', 0, NULL, 0))
        rc = 1;
    snprintf(path, sizeof path, "%s/rate-vs-angle-z.png", s->results_dir);
    if (plot_rates(path, "z-particles: rate against the entangle angle", "entangle angle (degrees)", g, ng,
                   'z', 0, NULL, 0))
        rc = 1;
    snprintf(path, sizeof path, "%s/rate-vs-outlet.png", s->results_dir);
    if (plot_rates(path, "rate against the outlet diameter", "outlet diameter (m)", g, ng, 0, 1, fit, nf))
        rc = 1;
    fprintf(stderr, "tangle gather: %d of %d runs in %s/results.csv%s\n", nr, cap, s->results_dir,
            missing ? " (the others are not finished)" : "");
done:
    free(rows);
    free(g);
    free(csv);
    free(s);
    return rc;
}
