/* Mass properties of clusters (SPEC §1.4, §1.5) against computations made
 * independently here.
 *
 * (a) The 18 shapes of the paper (delta 2:6 and 3:4; u at 60, 90, 120, 150
 *     deg; z at 0, 45, 90, 135, 180 deg; R = 15 mm, rho = 1760): the sphere
 *     centres are built here from the SPEC §1.5 definitions, and mass, volume,
 *     centre of mass, inertia tensor (parallel-axis sum) and its eigenvalues
 *     (this file's own max-pivot Jacobi) are compared with tg_shape within
 *     1e-9 relative. Frame-invariant checks too: the distances of the sphere
 *     centres from the COM and all pairwise distances; the library's
 *     body-frame centres must have their COM at the origin and a diagonal
 *     inertia tensor equal to inertia[] (1e-9), with right-handed orthonormal
 *     axes (a mirror image would be a different particle). The spheres only
 *     touch (u(3:4,60) closes into a triangle whose tips touch exactly), so
 *     every shape must be flagged non-overlapping with rel_error = 0. u(2:6,90)
 *     must weigh 0.19905 kg (the number `tangle shape` prints), to 5e-5.
 * (b) Overlapping spheres against exact values: the union is computed by
 *     inclusion-exclusion (sum of spheres minus the lenses of overlapping
 *     pairs, valid without triple overlaps), each lens integrated as discs
 *     along its axis with Gauss-Legendre (exact for these polynomial
 *     integrands); and, for collinear chains, by discs of radius max_i rho_i(u)
 *     between the breakpoints where the largest disc changes (also exact).
 *     Two spheres at d = 1.2R (lens volume also against
 *     pi (4R + d)(2R - d)^2 / 12), a collinear chain of three unequal spheres
 *     and a bent chain of three (pairwise overlaps only: the library is exact,
 *     rel_error = 0, so within round-off 1e-12), and a chain of three that all
 *     overlap one another (grid integration): the library's volume, principal
 *     moments (relative) and COM (relative to its bounding radius) must be
 *     within its stated bound rel_error, which must be below 1e-3.
 * (c) A disconnected cluster and two coinciding spheres are refused by
 *     tg_shape_from_spheres with TG_EINPUT and a message.
 */
#include "check.h"
#include "tangle.h"
#include <stdlib.h>
#include <string.h>

#define MAXS 64

/* ---- raw moments: V, first moments, second moments int x_i x_j dV ------- */
typedef struct { double V, m1[3], m2[9]; } moments;

static void mom_add_sphere(moments *M, const double c[3], double r, double sign)
{
    double v = 4.0 / 3.0 * M_PI * r * r * r, own = 0.2 * v * r * r;
    M->V += sign * v;
    for (int i = 0; i < 3; i++) {
        M->m1[i] += sign * v * c[i];
        for (int j = 0; j < 3; j++)
            M->m2[3 * i + j] += sign * (v * c[i] * c[j] + (i == j ? own : 0.0));
    }
}

/* 5-point Gauss-Legendre on [a, b]: exact for polynomials of degree <= 9 */
static void gauss5(double a, double b, double x[5], double w[5])
{
    static const double t[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                0.5384693101056831, 0.9061798459386640};
    static const double g[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                0.4786286704993665, 0.2369268850561891};
    for (int i = 0; i < 5; i++) {
        x[i] = 0.5 * (a + b) + 0.5 * (b - a) * t[i];
        w[i] = 0.5 * (b - a) * g[i];
    }
}

/* Adds an axisymmetric solid of discs: axis through c with unit direction e,
 * profile integrals P = {int pi rho^2 du, int pi rho^2 u du,
 * int pi rho^2 u^2 du, int pi rho^4 / 4 du} with u measured from c. */
static void mom_add_axisym(moments *M, const double c[3], const double e[3], const double P[4],
                           double sign)
{
    double V = P[0], m1w[3], m2w[9];
    for (int i = 0; i < 3; i++)
        m1w[i] = P[1] * e[i];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m2w[3 * i + j] = P[2] * e[i] * e[j] + P[3] * ((i == j) - e[i] * e[j]);
    M->V += sign * V;
    for (int i = 0; i < 3; i++) {
        M->m1[i] += sign * (V * c[i] + m1w[i]);
        for (int j = 0; j < 3; j++)
            M->m2[3 * i + j] += sign * (V * c[i] * c[j] + c[i] * m1w[j] + m1w[i] * c[j] + m2w[3 * i + j]);
    }
}

