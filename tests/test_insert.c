/* Random insertion of clusters (src/bed/insert.c, tg_insert_batch).
 *
 * (1) No overlap at placement, in the default vessel (D = 0.6 m, 30 degree
 *     cone to a 0.36 m outlet, shutter at z = 0). Every element sphere's
 *     world position is recomputed here from the body's position and
 *     quaternion (tg_sim_body_get) and the shape's body-frame centres,
 *     independently of the sim's sphere arrays. Brute force over all pairs:
 *     no two spheres of different clusters closer than the sum of their
 *     radii, no sphere centre outside the vessel, no sphere closer to the
 *     profile (shutter, cone, cylinder) or the top than its radius, every COM
 *     inside the region asked for. Tolerance 1e-12 m (rounding of the
 *     recomputed positions). Cases:
 *      (a) a 50/50 u(2:6,90) / z(3:4,45) mix filled "as many as fit" into
 *          z = 0.1 .. 0.6 m;
 *      (b) then a second batch of 200 into the same region with no step in
 *          between: it must avoid the first batch;
 *      (c) a 50/50 sphere / u(2:6,90) mix filled as many as fit;
 *      (d) a sparse fill, 2000 clusters of a 0.3 / 0.7 mix in a 3 m vessel.
 *     In (a), (c), (d) the number share of the first shape is tested against
 *     its case fraction by a two-sided binomial test (normal approximation)
 *     at alpha = 0.001: |z| < 3.29.
 * (2) Orientations are uniform on SO(3) (Haar). 20000 clusters of the shape
 *     "sphere" (so that accepting a candidate cannot depend on its
 *     orientation) are inserted into a 2 m wide vessel; from each quaternion:
 *     the world direction of body axis 1, whose cos(polar angle) must be
 *     uniform on [-1, 1] and azimuth uniform on [0, 2 pi) (Kolmogorov-Smirnov),
 *     and the rotation angle omega = 2 acos|w|, whose density must be
 *     (1 - cos omega) / pi on [0, pi] (chi-square, 40 equiprobable bins).
 *     Each test rejects at alpha = 0.001; the seed is fixed, so the outcome is
 *     deterministic. The same statistics must accept a reference Haar sampler
 *     (normalised Gaussian 4-vectors) and must reject two biased samplers of
 *     the same size: normalised uniform-cube 4-vectors, and a uniform axis
 *     with a uniform angle on [0, pi]: so the test can fail.
 * (3) A region too small: 5 clusters into z = 0 .. 0.01 m (every cluster
 *     would cut the shutter) places 0 and says "placed 0 of 5 clusters" and
 *     names the region; an over-full batch says "placed K of N" with the K
 *     returned; a batch that fits leaves `why` empty.
 * (4) Determinism: two fresh runs with the same seed place bitwise the same
 *     clusters (shape, position, quaternion); another seed places different
 *     ones.
 */
#include "check.h"
#include "bed/insert.h"
#include "bed/run.h"
#include "step/sim.h"
#include "tangle.h"
#include <stdlib.h>
#include <string.h>

#define TOL_GEOM 1e-12 /* m: rounding of recomputed sphere positions */
#define ALPHA 0.001

/* ---- statistics ------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Kolmogorov's limiting distribution: P(sqrt(n) D > lambda). */
static double ks_q(double lambda)
{
    if (lambda < 0.2)
        return 1.0;
    double s = 0.0;
    for (int j = 1; j <= 100; j++) {
        double t = 2.0 * exp(-2.0 * j * j * lambda * lambda);
        s += (j % 2 ? t : -t);
        if (t < 1e-16)
            break;
    }
    return s < 0 ? 0 : (s > 1 ? 1 : s);
}

/* One-sample KS test of x[0..n) (sorted in place) against cdf. Returns the
 * p-value (Stephens' small-sample correction of the statistic). */
static double ks_test(double *x, int n, double (*cdf)(double), double *D_out)
{
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    double D = 0.0;
    for (int i = 0; i < n; i++) {
        double F = cdf(x[i]);
        double d1 = (double)(i + 1) / n - F, d2 = F - (double)i / n;
        if (d1 > D) D = d1;
        if (d2 > D) D = d2;
    }
    double sn = sqrt((double)n);
    if (D_out) *D_out = D;
    return ks_q((sn + 0.12 + 0.11 / sn) * D);
}

