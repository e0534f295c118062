/* shape.c: cluster templates (SPEC §1.5) and their mass properties (§1.4).
 *
 * Mass properties are exact sums where no two spheres overlap, and exact
 * (sum minus closed-form lenses) where overlaps are only pairwise. Where
 * three spheres overlap one another, the excess of the sum over the union is
 * integrated numerically: columns along z on an (x, y) grid, with the union
 * of each column's chords found exactly. Only the overlaps carry quadrature
 * error; its stated bound is explained at the call, and in docs/model.md.
 */
#include "shape.h"
#include "core/error.h"
#include "core/rotation.h"
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- numerical integration of the overlap excess ------------------------ */

typedef struct { double a, b; } interval;

static int cmp_interval(const void *pa, const void *pb)
{
    const interval *a = pa, *b = pb;
    return (a->a > b->a) - (a->a < b->a);
}

/* Moments (1, x, y, z, xx, yy, zz, xy, xz, yz) of sum-of-spheres minus union,
 * integrated with the midpoint rule on a res x res grid of z columns. */
static void excess_moments(int n, const double *c, const double *r, int res, double m[10])
{
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (int i = 0; i < n; i++)
        for (int d = 0; d < 2; d++) {
            if (c[3 * i + d] - r[i] < lo[d]) lo[d] = c[3 * i + d] - r[i];
            if (c[3 * i + d] + r[i] > hi[d]) hi[d] = c[3 * i + d] + r[i];
        }
    double hx = (hi[0] - lo[0]) / res, hy = (hi[1] - lo[1]) / res;
    interval *iv = malloc((size_t)n * sizeof *iv);
    memset(m, 0, 10 * sizeof *m);
    for (int ix = 0; ix < res; ix++) {
        double x = lo[0] + (ix + 0.5) * hx;
        for (int iy = 0; iy < res; iy++) {
            double y = lo[1] + (iy + 0.5) * hy;
            int k = 0;
            for (int i = 0; i < n; i++) {
                double dx = x - c[3 * i], dy = y - c[3 * i + 1];
                double h2 = r[i] * r[i] - dx * dx - dy * dy;
                if (h2 > 0.0) {
                    double h = sqrt(h2);
                    iv[k].a = c[3 * i + 2] - h;
                    iv[k].b = c[3 * i + 2] + h;
                    k++;
                }
            }
            if (k < 2)
                continue;
            /* excess along this column: sum of chords minus their union */
            double s0 = 0, s1 = 0, s2 = 0;
            for (int q = 0; q < k; q++) {
                s0 += iv[q].b - iv[q].a;
                s1 += 0.5 * (iv[q].b * iv[q].b - iv[q].a * iv[q].a);
                s2 += (iv[q].b * iv[q].b * iv[q].b - iv[q].a * iv[q].a * iv[q].a) / 3.0;
            }
            qsort(iv, (size_t)k, sizeof *iv, cmp_interval);
            double a = iv[0].a, b = iv[0].b;
            for (int q = 1; q <= k; q++) {
                if (q < k && iv[q].a <= b) {
                    if (iv[q].b > b) b = iv[q].b;
                    continue;
                }
                s0 -= b - a;
                s1 -= 0.5 * (b * b - a * a);
                s2 -= (b * b * b - a * a * a) / 3.0;
                if (q < k) { a = iv[q].a; b = iv[q].b; }
            }
            double w = hx * hy;
            m[0] += w * s0;
            m[1] += w * x * s0;
            m[2] += w * y * s0;
            m[3] += w * s1;
            m[4] += w * x * x * s0;
            m[5] += w * y * y * s0;
            m[6] += w * s2;
            m[7] += w * x * y * s0;
            m[8] += w * x * s1;
            m[9] += w * y * s1;
        }
    }
    free(iv);
}

/* Exact moments of the plain sum of the spheres. */
static void sum_moments(int n, const double *c, const double *r, double m[10])
{
    memset(m, 0, 10 * sizeof *m);
    for (int i = 0; i < n; i++) {
        double v = 4.0 / 3.0 * M_PI * r[i] * r[i] * r[i];
        double own = 0.2 * v * r[i] * r[i]; /* integral of x^2 over a centred ball */
        double x = c[3 * i], y = c[3 * i + 1], z = c[3 * i + 2];
        m[0] += v;
        m[1] += v * x; m[2] += v * y; m[3] += v * z;
        m[4] += v * x * x + own; m[5] += v * y * y + own; m[6] += v * z * z + own;
        m[7] += v * x * y; m[8] += v * x * z; m[9] += v * y * z;
    }
}