/* profile integrals of rho^2(u) = r^2 - (u - u0)^2 on [a, b] */
static void profile_add(double P[4], double a, double b, double r, double u0)
{
    double x[5], w[5];
    gauss5(a, b, x, w);
    for (int k = 0; k < 5; k++) {
        double rho2 = r * r - (x[k] - u0) * (x[k] - u0);
        P[0] += w[k] * M_PI * rho2;
        P[1] += w[k] * M_PI * rho2 * x[k];
        P[2] += w[k] * M_PI * rho2 * x[k] * x[k];
        P[3] += w[k] * M_PI * rho2 * rho2 / 4.0;
    }
}

/* the lens (intersection) of two partly overlapping spheres */
static void mom_add_lens(moments *M, const double c1[3], double r1, const double c2[3], double r2,
                         double sign)
{
    double e[3], d = 0;
    for (int i = 0; i < 3; i++) {
        e[i] = c2[i] - c1[i];
        d += e[i] * e[i];
    }
    d = sqrt(d);
    for (int i = 0; i < 3; i++)
        e[i] /= d;
    double u0 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d); /* the radical plane */
    double P[4] = {0, 0, 0, 0};
    profile_add(P, d - r2, u0, r2, d); /* sphere 2's cap */
    profile_add(P, u0, r1, r1, 0.0);   /* sphere 1's cap */
    mom_add_axisym(M, c1, e, P, sign);
}

/* union by inclusion-exclusion; the caller guarantees no triple overlaps */
static void union_incl_excl(int n, const double *c, const double *r, moments *M)
{
    memset(M, 0, sizeof *M);
    for (int i = 0; i < n; i++)
        mom_add_sphere(M, c + 3 * i, r[i], 1.0);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double d2 = 0;
            for (int k = 0; k < 3; k++)
                d2 += (c[3 * i + k] - c[3 * j + k]) * (c[3 * i + k] - c[3 * j + k]);
            if (sqrt(d2) < r[i] + r[j])
                mom_add_lens(M, c + 3 * i, r[i], c + 3 * j, r[j], -1.0);
        }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* union of spheres centred on one axis (point c0, direction e, centres at
 * u[i]): discs of radius max_i rho_i(u), integrated piecewise between the
 * breakpoints where that maximum changes hands */
static void union_collinear(int n, const double c0[3], const double e[3], const double *u,
                            const double *r, moments *M)
{
    double bp[2 * MAXS + MAXS * MAXS];
    int nb = 0;
    for (int i = 0; i < n; i++) {
        bp[nb++] = u[i] - r[i];
        bp[nb++] = u[i] + r[i];
        for (int j = i + 1; j < n; j++)
            bp[nb++] = (r[j] * r[j] - r[i] * r[i] + u[i] * u[i] - u[j] * u[j]) / (2.0 * (u[i] - u[j]));
    }
    qsort(bp, (size_t)nb, sizeof *bp, cmp_double);
    double P[4] = {0, 0, 0, 0};
    for (int k = 0; k + 1 < nb; k++) {
        double a = bp[k], b = bp[k + 1];
        if (b <= a)
            continue;
        double mid = 0.5 * (a + b), best = 0.0;
        int arg = -1;
        for (int i = 0; i < n; i++) {
            double rho2 = r[i] * r[i] - (mid - u[i]) * (mid - u[i]);
            if (rho2 > best) {
                best = rho2;
                arg = i;
            }
        }
        if (arg >= 0)
            profile_add(P, a, b, r[arg], u[arg]);
    }
    memset(M, 0, sizeof *M);
    mom_add_axisym(M, c0, e, P, 1.0);
}

/* ---- mass properties from raw moments ---------------------------------- */

/* eigenvalues (ascending) of a symmetric 3x3: classical Jacobi, largest
 * off-diagonal element first */