/* Regularised upper incomplete gamma Q(a, x) (series / continued fraction). */
static double gammq(double a, double x)
{
    if (x <= 0.0)
        return 1.0;
    double gln = lgamma(a);
    if (x < a + 1.0) {
        double ap = a, sum = 1.0 / a, del = sum;
        for (int k = 0; k < 1000; k++) {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if (fabs(del) < fabs(sum) * 1e-15)
                break;
        }
        return 1.0 - sum * exp(-x + a * log(x) - gln);
    }
    double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 1000; i++) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (fabs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-15)
            break;
    }
    return exp(-x + a * log(x) - gln) * h;
}

static double cdf_u11(double x) { return x <= -1 ? 0 : (x >= 1 ? 1 : 0.5 * (x + 1)); }
static double cdf_u2pi(double x) { return x <= 0 ? 0 : (x >= 2 * M_PI ? 1 : x / (2 * M_PI)); }
/* rotation angle of a Haar rotation: density (1 - cos w)/pi on [0, pi] */
static double cdf_omega(double w) { return w <= 0 ? 0 : (w >= M_PI ? 1 : (w - sin(w)) / M_PI); }

#define NBINS 40
/* Chi-square test of the omega sample against cdf_omega with NBINS
 * equiprobable bins (edges found by bisection). Returns the p-value. */
static double chi2_omega(const double *w, int n, double *chi2_out)
{
    double edge[NBINS + 1];
    edge[0] = 0.0;
    edge[NBINS] = M_PI;
    for (int k = 1; k < NBINS; k++) {
        double lo = 0.0, hi = M_PI, p = (double)k / NBINS;
        for (int it = 0; it < 100; it++) {
            double mid = 0.5 * (lo + hi);
            if (cdf_omega(mid) < p) lo = mid; else hi = mid;
        }
        edge[k] = 0.5 * (lo + hi);
    }
    long cnt[NBINS] = {0};
    for (int i = 0; i < n; i++) {
        int k = 0;
        while (k < NBINS - 1 && w[i] >= edge[k + 1]) k++;
        cnt[k]++;
    }
    double e = (double)n / NBINS, chi2 = 0.0;
    for (int k = 0; k < NBINS; k++)
        chi2 += (cnt[k] - e) * (cnt[k] - e) / e;
    if (chi2_out) *chi2_out = chi2;
    return gammq(0.5 * (NBINS - 1), 0.5 * chi2);
}

typedef struct {
    double p_cos, p_az, p_om, D_cos, D_az, chi2;
} haar_result;

/* The three uniformity statistics of n quaternions q[4n] (w, x, y, z). */
static haar_result haar_stats(const double *q, int n)
{
    double *a = malloc((size_t)n * sizeof *a), *b = malloc((size_t)n * sizeof *b),
           *c = malloc((size_t)n * sizeof *c);
    for (int i = 0; i < n; i++) {
        const double *p = q + 4 * i;
        double nn = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
        double w = p[0] / nn, x = p[1] / nn, y = p[2] / nn, z = p[3] / nn;
        /* first column of R(q): body axis 1 in the world frame */
        double e1[3] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
        a[i] = e1[2];
        double az = atan2(e1[1], e1[0]);
        b[i] = az < 0 ? az + 2 * M_PI : az;
        double aw = fabs(w) > 1 ? 1 : fabs(w);
        c[i] = 2.0 * acos(aw);
    }
    haar_result r;
    r.p_cos = ks_test(a, n, cdf_u11, &r.D_cos);
    r.p_az = ks_test(b, n, cdf_u2pi, &r.D_az);
    r.p_om = chi2_omega(c, n, &r.chi2);
    free(a);
    free(b);
    free(c);
    return r;
}

static void print_haar(const char *what, haar_result r)
{
    printf("     %s: cos(polar) KS D = %.5f p = %.3g; azimuth KS D = %.5f p = %.3g; "
           "omega chi2 = %.1f (%d dof) p = %.3g\n",
           what, r.D_cos, r.p_cos, r.D_az, r.p_az, r.chi2, NBINS - 1, r.p_om);
}

/* ---- runs and geometry --------------------------------------------------- */

static tg_run *make_run(int nov, char **ov)
{
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(NULL, nov, ov, &c, &err) != TG_OK) {
        printf("case: %s\n", err.msg);
        exit(2);
    }
    tg_run *run;
    if (tg_run_create(&c, NULL, &run, &err) != TG_OK) {
        printf("run: %s\n", err.msg);
        exit(2);
    }
    return run;
}