/* Moments of the lens where two spheres overlap, exactly: the lens is two
 * caps on either side of the radical plane, integrated as discs along the
 * axis with 4-point Gauss-Legendre, exact for these degree-4 polynomials.
 * Returns -1 if one sphere contains the other. */
static int lens_moments(const double *ci, double ri, const double *cj, double rj, double m[10])
{
    double u[3] = {cj[0] - ci[0], cj[1] - ci[1], cj[2] - ci[2]};
    double d = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    memset(m, 0, 10 * sizeof *m);
    if (d >= ri + rj)
        return 0;
    if (d <= fabs(ri - rj))
        return -1;
    for (int k = 0; k < 3; k++) u[k] /= d;
    double xp = (d * d + ri * ri - rj * rj) / (2.0 * d);
    static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                 0.8611363115940526};
    static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                 0.3478548451374538};
    double V = 0, M1 = 0, Mxx = 0, Mt = 0;
    /* piece 0: cap of sphere i, x in [xp, ri]; piece 1: cap of j, x in [d - rj, xp] */
    double lo[2] = {xp, d - rj}, hi[2] = {ri, xp};
    for (int piece = 0; piece < 2; piece++) {
        double a = lo[piece], b = hi[piece], half = 0.5 * (b - a), mid = 0.5 * (a + b);
        for (int q = 0; q < 4; q++) {
            double x = mid + half * gx[q], w = half * gw[q];
            double rho2 = piece == 0 ? ri * ri - x * x : rj * rj - (x - d) * (x - d);
            double area = M_PI * rho2;
            V += w * area;
            M1 += w * x * area;
            Mxx += w * x * x * area;
            Mt += w * 0.25 * M_PI * rho2 * rho2;
        }
    }
    double cv[3];
    for (int k = 0; k < 3; k++) cv[k] = V * ci[k] + M1 * u[k];
    m[0] = V;
    m[1] = cv[0]; m[2] = cv[1]; m[3] = cv[2];
    /* integral of r r^T = V c c^T + M1 (c u^T + u c^T) + Mxx u u^T + Mt (1 - u u^T) */
    static const int ia[6] = {0, 1, 2, 0, 0, 1}, ib[6] = {0, 1, 2, 1, 2, 2};
    for (int e = 0; e < 6; e++) {
        int a = ia[e], b = ib[e];
        double uu = u[a] * u[b];
        m[4 + e] = V * ci[a] * ci[b] + M1 * (ci[a] * u[b] + u[a] * ci[b]) + Mxx * uu +
                   Mt * ((a == b ? 1.0 : 0.0) - uu);
    }
    return 0;
}

static int overlaps(const double *c, const double *r, int i, int j)
{
    double dx = c[3 * i] - c[3 * j], dy = c[3 * i + 1] - c[3 * j + 1], dz = c[3 * i + 2] - c[3 * j + 2];
    double rs = (r[i] + r[j]) * (1.0 - 1e-9);
    return dx * dx + dy * dy + dz * dz < rs * rs;
}

/* Exact moments of the union when overlaps are only pairwise (no three
 * spheres overlapping each other): sum minus lenses. Returns -1 otherwise. */
static int pairwise_union(int n, const double *c, const double *r, double m[10])
{
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (overlaps(c, r, i, j))
                for (int k = j + 1; k < n; k++)
                    if (overlaps(c, r, i, k) && overlaps(c, r, j, k))
                        return -1;
    sum_moments(n, c, r, m);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            if (!overlaps(c, r, i, j))
                continue;
            double l[10];
            if (lens_moments(c + 3 * i, r[i], c + 3 * j, r[j], l))
                return -1;
            for (int k = 0; k < 10; k++)
                m[k] -= l[k];
        }
    return 0;
}

/* Volume, centre and inertia tensor (about the centre, row-major) of the
 * union: res 0 exact (no overlaps, or only pairwise ones), res > 0 on a
 * res x res column grid. */