static void eig3(const double A[9], double val[3])
{
    double a[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            a[i][j] = A[3 * i + j];
    for (int it = 0; it < 100; it++) {
        int p = 0, q = 1;
        if (fabs(a[0][2]) > fabs(a[p][q])) { p = 0; q = 2; }
        if (fabs(a[1][2]) > fabs(a[p][q])) { p = 1; q = 2; }
        double scale = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
        if (fabs(a[p][q]) <= 1e-18 * scale)
            break;
        double phi = 0.5 * atan2(2.0 * a[p][q], a[q][q] - a[p][p]);
        double cs = cos(phi), sn = sin(phi);
        /* a <- G^T a G with G the rotation in the (p, q) plane */
        for (int k = 0; k < 3; k++) {
            double akp = a[k][p], akq = a[k][q];
            a[k][p] = cs * akp - sn * akq;
            a[k][q] = sn * akp + cs * akq;
        }
        for (int k = 0; k < 3; k++) {
            double apk = a[p][k], aqk = a[q][k];
            a[p][k] = cs * apk - sn * aqk;
            a[q][k] = sn * apk + cs * aqk;
        }
    }
    for (int i = 0; i < 3; i++)
        val[i] = a[i][i];
    qsort(val, 3, sizeof *val, cmp_double);
}

typedef struct {
    double V, mass, com[3], I[9], princ[3];
} massprop;

static massprop props(const moments *M, double rho)
{
    massprop p;
    p.V = M->V;
    p.mass = rho * M->V;
    double c2[9];
    for (int i = 0; i < 3; i++)
        p.com[i] = M->m1[i] / M->V;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c2[3 * i + j] = M->m2[3 * i + j] - M->V * p.com[i] * p.com[j];
    double tr = c2[0] + c2[4] + c2[8];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            p.I[3 * i + j] = rho * ((i == j) * tr - c2[3 * i + j]);
    eig3(p.I, p.princ);
    return p;
}

/* ---- (a) the 18 shapes of the paper ------------------------------------- */

/* SPEC §1.5: a base row of b spheres along x at spacing s = 2R, starting at
 * the origin; each end carries an arm of a spheres counting the corner. */
static int build_shape(char kind, int a, int b, double ang_deg, double R, double *c)
{
    double s = 2.0 * R, th = ang_deg * M_PI / 180.0, dl[3], dr[3];
    int n = 0;
    for (int i = 0; i < b; i++) {
        c[3 * n] = i * s;
        c[3 * n + 1] = c[3 * n + 2] = 0.0;
        n++;
    }
    if (kind == 'u') { /* arms in the base plane, interior angle beta with the base */
        dl[0] = cos(th); dl[1] = sin(th); dl[2] = 0.0;
        dr[0] = -cos(th); dr[1] = sin(th); dr[2] = 0.0;
    } else { /* arms perpendicular to the base, the second turned by theta about x */
        dl[0] = 0.0; dl[1] = 1.0; dl[2] = 0.0;
        dr[0] = 0.0; dr[1] = cos(th); dr[2] = sin(th);
    }
    for (int k = 1; k < a; k++) {
        for (int d = 0; d < 3; d++)
            c[3 * n + d] = k * s * dl[d];
        n++;
        for (int d = 0; d < 3; d++)
            c[3 * n + d] = (d == 0 ? (b - 1) * s : 0.0) + k * s * dr[d];
        n++;
    }
    return n;
}

static double dist3(const double *x, const double *y)
{
    return sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                (x[2] - y[2]) * (x[2] - y[2]));
}