typedef struct {
    int n;
    double *x; /* 4 per sphere: x y z r */
    int *body;
} sphere_set;

/* World positions of every element sphere, from the bodies' states and the
 * shapes' body-frame centres (not from the sim's sphere arrays). */
static sphere_set world_spheres(const tg_sim *sim)
{
    sphere_set s = {0, NULL, NULL};
    int nb = tg_sim_body_count(sim), total = 0;
    for (int b = 0; b < nb; b++) {
        tg_body_state st;
        tg_sim_body_get(sim, b, &st);
        total += sim->shapes[st.shape]->n;
    }
    s.x = malloc(4 * (size_t)(total ? total : 1) * sizeof *s.x);
    s.body = malloc((size_t)(total ? total : 1) * sizeof *s.body);
    for (int b = 0; b < nb; b++) {
        tg_body_state st;
        tg_sim_body_get(sim, b, &st);
        const tg_shape *sh = sim->shapes[st.shape];
        double w = st.q[0], x = st.q[1], y = st.q[2], z = st.q[3];
        double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        for (int k = 0; k < sh->n; k++) {
            const double *p = sh->pos + 3 * k;
            for (int d = 0; d < 3; d++)
                s.x[4 * s.n + d] = st.pos[d] + m[3 * d] * p[0] + m[3 * d + 1] * p[1] + m[3 * d + 2] * p[2];
            s.x[4 * s.n + 3] = sh->rad[k];
            s.body[s.n] = b;
            s.n++;
        }
    }
    return s;
}

static void free_spheres(sphere_set *s)
{
    free(s->x);
    free(s->body);
}

/* Distance from (r, z) to the segment (r0, z0)-(r1, z1) in the half-plane. */
static double seg_dist(double r, double z, double r0, double z0, double r1, double z1)
{
    double br = r1 - r0, bz = z1 - z0;
    double t = ((r - r0) * br + (z - z0) * bz) / (br * br + bz * bz);
    if (t < 0) t = 0;
    if (t > 1) t = 1;
    double dr = r - (r0 + t * br), dz = z - (z0 + t * bz);
    return sqrt(dr * dr + dz * dz);
}

typedef struct {
    double min_gap;  /* smallest (distance - r_i - r_j) over spheres of different clusters */
    double min_wall; /* smallest (distance to the profile - r) */
    int outside;     /* sphere centres outside the vessel */
    int overlaps, wall_hits;
} geom_result;

/* Brute force over all pairs and the vessel profile of the run. */
static geom_result check_geometry(const tg_run *run, const sphere_set *s)
{
    geom_result g = {1e300, 1e300, 0, 0, 0};
    const double R = run->R, ro = run->r_out, zc = run->z_cone, zt = run->z_top;
    const double tc = tan(run->c.cone_angle_deg * M_PI / 180.0);
    for (int i = 0; i < s->n; i++) {
        const double *a = s->x + 4 * i;
        for (int j = i + 1; j < s->n; j++) {
            if (s->body[j] == s->body[i])
                continue;
            const double *b = s->x + 4 * j;
            double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
            double gap = sqrt(dx * dx + dy * dy + dz * dz) - a[3] - b[3];
            if (gap < g.min_gap) g.min_gap = gap;
            if (gap < -TOL_GEOM) g.overlaps++;
        }
        double rho = sqrt(a[0] * a[0] + a[1] * a[1]), z = a[2];
        /* inside: above the shutter, below the top, inside cone and cylinder */
        double rw = ro + z / tc;
        if (rw > R) rw = R;
        if (!(z > 0 && z < zt && rho < rw))
            g.outside++;
        double d = seg_dist(rho, z, 0, 0, ro, 0);
        double d2 = seg_dist(rho, z, ro, 0, R, zc), d3 = seg_dist(rho, z, R, zc, R, zt);
        if (d2 < d) d = d2;
        if (d3 < d) d = d3;
        /* the open top counts as a wall too: insertion keeps clusters below it */
        if (zt - z < d) d = zt - z;
        if (d - a[3] < g.min_wall) g.min_wall = d - a[3];
        if (d - a[3] < -TOL_GEOM) g.wall_hits++;
    }
    return g;
}

/* Two-sided binomial (normal approximation) z score of count k of n at p. */
static double binom_z(int k, int n, double p)
{
    return (k - n * p) / sqrt(n * p * (1 - p));
}