void tg_shape_mass_integrate(int n, const double *c, const double *r, double density, int res,
                             double *vol, double com[3], double I[9])
{
    double m[10], e[10];
    if (res == 0 && pairwise_union(n, c, r, m) == 0) {
        /* exact */
    } else if (res == 0) {
        sum_moments(n, c, r, m);
    } else {
        sum_moments(n, c, r, m);
        excess_moments(n, c, r, res, e);
        for (int k = 0; k < 10; k++)
            m[k] -= e[k];
    }
    double V = m[0];
    double cx = m[1] / V, cy = m[2] / V, cz = m[3] / V;
    /* second moments about the centre */
    double xx = m[4] - V * cx * cx, yy = m[5] - V * cy * cy, zz = m[6] - V * cz * cz;
    double xy = m[7] - V * cx * cy, xz = m[8] - V * cx * cz, yz = m[9] - V * cy * cz;
    *vol = V;
    com[0] = cx; com[1] = cy; com[2] = cz;
    I[0] = density * (yy + zz); I[1] = -density * xy; I[2] = -density * xz;
    I[3] = I[1]; I[4] = density * (xx + zz); I[5] = -density * yz;
    I[6] = I[2]; I[7] = I[5]; I[8] = density * (xx + yy);
}

/* Jacobi eigenvalues of a symmetric 3x3; vec rows are the eigenvectors. */
static void jacobi3(const double A_in[9], double val[3], double vec[9])
{
    double a[9];
    memcpy(a, A_in, sizeof a);
    double v[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = fabs(a[1]) + fabs(a[2]) + fabs(a[5]);
        double scale = fabs(a[0]) + fabs(a[4]) + fabs(a[8]);
        if (off <= 1e-17 * scale)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                double apq = a[3 * p + q];
                if (apq == 0.0)
                    continue;
                double theta = (a[3 * q + q] - a[3 * p + p]) / (2.0 * apq);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double cs = 1.0 / sqrt(t * t + 1.0), sn = t * cs;
                for (int k = 0; k < 3; k++) { /* A <- A J */
                    double akp = a[3 * k + p], akq = a[3 * k + q];
                    a[3 * k + p] = cs * akp - sn * akq;
                    a[3 * k + q] = sn * akp + cs * akq;
                }
                for (int k = 0; k < 3; k++) { /* A <- J^T A */
                    double apk = a[3 * p + k], aqk = a[3 * q + k];
                    a[3 * p + k] = cs * apk - sn * aqk;
                    a[3 * q + k] = sn * apk + cs * aqk;
                }
                for (int k = 0; k < 3; k++) { /* V <- V J (columns are vectors) */
                    double vkp = v[3 * k + p], vkq = v[3 * k + q];
                    v[3 * k + p] = cs * vkp - sn * vkq;
                    v[3 * k + q] = sn * vkp + cs * vkq;
                }
            }
    }
    int idx[3] = {0, 1, 2};
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (a[4 * idx[j]] < a[4 * idx[i]]) { int t = idx[i]; idx[i] = idx[j]; idx[j] = t; }
    for (int i = 0; i < 3; i++) {
        val[i] = a[4 * idx[i]];
        for (int k = 0; k < 3; k++)
            vec[3 * i + k] = v[3 * k + idx[i]];
    }
    /* right-handed: third axis = first x second */
    double *e0 = vec, *e1 = vec + 3, *e2 = vec + 6;
    double cx = e0[1] * e1[2] - e0[2] * e1[1], cy = e0[2] * e1[0] - e0[0] * e1[2],
           cz = e0[0] * e1[1] - e0[1] * e1[0];
    if (cx * e2[0] + cy * e2[1] + cz * e2[2] < 0)
        for (int k = 0; k < 3; k++) e2[k] = -e2[k];
}

/* ---- construction ------------------------------------------------------- */

static int connected(int n, const double *c, const double *r)
{
    int *seen = calloc((size_t)n, sizeof *seen), *stack = malloc((size_t)n * sizeof *stack);
    int top = 0, count = 0;
    if (!seen || !stack) { free(seen); free(stack); return 0; }
    seen[0] = 1;
    stack[top++] = 0;
    while (top) {
        int i = stack[--top];
        count++;
        for (int j = 0; j < n; j++) {
            if (seen[j]) continue;
            double dx = c[3 * i] - c[3 * j], dy = c[3 * i + 1] - c[3 * j + 1],
                   dz = c[3 * i + 2] - c[3 * j + 2];
            double touch = (r[i] + r[j]) * (1.0 + 1e-9);
            if (dx * dx + dy * dy + dz * dz <= touch * touch) {
                seen[j] = 1;
                stack[top++] = j;
            }
        }
    }
    free(seen);
    free(stack);
    return count == n;
}