static void paper_shape(char kind, int a, int b, double ang)
{
    const double R = 0.015, rho = 1760.0, tol = 1e-9;
    char spec[64], what[160];
    snprintf(spec, sizeof spec, "%c(%d:%d,%g)", kind, a, b, ang);
    double c[3 * MAXS];
    int n = build_shape(kind, a, b, ang, R, c);
    /* the spheres must not overlap (touching allowed, to round-off) */
    double dmin = 1e300;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (dist3(c + 3 * i, c + 3 * j) < dmin)
                dmin = dist3(c + 3 * i, c + 3 * j);
    moments M;
    memset(&M, 0, sizeof M);
    for (int i = 0; i < n; i++)
        mom_add_sphere(&M, c + 3 * i, R, 1.0);
    massprop ex = props(&M, rho);

    tg_shape *sh;
    tg_error err;
    if (tg_shape_create(spec, R, rho, &sh, &err) != TG_OK) {
        snprintf(what, sizeof what, "%s created (%s)", spec, err.msg);
        CHECK(what, 0);
        return;
    }
    printf("%s: %d spheres, closest centres %.12g R; mass %.9g kg, moments %.9g %.9g %.9g kg m^2\n",
           spec, n, dmin / R, ex.mass, ex.princ[0], ex.princ[1], ex.princ[2]);
    snprintf(what, sizeof what, "%s: no two spheres overlap (closest centres >= 2R)", spec);
    CHECK(what, dmin >= 2.0 * R * (1.0 - 1e-12));
    snprintf(what, sizeof what, "%s: sphere count", spec);
    CHECK_ABS(what, sh->n, n, 0);
    snprintf(what, sizeof what, "%s: flagged non-overlapping, rel_error 0 (exact)", spec);
    CHECK(what, sh->overlapping == 0 && sh->rel_error == 0.0);
    snprintf(what, sizeof what, "%s: mass", spec);
    CHECK_REL(what, sh->mass, ex.mass, tol);
    snprintf(what, sizeof what, "%s: volume", spec);
    CHECK_REL(what, sh->volume, ex.V, tol);
    double size = (b - 1) * 2.0 * R + (a - 1) * 2.0 * R;
    snprintf(what, sizeof what, "%s: |COM - exact| (construction frame), m", spec);
    CHECK_ABS(what, dist3(sh->com_input, ex.com), 0.0, tol * size);
    for (int k = 0; k < 3; k++) {
        snprintf(what, sizeof what, "%s: principal moment %d", spec, k + 1);
        CHECK_REL(what, sh->inertia[k], ex.princ[k], tol);
    }
    /* frame-invariant: distances from the COM and pairwise, sorted */
    double dl[MAXS], de[MAXS], pl[MAXS * MAXS], pe[MAXS * MAXS], origin[3] = {0, 0, 0};
    int np = 0;
    for (int i = 0; i < n; i++) {
        dl[i] = dist3(sh->pos + 3 * i, origin);
        de[i] = dist3(c + 3 * i, ex.com);
        for (int j = i + 1; j < n; j++) {
            pl[np] = dist3(sh->pos + 3 * i, sh->pos + 3 * j);
            pe[np++] = dist3(c + 3 * i, c + 3 * j);
        }
    }
    qsort(dl, (size_t)n, sizeof *dl, cmp_double);
    qsort(de, (size_t)n, sizeof *de, cmp_double);
    qsort(pl, (size_t)np, sizeof *pl, cmp_double);
    qsort(pe, (size_t)np, sizeof *pe, cmp_double);
    double e1 = 0, e2 = 0;
    for (int i = 0; i < n; i++)
        e1 = fmax(e1, fabs(dl[i] - de[i]));
    for (int i = 0; i < np; i++)
        e2 = fmax(e2, fabs(pl[i] - pe[i]));
    snprintf(what, sizeof what, "%s: max error of sphere distances from the COM, m", spec);
    CHECK_ABS(what, e1, 0.0, tol * size);
    snprintf(what, sizeof what, "%s: max error of pairwise sphere distances (body frame), m", spec);
    CHECK_ABS(what, e2, 0.0, tol * size);
    /* the body frame: COM at the origin, inertia diagonal = inertia[] */
    moments B;
    memset(&B, 0, sizeof B);
    for (int i = 0; i < n; i++)
        mom_add_sphere(&B, sh->pos + 3 * i, sh->rad[i], 1.0);
    massprop bf = props(&B, rho);
    double off = fmax(fabs(bf.I[1]), fmax(fabs(bf.I[2]), fabs(bf.I[5])));
    snprintf(what, sizeof what, "%s: body-frame COM at the origin, m", spec);
    CHECK_ABS(what, dist3(bf.com, origin), 0.0, tol * size);
    snprintf(what, sizeof what, "%s: body-frame inertia off-diagonal / I3", spec);
    CHECK_ABS(what, off / ex.princ[2], 0.0, tol);
    for (int k = 0; k < 3; k++) {
        snprintf(what, sizeof what, "%s: body-frame I_%d%d = inertia[%d]", spec, k + 1, k + 1, k);
        CHECK_REL(what, bf.I[4 * k], sh->inertia[k], tol);
    }
    /* axes: orthonormal and right-handed */
    const double *x = sh->axes;
    double orth = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double dot = x[3 * i] * x[3 * j] + x[3 * i + 1] * x[3 * j + 1] + x[3 * i + 2] * x[3 * j + 2];
            orth = fmax(orth, fabs(dot - (i == j)));
        }
    double det = x[0] * (x[4] * x[8] - x[5] * x[7]) - x[1] * (x[3] * x[8] - x[5] * x[6]) +
                 x[2] * (x[3] * x[7] - x[4] * x[6]);
    snprintf(what, sizeof what, "%s: principal axes orthonormal", spec);
    CHECK_ABS(what, orth, 0.0, 1e-12);
    snprintf(what, sizeof what, "%s: principal axes right-handed (det = +1)", spec);
    CHECK_ABS(what, det, 1.0, 1e-12);
    /* the body-frame centres are the construction-frame centres moved */
    double emap = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double p = 0;
            for (int d = 0; d < 3; d++)
                p += x[3 * k + d] * (c[3 * i + d] - ex.com[d]);
            emap = fmax(emap, fabs(p - sh->pos[3 * i + k]));
        }
    snprintf(what, sizeof what, "%s: pos = axes (centre - com), m", spec);
    CHECK_ABS(what, emap, 0.0, tol * size);
    tg_shape_free(sh);
}