static const double Z_CRIT = 3.2905; /* two-sided alpha = 0.001 */

/* ---- (1) overlaps ---------------------------------------------------------- */

/* Brute-force geometry of everything in the run, as checks. */
static void check_run_geometry(const char *label, const tg_run *run)
{
    sphere_set s = world_spheres(run->sim);
    geom_result g = check_geometry(run, &s);
    char what[256];
    printf("     %s: %d spheres of %d clusters; smallest gap between clusters %.3e m, "
           "smallest clearance from the vessel %.3e m\n",
           label, s.n, tg_sim_body_count(run->sim), g.min_gap, g.min_wall);
    snprintf(what, sizeof what, "%s: sphere pairs of different clusters overlapping by > 1e-12 m", label);
    CHECK_ABS(what, g.overlaps, 0, 0);
    snprintf(what, sizeof what, "%s: sphere centres outside the vessel", label);
    CHECK_ABS(what, g.outside, 0, 0);
    snprintf(what, sizeof what, "%s: spheres cutting shutter, cone, cylinder or top by > 1e-12 m", label);
    CHECK_ABS(what, g.wall_hits, 0, 0);
    free_spheres(&s);
}

/* Centres of mass outside z_lo..z_hi, r <= R, of bodies b0 .. b1-1. */
static int com_outside(const tg_run *run, int b0, int b1, double z_lo, double z_hi)
{
    int out = 0;
    for (int b = b0; b < b1; b++) {
        tg_body_state st;
        tg_sim_body_get(run->sim, b, &st);
        double rho = sqrt(st.pos[0] * st.pos[0] + st.pos[1] * st.pos[1]);
        if (st.pos[2] < z_lo || st.pos[2] > z_hi || rho > run->R)
            out++;
        if (st.shape != run->shape_id[run->cl[st.id].shape])
            out++; /* the cluster record and the body disagree */
    }
    return out;
}

/* Share of shape 0 among clusters [0, n) against fraction p. */
static void check_share(const char *label, const tg_run *run, int n, double p)
{
    int k = 0;
    for (int i = 0; i < n; i++)
        k += run->cl[i].shape == 0;
    double z = binom_z(k, n, p);
    printf("     %s: %d of %d are %s (fraction %.4f, case %.2f), binomial z = %.2f\n", label, k, n,
           run->c.shape[0], (double)k / n, p, z);
    char what[256];
    snprintf(what, sizeof what, "%s: share of %s, two-sided binomial |z| (alpha 0.001)", label,
             run->c.shape[0]);
    CHECK_ABS(what, z, 0.0, Z_CRIT);
}

static void test_no_overlap(void)
{
    const double z_lo = 0.1, z_hi = 0.6;
    char why[512], want[64];

    /* (a) the region filled until 200 tries in a row fail */
    char *ov[] = {"particles.shapes=u(2:6,90) 0.5, z(3:4,45) 0.5", "particles.count=3000"};
    tg_run *run = make_run(2, ov);
    int placed = tg_insert_batch(run, 0, z_lo, z_hi, why, sizeof why);
    printf("     dense u/z fill: why: %s\n", why);
    snprintf(want, sizeof want, "placed %d of 3000 clusters", placed);
    CHECK("dense u/z fill: stops when full and says so", placed > 0 && strstr(why, want));
    CHECK_ABS("dense u/z fill: bodies in the sim = placed", tg_sim_body_count(run->sim), placed, 0);
    CHECK_ABS("dense u/z fill: centres of mass outside the region", com_outside(run, 0, placed, z_lo, z_hi), 0, 0);
    check_run_geometry("dense u/z fill", run);
    check_share("dense u/z fill", run, placed, 0.5);

    /* (b) a second batch into the same region straight away, no step
     * between: it must see the first batch's spheres */
    int placed2 = tg_insert_batch(run, 200, z_lo, z_hi, why, sizeof why);
    printf("     second batch without a step: placed %d more\n", placed2);
    CHECK_ABS("second batch: bodies in the sim", tg_sim_body_count(run->sim), placed + placed2, 0);
    CHECK_ABS("second batch: centres of mass outside the region",
              com_outside(run, placed, placed + placed2, z_lo, z_hi), 0, 0);
    check_run_geometry("first + second batch", run);
    tg_run_free(run);

    /* (c) a dense fill of two very different shapes: the shares must still
     * follow the case fractions (by number) */
    char *ov3[] = {"particles.shapes=sphere 0.5, u(2:6,90) 0.5", "particles.count=20000"};
    run = make_run(2, ov3);
    placed = tg_insert_batch(run, 0, z_lo, z_hi, why, sizeof why);
    printf("     dense sphere/u fill: placed %d\n", placed);
    CHECK("dense sphere/u fill: stops when full", placed > 0 && placed < 20000);
    check_run_geometry("dense sphere/u fill", run);
    check_share("dense sphere/u fill", run, placed, 0.5);
    tg_run_free(run);

    /* (d) a sparse fill: 2000 clusters in a tall, wide region, fractions
     * 0.3 / 0.7 */
    char *ov2[] = {"particles.shapes=u(2:6,90) 0.3, z(3:4,45) 0.7", "particles.count=2000",
                   "vessel.diameter=3", "vessel.height=4"};
    run = make_run(4, ov2);
    placed = tg_insert_batch(run, 2000, 1.0, 4.0, why, sizeof why);
    CHECK_ABS("sparse fill: places all 2000", placed, 2000, 0);
    CHECK_ABS("sparse fill: centres of mass outside the region", com_outside(run, 0, placed, 1.0, 4.0), 0, 0);
    check_run_geometry("sparse fill", run);
    check_share("sparse fill", run, placed, 0.3);
    tg_run_free(run);
}