tg_status tg_shape_from_spheres(const char *name, int n, const double *centres,
                                const double *radii, double density, tg_shape **out,
                                tg_error *err)
{
    *out = NULL;
    if (n < 1)
        return tg_error_set(err, TG_EINPUT, "shape %s: no spheres", name);
    if (!(density > 0.0))
        return tg_error_set(err, TG_EINPUT, "shape %s: density %g must be > 0", name, density);
    int overlap = 0;
    for (int i = 0; i < n; i++) {
        if (!(radii[i] > 0.0))
            return tg_error_set(err, TG_EINPUT, "shape %s: sphere %d has radius %g, must be > 0", name,
                        i + 1, radii[i]);
        for (int j = 0; j < i; j++) {
            double dx = centres[3 * i] - centres[3 * j], dy = centres[3 * i + 1] - centres[3 * j + 1],
                   dz = centres[3 * i + 2] - centres[3 * j + 2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            double rmin = radii[i] < radii[j] ? radii[i] : radii[j];
            if (d < 1e-6 * rmin)
                return tg_error_set(err, TG_EINPUT,
                            "shape %s: spheres %d and %d coincide (centres %.3g m apart); "
                            "every sphere needs its own centre",
                            name, j + 1, i + 1, d);
            if (d < (radii[i] + radii[j]) * (1.0 - 1e-9))
                overlap = 1;
        }
    }
    if (!connected(n, centres, radii))
        return tg_error_set(err, TG_EINPUT,
                    "shape %s: the spheres do not form one connected cluster "
                    "(each sphere must touch or overlap another)",
                    name);

    tg_shape *s = calloc(1, sizeof *s);
    if (!s)
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    s->pos = malloc(3 * (size_t)n * sizeof *s->pos);
    s->rad = malloc((size_t)n * sizeof *s->rad);
    s->chain = malloc((size_t)n * sizeof *s->chain);
    if (!s->pos || !s->rad || !s->chain) {
        tg_shape_free(s);
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    }
    snprintf(s->name, sizeof s->name, "%s", name);
    s->n = n;
    for (int i = 0; i < n; i++)
        s->chain[i] = i;
    s->density = density;
    s->overlapping = overlap;

    double vol, com[3], I[9], mm[10];
    if (!overlap || pairwise_union(n, centres, radii, mm) == 0) {
        tg_shape_mass_integrate(n, centres, radii, density, 0, &vol, com, I);
        s->rel_error = 0.0;
        s->overlapping = overlap;
    } else {
        /* Three or more spheres overlap one another: integrate the excess on
         * grids of 400, 566 and 800 columns a side and keep the finest. The
         * midpoint rule's error does not fall smoothly with the grid, so the
         * bound is three times the largest change, relative to the volume
         * and to the trace of the inertia tensor. */
        static const int res[2] = {400, 566};
        tg_shape_mass_integrate(n, centres, radii, density, 800, &vol, com, I);
        double scale = fabs(I[0]) + fabs(I[4]) + fabs(I[8]), e = 0.0;
        for (int g = 0; g < 2; g++) {
            double v1, c1[3], I1[9];
            tg_shape_mass_integrate(n, centres, radii, density, res[g], &v1, c1, I1);
            if (fabs(vol - v1) / vol > e) e = fabs(vol - v1) / vol;
            for (int k = 0; k < 9; k++)
                if (fabs(I[k] - I1[k]) / scale > e) e = fabs(I[k] - I1[k]) / scale;
        }
        s->rel_error = 3.0 * e;
    }
    double val[3], vec[9];
    jacobi3(I, val, vec);
    s->volume = vol;
    s->mass = density * vol;
    memcpy(s->inertia, val, sizeof val);
    memcpy(s->com_input, com, sizeof com);
    memcpy(s->axes, vec, sizeof vec);
    s->bound_radius = 0.0;
    for (int i = 0; i < n; i++) {
        double d[3] = {centres[3 * i] - com[0], centres[3 * i + 1] - com[1],
                       centres[3 * i + 2] - com[2]};
        double bsq = 0.0;
        for (int a = 0; a < 3; a++) {
            double p = vec[3 * a] * d[0] + vec[3 * a + 1] * d[1] + vec[3 * a + 2] * d[2];
            s->pos[3 * i + a] = p;
            bsq += p * p;
        }
        s->rad[i] = radii[i];
        if (sqrt(bsq) + radii[i] > s->bound_radius)
            s->bound_radius = sqrt(bsq) + radii[i];
    }
    *out = s;
    return TG_OK;
}

void tg_shape_free(tg_shape *s)
{
    if (!s)
        return;
    free(s->pos);
    free(s->rad);
    free(s->chain);
    free(s);
}

/* ---- the spec language --------------------------------------------------- */

static tg_status read_sphere_file(const char *spec, const char *path, double density,
                                  tg_shape **out, tg_error *err)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return tg_error_set(err, TG_EINPUT, "shape %s: cannot open %s: %s", spec, path, strerror(errno));
    int cap = 16, n = 0, line = 0;
    double *c = malloc(3 * (size_t)cap * sizeof *c), *r = malloc((size_t)cap * sizeof *r);
    char buf[512];
    tg_status st = TG_OK;
    struct stat sst;
    if (fstat(fileno(f), &sst) == 0 && !S_ISREG(sst.st_mode)) {
        fclose(f);
        free(c);
        free(r);
        return tg_error_set(err, TG_EINPUT, "shape %s: %s is not a regular file", spec, path);
    }
    while (c && r && fgets(buf, sizeof buf, f)) {
        line++;
        if (!buf[0]) {
            st = tg_error_set(err, TG_EINPUT, "%s:%d: not a text file (NUL byte)", path, line);
            break;
        }
        char *p = buf;
        while (isspace((unsigned char)*p)) p++;
        if (*p == '#' || *p == '\0')
            continue;
        double v[4];
        char tail[2];
        if (sscanf(p, "%lf %lf %lf %lf %1s", &v[0], &v[1], &v[2], &v[3], tail) != 4) {
            st = tg_error_set(err, TG_EINPUT,
                      "%s:%d: expected four numbers 'x y z radius' (metres, body frame)", path,
                      line);
            break;
        }
        if (!(v[3] > 0.0)) {
            st = tg_error_set(err, TG_EINPUT, "%s:%d: radius %g must be > 0", path, line, v[3]);
            break;
        }
        if (n == cap) {
            cap *= 2;
            double *nc = realloc(c, 3 * (size_t)cap * sizeof *c), *nr = realloc(r, (size_t)cap * sizeof *r);
            if (nc) c = nc;
            if (nr) r = nr;
            if (!nc || !nr) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
        }
        memcpy(c + 3 * n, v, 3 * sizeof *v);
        r[n++] = v[3];
    }
    fclose(f);
    if (st == TG_OK && (!c || !r))
        st = tg_error_set(err, TG_ENOMEM, "out of memory");
    if (st == TG_OK && n == 0)
        st = tg_error_set(err, TG_EINPUT, "%s: no spheres (lines 'x y z radius')", path);
    if (st == TG_OK)
        st = tg_shape_from_spheres(spec, n, c, r, density, out, err);
    free(c);
    free(r);
    return st;
}