/* ---- (b) overlapping spheres --------------------------------------------- */

static void against_library(const char *name, int n, const double *c, const double *r,
                            const massprop *ex)
{
    tg_shape *sh;
    tg_error err;
    char what[200];
    if (tg_shape_from_spheres(name, n, c, r, 1760.0, &sh, &err) != TG_OK) {
        snprintf(what, sizeof what, "%s created (%s)", name, err.msg);
        CHECK(what, 0);
        return;
    }
    /* rel_error 0 states an exact (closed-form) result: then only round-off,
     * 1e-12, is allowed */
    double eb = sh->rel_error > 0.0 ? sh->rel_error : 1e-12;
    printf("%s: library volume %.12g m^3, moments %.12g %.12g %.12g, rel_error %.3g\n", name,
           sh->volume, sh->inertia[0], sh->inertia[1], sh->inertia[2], eb);
    printf("%s: exact   volume %.12g m^3, moments %.12g %.12g %.12g\n", name, ex->V,
           ex->princ[0], ex->princ[1], ex->princ[2]);
    snprintf(what, sizeof what, "%s: flagged overlapping", name);
    CHECK(what, sh->overlapping == 1);
    snprintf(what, sizeof what, "%s: stated error bound rel_error", name);
    CHECK(what, sh->rel_error >= 0.0 && sh->rel_error < 1e-3);
    snprintf(what, sizeof what, "%s: volume within rel_error", name);
    CHECK_REL(what, sh->volume, ex->V, eb);
    snprintf(what, sizeof what, "%s: mass = density x volume", name);
    CHECK_REL(what, sh->mass, 1760.0 * sh->volume, 1e-15);
    snprintf(what, sizeof what, "%s: |COM - exact| / bounding radius within rel_error", name);
    CHECK_ABS(what, dist3(sh->com_input, ex->com) / sh->bound_radius, 0.0, eb);
    for (int k = 0; k < 3; k++) {
        snprintf(what, sizeof what, "%s: principal moment %d within rel_error", name, k + 1);
        CHECK_REL(what, sh->inertia[k], ex->princ[k], eb);
    }
    tg_shape_free(sh);
}