/* ---- (2) orientations ------------------------------------------------------ */

static void test_orientation(void)
{
    enum { N = 20000 };
    char *ov[] = {"particles.shapes=sphere", "particles.count=20000", "vessel.diameter=2",
                  "vessel.height=2"};
    tg_run *run = make_run(4, ov);
    tg_sim *sim = tg_run_sim(run);
    char why[512];
    int placed = tg_insert_batch(run, N, 0.6, 2.4, why, sizeof why);
    CHECK_ABS("orientation sample: all 20000 placed", placed, N, 0);
    double *q = malloc(4 * (size_t)N * sizeof *q);
    for (int b = 0; b < placed; b++) {
        tg_body_state st;
        tg_sim_body_get(sim, b, &st);
        memcpy(q + 4 * b, st.q, 4 * sizeof *q);
    }
    haar_result r = haar_stats(q, placed);
    print_haar("inserted", r);
    CHECK("inserted: cos(polar angle) of axis 1 uniform (KS p > 0.001)", r.p_cos > ALPHA);
    CHECK("inserted: azimuth of axis 1 uniform (KS p > 0.001)", r.p_az > ALPHA);
    CHECK("inserted: rotation angle density (1-cos w)/pi (chi2 p > 0.001)", r.p_om > ALPHA);
    tg_run_free(run);

    /* The statistics on reference samplers of the same size. */
    uint64_t rng[4];
    tg_rng_seed(rng, 12345);
    for (int i = 0; i < N; i++) /* Haar: normalised Gaussian 4-vectors */
        for (int k = 0; k < 4; k += 2) {
            double u1 = 1.0 - tg_rng_uniform(rng), u2 = tg_rng_uniform(rng);
            double rr = sqrt(-2 * log(u1));
            q[4 * i + k] = rr * cos(2 * M_PI * u2);
            q[4 * i + k + 1] = rr * sin(2 * M_PI * u2);
        }
    r = haar_stats(q, N);
    print_haar("Gaussian (Haar) reference", r);
    CHECK("Haar reference passes all three at alpha 0.001",
          r.p_cos > ALPHA && r.p_az > ALPHA && r.p_om > ALPHA);

    for (int i = 0; i < N; i++) /* biased: normalised uniform cube */
        for (int k = 0; k < 4; k++)
            q[4 * i + k] = 2 * tg_rng_uniform(rng) - 1;
    r = haar_stats(q, N);
    print_haar("biased: normalised cube", r);
    CHECK("normalised-cube sampler is rejected at alpha 0.001",
          r.p_cos <= ALPHA || r.p_az <= ALPHA || r.p_om <= ALPHA);

    for (int i = 0; i < N; i++) { /* biased: uniform axis, uniform angle */
        double cz = 2 * tg_rng_uniform(rng) - 1, ph = 2 * M_PI * tg_rng_uniform(rng);
        double sz = sqrt(1 - cz * cz), w = M_PI * tg_rng_uniform(rng);
        q[4 * i] = cos(w / 2);
        q[4 * i + 1] = sin(w / 2) * sz * cos(ph);
        q[4 * i + 2] = sin(w / 2) * sz * sin(ph);
        q[4 * i + 3] = sin(w / 2) * cz;
    }
    r = haar_stats(q, N);
    print_haar("biased: uniform axis and angle", r);
    CHECK("uniform-axis-uniform-angle sampler is rejected at alpha 0.001",
          r.p_cos <= ALPHA || r.p_az <= ALPHA || r.p_om <= ALPHA);
    free(q);
}