tg_status tg_shape_create(const char *spec, double radius, double density, tg_shape **out,
                          tg_error *err)
{
    *out = NULL;
    if (!(radius > 0.0))
        return tg_error_set(err, TG_EINPUT, "shape %s: element radius %g must be > 0", spec, radius);
    while (isspace((unsigned char)*spec)) spec++;
    if (strncmp(spec, "file:", 5) == 0)
        return read_sphere_file(spec, spec + 5, density, out, err);

    char kind[16] = "";
    double c[3 * 64], r[64];
    int n = 0, consumed = 0, b_spheres = 0;
    const double s = 2.0 * radius; /* neighbouring spheres touch */
    if (sscanf(spec, " sphere %n", &consumed) >= 0 && consumed > 0 && spec[consumed] == '\0') {
        n = 1;
        c[0] = c[1] = c[2] = 0.0;
    } else if (sscanf(spec, " rod ( %d ) %n", &n, &consumed) == 1 && spec[consumed] == '\0') {
        if (n < 1 || n > 64)
            return tg_error_set(err, TG_EINPUT, "shape %s: rod length %d must be 1..64", spec, n);
        for (int i = 0; i < n; i++) {
            c[3 * i] = i * s;
            c[3 * i + 1] = c[3 * i + 2] = 0.0;
        }
    } else {
        int a = 0, b = 0;
        double ang = 0.0;
        consumed = 0;
        if (sscanf(spec, " %15[a-z] ( %d : %d , %lf ) %n", kind, &a, &b, &ang, &consumed) != 4 ||
            spec[consumed] != '\0' || (strcmp(kind, "u") && strcmp(kind, "z")))
            return tg_error_set(err, TG_EINPUT,
                        "shape '%s' not understood; use sphere, rod(n), u(a:b,beta_deg), "
                        "z(a:b,theta_deg) or file:PATH",
                        spec);
        if (a < 1 || b < 1 || a > 64 || b > 64 || b + 2 * (a - 1) > 64)
            return tg_error_set(err, TG_EINPUT,
                        "shape %s: aspect ratio a:b needs a >= 1, b >= 1 and b + 2(a-1) <= 64 "
                        "spheres",
                        spec);
        if (b < 2 && a > 1)
            return tg_error_set(err, TG_EINPUT, "shape %s: the base needs b >= 2 spheres to carry two arms",
                        spec);
        b_spheres = b;
        double th = ang * M_PI / 180.0;
        if (kind[0] == 'u' && !(ang > 0.0 && ang < 180.0))
            return tg_error_set(err, TG_EINPUT, "shape %s: included angle beta must be in (0, 180) degrees",
                        spec);
        if (kind[0] == 'z' && !(ang >= 0.0 && ang <= 180.0))
            return tg_error_set(err, TG_EINPUT, "shape %s: entangle angle theta must be in [0, 180] degrees",
                        spec);
        /* base along x from the left corner (0,0,0) to the right (b-1)s */
        for (int i = 0; i < b; i++) {
            c[3 * n] = i * s;
            c[3 * n + 1] = c[3 * n + 2] = 0.0;
            n++;
        }
        double dl[3], dr[3];
        if (kind[0] == 'u') {
            /* each arm makes the interior angle beta with the base */
            dl[0] = cos(th);  dl[1] = sin(th); dl[2] = 0.0;
            dr[0] = -cos(th); dr[1] = sin(th); dr[2] = 0.0;
        } else {
            /* arms perpendicular to the base; the right one turned by theta
             * about the base axis */
            dl[0] = 0.0; dl[1] = 1.0;      dl[2] = 0.0;
            dr[0] = 0.0; dr[1] = cos(th); dr[2] = sin(th);
        }
        for (int k = 1; k < a; k++) {
            for (int d = 0; d < 3; d++) c[3 * n + d] = k * s * dl[d];
            n++;
            for (int d = 0; d < 3; d++) c[3 * n + d] = (d == 0 ? (b - 1) * s : 0.0) + k * s * dr[d];
            n++;
        }
    }
    for (int i = 0; i < n; i++)
        r[i] = radius;
    tg_status st = tg_shape_from_spheres(spec, n, c, r, density, out, err);
    if (st == TG_OK && kind[0]) {
        /* u and z: the spheres were made base first, then the arms a sphere
         * at a time, left and right; the chain runs from the left arm's tip
         * along the base to the right arm's tip */
        int a = (n - b_spheres) / 2 + 1, m = 0, *ch = (*out)->chain;
        for (int k = a - 1; k >= 1; k--)
            ch[m++] = b_spheres + 2 * (k - 1);
        for (int i = 0; i < b_spheres; i++)
            ch[m++] = i;
        for (int k = 1; k < a; k++)
            ch[m++] = b_spheres + 2 * (k - 1) + 1;
    }
    return st;
}

tg_status tg_shape_write_vtk(const tg_shape *s, const char *path, tg_error *err)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return tg_error_set(err, TG_EIO, "cannot write %s: %s", tmp, strerror(errno));
    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
               "<PolyData>\n<Piece NumberOfPoints=\"%d\" NumberOfVerts=\"%d\">\n"
               "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            s->n, s->n);
    for (int i = 0; i < s->n; i++)
        fprintf(f, "%.9g %.9g %.9g\n", s->pos[3 * i], s->pos[3 * i + 1], s->pos[3 * i + 2]);
    fprintf(f, "</DataArray>\n</Points>\n<PointData Scalars=\"radius\">\n"
               "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n");
    for (int i = 0; i < s->n; i++)
        fprintf(f, "%.9g\n", s->rad[i]);
    fprintf(f, "</DataArray>\n</PointData>\n<Verts>\n"
               "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (int i = 0; i < s->n; i++)
        fprintf(f, "%d\n", i);
    fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    for (int i = 0; i < s->n; i++)
        fprintf(f, "%d\n", i + 1);
    fprintf(f, "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        return tg_error_set(err, TG_EIO, "cannot write %s", path);
    }
    return TG_OK;
}