static void overlapping(void)
{
    const double R = 0.015, rho = 1760.0;
    char what[200];
    /* two spheres, d = 1.2 R, along a generic direction */
    {
        double e[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}, c0[3] = {0.0013, -0.0021, 0.0007}, d = 1.2 * R;
        double c[6], r[2] = {R, R}, u[2] = {0.0, d};
        for (int k = 0; k < 3; k++) {
            c[k] = c0[k];
            c[3 + k] = c0[k] + d * e[k];
        }
        moments Ma, Mb, L;
        union_incl_excl(2, c, r, &Ma);
        union_collinear(2, c0, e, u, r, &Mb);
        memset(&L, 0, sizeof L);
        mom_add_lens(&L, c, R, c + 3, R, 1.0);
        double lens = M_PI * (4 * R + d) * (2 * R - d) * (2 * R - d) / 12.0;
        CHECK_REL("test's own lens volume (Gauss) vs pi (4R+d)(2R-d)^2/12", L.V, lens, 1e-13);
        CHECK_REL("two spheres: union volume vs 2 (4/3) pi R^3 - lens",
                  Ma.V, 2 * 4.0 / 3.0 * M_PI * R * R * R - lens, 1e-13);
        massprop pa = props(&Ma, rho), pb = props(&Mb, rho);
        /* closed form about the axis: halves of a sphere cut at the mid-plane */
        double h = d / 2, Iax = 0, Itr = 0;
        {
            /* one half: u in [-R, h] from its centre, x = u - h from the mid-plane */
            double x[5], w[5];
            gauss5(-R, h, x, w);
            for (int k = 0; k < 5; k++) {
                double rho2 = R * R - x[k] * x[k];
                Iax += 2 * rho * w[k] * M_PI * rho2 * rho2 / 2.0;
                Itr += 2 * rho * w[k] * (M_PI * rho2 * rho2 / 4.0 + M_PI * rho2 * (x[k] - h) * (x[k] - h));
            }
        }
        printf("two spheres d = 1.2R: exact volume %.12g m^3, I_axis %.12g, I_transverse %.12g kg m^2\n",
               pa.V, Iax, Itr);
        CHECK_REL("two spheres: inclusion-exclusion vs collinear discs, volume", pa.V, pb.V, 1e-13);
        CHECK_REL("two spheres: I_axis (smallest) vs half-sphere discs", pa.princ[0], Iax, 1e-12);
        CHECK_REL("two spheres: I_transverse vs half-sphere discs", pa.princ[1], Itr, 1e-12);
        CHECK_REL("two spheres: I_transverse (degenerate pair)", pa.princ[2], Itr, 1e-12);
        CHECK_REL("two spheres: collinear discs I_axis", pb.princ[0], Iax, 1e-12);
        CHECK_ABS("two spheres: COM at the midpoint, m", dist3(pa.com, (double[3]){
            c0[0] + h * e[0], c0[1] + h * e[1], c0[2] + h * e[2]}), 0.0, 1e-15);
        against_library("two spheres d=1.2R", 2, c, r, &pa);
    }
    /* three unequal spheres in a line (no overlap of the outer two) */
    {
        double e[3] = {0.48, -0.6, 0.64}, c0[3] = {-0.002, 0.001, 0.003};
        double r[3] = {R, 0.8 * R, 1.1 * R}, u[3] = {0.0, 1.5 * R, 3.1 * R}, c[9];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                c[3 * i + k] = c0[k] + u[i] * e[k];
        CHECK("collinear chain: outer spheres apart (no triple overlap)", u[2] - u[0] > r[0] + r[2]);
        moments Ma, Mb;
        union_incl_excl(3, c, r, &Ma);
        union_collinear(3, c0, e, u, r, &Mb);
        massprop pa = props(&Ma, rho), pb = props(&Mb, rho);
        /* closed-form lens of unequal spheres:
         * pi (r1 + r2 - d)^2 (d^2 + 2d r1 - 3r1^2 + 2d r2 + 6 r1 r2 - 3 r2^2) / (12 d) */
        double Vl = 0;
        for (int i = 0; i < 2; i++) {
            double r1 = r[i], r2 = r[i + 1], d = u[i + 1] - u[i];
            Vl += M_PI * (r1 + r2 - d) * (r1 + r2 - d) *
                  (d * d + 2 * d * r1 - 3 * r1 * r1 + 2 * d * r2 + 6 * r1 * r2 - 3 * r2 * r2) / (12 * d);
        }
        CHECK_REL("collinear chain: volume vs spheres minus closed-form lenses", pa.V,
                  4.0 / 3.0 * M_PI * (r[0] * r[0] * r[0] + r[1] * r[1] * r[1] + r[2] * r[2] * r[2]) - Vl,
                  1e-13);
        CHECK_REL("collinear chain: inclusion-exclusion vs discs, volume", pa.V, pb.V, 1e-13);
        for (int k = 0; k < 3; k++) {
            snprintf(what, sizeof what, "collinear chain: inclusion-exclusion vs discs, moment %d", k + 1);
            CHECK_REL(what, pa.princ[k], pb.princ[k], 1e-12);
        }
        CHECK_ABS("collinear chain: inclusion-exclusion vs discs, COM, m", dist3(pa.com, pb.com), 0.0, 1e-15);
        against_library("collinear chain R,0.8R,1.1R", 3, c, r, &pa);
    }
    /* three spheres in a line all overlapping one another (a triple
     * overlap): the library integrates on a grid and states a bound; the
     * reference is the collinear disc integration, exact here too */
    {
        double e[3] = {0.6, 0.0, 0.8}, c0[3] = {0.001, -0.002, 0.0};
        double r[3] = {R, R, 0.9 * R}, u[3] = {0.0, 0.9 * R, 1.7 * R}, c[9];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                c[3 * i + k] = c0[k] + u[i] * e[k];
        CHECK("triple chain: outer spheres overlap too", u[2] - u[0] < r[0] + r[2]);
        moments Mb;
        union_collinear(3, c0, e, u, r, &Mb);
        massprop pb = props(&Mb, rho);
        against_library("triple-overlap chain R,R,0.9R", 3, c, r, &pb);
    }
    /* three equal spheres bent by 100 degrees at the middle one */
    {
        double ang = 100.0 * M_PI / 180.0;
        double c[9] = {0.0, 0.0, 0.0, 1.4 * R, 0.0, 0.0, 0, 0, 0};
        double r[3] = {R, R, R};
        /* C from B at 1.7 R, making 100 deg with B->A, tilted out of plane */
        double dir[3] = {-cos(ang), sin(ang) * 0.8, sin(ang) * 0.6};
        for (int k = 0; k < 3; k++)
            c[6 + k] = c[3 + k] + 1.7 * R * dir[k];
        CHECK("bent chain: A and C apart (no triple overlap)", dist3(c, c + 6) > 2 * R);
        moments Ma;
        union_incl_excl(3, c, r, &Ma);
        massprop pa = props(&Ma, rho);
        double l1 = M_PI * (4 * R + 1.4 * R) * (0.6 * R) * (0.6 * R) / 12.0;
        double l2 = M_PI * (4 * R + 1.7 * R) * (0.3 * R) * (0.3 * R) / 12.0;
        CHECK_REL("bent chain: volume vs 3 spheres minus closed-form lenses", pa.V,
                  3 * 4.0 / 3.0 * M_PI * R * R * R - l1 - l2, 1e-13);
        against_library("bent chain 1.4R,1.7R,100deg", 3, c, r, &pa);
    }
}