/* ---- (3) a region too small ---------------------------------------------- */

static void test_too_small(void)
{
    char *ov[] = {"particles.count=3000"};
    tg_run *run = make_run(1, ov);
    char why[512] = "x";
    int placed = tg_insert_batch(run, 5, 0.0, 0.01, why, sizeof why);
    printf("     why: %s\n", why);
    CHECK_ABS("region z 0..0.01 m (below an element radius) places 0", placed, 0, 0);
    CHECK_ABS("and adds no body", tg_sim_body_count(tg_run_sim(run)), 0, 0);
    CHECK("message says \"placed 0 of 5 clusters\"", strstr(why, "placed 0 of 5 clusters") != NULL);
    CHECK("message names the region \"z = 0.000 .. 0.010 m\"",
          strstr(why, "z = 0.000 .. 0.010 m") != NULL);
    CHECK("message says why (\"too small or too full\")", strstr(why, "too small") != NULL);

    /* over-full: 3000 into a 0.1 m slab fits only some */
    placed = tg_insert_batch(run, 3000, 0.3, 0.4, why, sizeof why);
    printf("     why: %s\n", why);
    char want[64];
    snprintf(want, sizeof want, "placed %d of 3000 clusters", placed);
    CHECK("over-full batch places some, not all", placed > 0 && placed < 3000);
    CHECK("message states the number placed of the number asked", strstr(why, want) != NULL);
    tg_run_free(run);

    run = make_run(0, NULL);
    strcpy(why, "stale");
    placed = tg_insert_batch(run, 10, 0.3, 0.9, why, sizeof why);
    CHECK_ABS("a batch that fits places all 10", placed, 10, 0);
    CHECK("and leaves why empty", why[0] == '\0');
    tg_run_free(run);
}

/* ---- (4) determinism --------------------------------------------------------- */

static int placements(long seed, int n, double *out)
{
    char s[64];
    snprintf(s, sizeof s, "run.seed=%ld", seed);
    char *ov[] = {s, "particles.shapes=u(2:6,90) 0.5, z(3:4,45) 0.5"};
    tg_run *run = make_run(2, ov);
    char why[512];
    int placed = tg_insert_batch(run, n, 0.1, 1.2, why, sizeof why);
    for (int b = 0; b < placed; b++) {
        tg_body_state st;
        tg_sim_body_get(tg_run_sim(run), b, &st);
        out[8 * b] = st.shape;
        memcpy(out + 8 * b + 1, st.pos, 3 * sizeof *out);
        memcpy(out + 8 * b + 4, st.q, 4 * sizeof *out);
    }
    tg_run_free(run);
    return placed;
}

static void test_determinism(void)
{
    enum { N = 100 };
    double *a = calloc(8 * N, sizeof *a), *b = calloc(8 * N, sizeof *b),
           *c = calloc(8 * N, sizeof *c);
    int na = placements(7, N, a), nb = placements(7, N, b), nc = placements(8, N, c);
    CHECK_ABS("seed 7 places 100", na, N, 0);
    CHECK_ABS("seed 7 again places 100", nb, N, 0);
    CHECK_ABS("seed 8 places 100", nc, N, 0);
    CHECK("same seed: bitwise the same shapes, positions, quaternions",
          memcmp(a, b, 8 * N * sizeof *a) == 0);
    int same = 0;
    for (int i = 0; i < N; i++)
        same += memcmp(a + 8 * i + 1, c + 8 * i + 1, 7 * sizeof *a) == 0;
    CHECK_ABS("other seed: clusters at the same position and orientation", same, 0, 0);
    free(a);
    free(b);
    free(c);
}

int main(void)
{
    printf("(1) no overlap at placement\n");
    test_no_overlap();
    printf("(2) uniform orientations\n");
    test_orientation();
    printf("(3) region too small\n");
    test_too_small();
    printf("(4) determinism\n");
    test_determinism();
    return check_done();
}