/* ---- (c) refusals ------------------------------------------------------- */

static void refusals(void)
{
    const double R = 0.015;
    static tg_shape dummy;
    tg_shape *sh = &dummy; /* must be set to NULL */
    tg_error err;
    double c_apart[6] = {0, 0, 0, 2.5 * R, 0, 0}, r2[2] = {R, R};
    memset(&err, 0, sizeof err);
    tg_status st = tg_shape_from_spheres("apart", 2, c_apart, r2, 1760.0, &sh, &err);
    printf("disconnected: status %d, message: %s\n", st, err.msg);
    CHECK("disconnected cluster refused with TG_EINPUT", st == TG_EINPUT && err.code == TG_EINPUT);
    CHECK("disconnected cluster: a message, no shape", err.msg[0] != '\0' && sh == NULL);

    double c_same[9] = {0, 0, 0, 2 * R, 0, 0, 2 * R, 0, 0}, r3[3] = {R, R, R};
    memset(&err, 0, sizeof err);
    sh = &dummy;
    st = tg_shape_from_spheres("same", 3, c_same, r3, 1760.0, &sh, &err);
    printf("coinciding: status %d, message: %s\n", st, err.msg);
    CHECK("coinciding spheres refused with TG_EINPUT", st == TG_EINPUT && err.code == TG_EINPUT);
    CHECK("coinciding spheres: a message, no shape", err.msg[0] != '\0' && sh == NULL);

    /* touching exactly is connected */
    double c_touch[6] = {0, 0, 0, 2 * R, 0, 0};
    st = tg_shape_from_spheres("touch", 2, c_touch, r2, 1760.0, &sh, &err);
    CHECK("two touching spheres accepted", st == TG_OK);
    if (st == TG_OK)
        tg_shape_free(sh);
}

int main(void)
{
    const int ab[2][2] = {{2, 6}, {3, 4}};
    const double beta[4] = {60, 90, 120, 150}, theta[5] = {0, 45, 90, 135, 180};
    for (int i = 0; i < 2; i++) {
        for (int k = 0; k < 4; k++)
            paper_shape('u', ab[i][0], ab[i][1], beta[k]);
        for (int k = 0; k < 5; k++)
            paper_shape('z', ab[i][0], ab[i][1], theta[k]);
    }
    tg_shape *sh;
    tg_error err;
    if (tg_shape_create("u(2:6,90)", 0.015, 1760.0, &sh, &err) == TG_OK) {
        CHECK_REL("u(2:6,90) mass (tangle shape prints 0.19905 kg)", sh->mass, 0.19905, 5e-5);
        tg_shape_free(sh);
    } else {
        CHECK("u(2:6,90) created", 0);
    }
    overlapping();
    refusals();
    return check_done();
}
