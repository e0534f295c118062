/* The entanglement measure (docs/model.md, "Entanglement"; src/bed/entangle.h).
 *
 * (1) Hand-built pairs, each placed by its own geometry here (the sphere
 *     centres of u(a:b,beta) and rods as shape.c's rules describe them,
 *     written again): a u(2:6,90) with one arm through the other's opening
 *     is entangled; two side by side or stacked flat are not; a rod through
 *     the exact-fit hexagonal hole of the closed triangle u(3:4,60), a U
 *     lying on the triangle and a U's arm pressed into its hole are not;
 *     spheres next to a U, two rods crossing, and a rod laid across
 *     another's end are not; and a rod through a U's opening is (a U is
 *     hooked on whatever passes through its mouth). Every configuration is
 *     also checked for overlaps, so that it is one a bed could hold.
 * (2) The same pairs moved by 200 random rotations and translations give
 *     the same answer.
 * (3) On 1,500 clusters of four shapes at random in a box, the counts from
 *     the cell grid equal those of every pair tested (tg_ent_count_all_pairs),
 *     at 1 thread and at 2.
 * (4) Settled beds of u(2:6,90), u(3:4,60), z(3:4,180) and spheres (the
 *     protocol's fill and settle, 150 clusters in a 0.4 m vessel): the
 *     triangle's and the spheres' mean counts are 0 (the spheres by
 *     construction, the triangle because no bond can pass through its
 *     hole and its own bonds find no other opening among triangles), and
 *     the U's is above 0.1. The four means are printed. On each bed the
 *     run's counts equal those of every pair tested.
 * (5) A run of the tests' case (tangle run, snapshots every 0.5 s) has a
 *     snapshot at the moment its outlet opened; `tangle entangle DIR` on it
 *     prints the settled figures of summary.txt, and `--time 1` the
 *     figures of the time series' row at t = 1 s.
 */
#include "check.h"
#include "bed/entangle.h"
#include "rng.h"
#include "bed/run.h"
#include "spawn_util.h"
#include "viz.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define R 0.01 /* element radius of the hand-built pairs */

/* Up to two clusters of at most 16 spheres. */
typedef struct {
    const char *spec[2];
    int n[2];
    double x[2][16][3];
} config;

/* u(a:b,beta) as shape.c makes it, in the plane z = 0: the base along x
 * from the origin, then each arm a sphere at a time, left and right. */
static int make_u(int a, int b, double beta_deg, double out[16][3])
{
    double s = 2.0 * R, th = beta_deg * M_PI / 180.0;
    int n = 0;
    for (int i = 0; i < b; i++) {
        out[n][0] = i * s; out[n][1] = 0.0; out[n][2] = 0.0; n++;
    }
    for (int k = 1; k < a; k++) {
        out[n][0] = k * s * cos(th); out[n][1] = k * s * sin(th); out[n][2] = 0.0; n++;
        out[n][0] = (b - 1) * s - k * s * cos(th); out[n][1] = k * s * sin(th); out[n][2] = 0.0; n++;
    }
    return n;
}

/* A rigid move of one cluster's spheres: p -> M p + t, M by rows. */
static void move(double x[][3], int n, const double M[9], const double t[3])
{
    for (int i = 0; i < n; i++) {
        double p[3] = {x[i][0], x[i][1], x[i][2]};
        for (int d = 0; d < 3; d++)
            x[i][d] = M[3 * d] * p[0] + M[3 * d + 1] * p[1] + M[3 * d + 2] * p[2] + t[d];
    }
}

/* The smallest gap between the two clusters' spheres (all radius R). */
static double min_gap(const config *c)
{
    double g = 1e300;
    for (int i = 0; i < c->n[0]; i++)
        for (int j = 0; j < c->n[1]; j++) {
            double d = 0.0;
            for (int k = 0; k < 3; k++)
                d += (c->x[0][i][k] - c->x[1][j][k]) * (c->x[0][i][k] - c->x[1][j][k]);
            if (sqrt(d) - 2 * R < g)
                g = sqrt(d) - 2 * R;
        }
    return g;
}

/* The shapes of the hand-built pairs, made once. */
static struct { const char *spec; tg_shape *sh; tg_ent_shape es; } made[8];
static int nmade;

static const tg_ent_shape *ent_shape_of(const char *spec, int n)
{
    for (int k = 0; k < nmade; k++)
        if (!strcmp(made[k].spec, spec))
            return made[k].sh->n == n ? &made[k].es : NULL;
    tg_error err = {0};
    if (nmade == 8 || tg_shape_create(spec, R, 1000.0, &made[nmade].sh, &err) != TG_OK ||
        tg_ent_shape_make(made[nmade].sh, &made[nmade].es, &err) != TG_OK) {
        printf("     shape %s: %s\n", spec, err.msg);
        return NULL;
    }
    made[nmade].spec = spec;
    return made[nmade++].sh->n == n ? &made[nmade - 1].es : NULL;
}

static void free_made(void)
{
    for (int k = 0; k < nmade; k++) {
        tg_ent_shape_free(&made[k].es);
        tg_shape_free(made[k].sh);
    }
    nmade = 0;
}

/* The measure on the two clusters of c: 1 if entangled, -1 on error. */
static int measure(const config *c)
{
    tg_ent_shape es[2];
    tg_error err = {0};
    double x[32 * 3];
    for (int k = 0; k < 2; k++) {
        const tg_ent_shape *e = ent_shape_of(c->spec[k], c->n[k]);
        if (!e)
            return -1;
        es[k] = *e; /* a shallow copy: the arrays stay made[]'s */
    }
    for (int k = 0, m = 0; k < 2; k++)
        for (int i = 0; i < c->n[k]; i++, m++)
            memcpy(x + 3 * m, c->x[k][i], sizeof c->x[k][i]);
    int shape_of[2] = {0, 1}, first[2] = {0, c->n[0]}, count[2];
    tg_ent_bed bed = {2, shape_of, first, x};
    tg_ent_work w = {0};
    tg_status st = tg_ent_count(es, &bed, count, &w, &err);
    tg_ent_work_free(&w);
    if (st != TG_OK) {
        printf("     %s\n", err.msg);
        return -1;
    }
    int rc = tg_ent_pair(es, &bed, 0, 1);
    return count[0] == rc && count[1] == rc ? rc : -1; /* the grid and the pair test agree */
}

static void identity(double M[9]) { for (int k = 0; k < 9; k++) M[k] = (k % 4 == 0); }

/* The hand-built pairs; returns how many, fills want[] with the answer. */
static int build(config *cs, int *want, const char **what)
{
    int n = 0;
    double I[9];
    identity(I);
    /* a hooked pair: A in z = 0 (opening y in [0, 2R] over x in [0, 10R]);
     * B's left arm runs along -z through A's opening at (5R, 1.7R), its
     * base along +y at z = R */
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double M[9] = {0, 0, 0, 1, 0, 0, 0, -1, 0}, t[3] = {5 * R, 1.7 * R, R};
        move(c->x[1], c->n[1], M, t);
        what[n] = "u(2:6,90) hooked: an arm through the other's opening";
        want[n++] = 1;
    }
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double t[3] = {12.5 * R, 0.0, 0.0};
        move(c->x[1], c->n[1], I, t);
        what[n] = "u(2:6,90) side by side, base to base";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double t[3] = {0.0, 4.5 * R, 0.0};
        move(c->x[1], c->n[1], I, t);
        what[n] = "u(2:6,90) side by side, one above the other's mouth in its plane";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double t[3] = {0.7 * R, 0.5 * R, 2.0 * R};
        move(c->x[1], c->n[1], I, t);
        what[n] = "u(2:6,90) stacked flat";
        want[n++] = 0;
    }
    /* the closed triangle: hexagonal hole centred at (3R, sqrt(3) R) */
    {
        config *c = &cs[n];
        c->spec[0] = "u(3:4,60)";
        c->spec[1] = "rod(3)";
        c->n[0] = make_u(3, 4, 60, c->x[0]);
        c->n[1] = 3;
        for (int i = 0; i < 3; i++) {
            c->x[1][i][0] = 3 * R; c->x[1][i][1] = sqrt(3.0) * R; c->x[1][i][2] = (2 * i - 1) * R;
        }
        what[n] = "rod(3) through the closed triangle's exact-fit hole";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = "u(3:4,60)";
        c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(3, 4, 60, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double t[3] = {-2 * R, 0.5 * R, 2.0 * R};
        move(c->x[1], c->n[1], I, t);
        what[n] = "u(2:6,90) lying flat on the closed triangle";
        want[n++] = 0;
    }
    {
        /* a U whose left arm points down at the hole, its tip resting in
         * the hexagon's dimple (sqrt(3) R above the plane: 2R from all six) */
        config *c = &cs[n];
        c->spec[0] = "u(3:4,60)";
        c->spec[1] = "u(2:6,90)";
        c->n[0] = make_u(3, 4, 60, c->x[0]);
        c->n[1] = make_u(2, 6, 90, c->x[1]);
        double M[9] = {1, 0, 0, 0, 0, -1, 0, -1, 0}, t[3] = {3 * R, sqrt(3.0) * R, (sqrt(3.0) + 2.0) * R};
        move(c->x[1], c->n[1], M, t);
        what[n] = "u(2:6,90) with an arm's tip pressed into the triangle's hole";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = "u(2:6,90)";
        c->spec[1] = "sphere";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = 1;
        c->x[1][0][0] = 5 * R; c->x[1][0][1] = 2.0 * R; c->x[1][0][2] = 0.0;
        what[n] = "a sphere in a U's mouth";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "rod(4)";
        c->n[0] = c->n[1] = 4;
        for (int i = 0; i < 4; i++) {
            c->x[0][i][0] = (2 * i - 3) * R; c->x[0][i][1] = 0.0; c->x[0][i][2] = 0.0;
            c->x[1][i][0] = 0.0; c->x[1][i][1] = (2 * i - 3) * R; c->x[1][i][2] = 2.0 * R;
        }
        what[n] = "two rod(4) crossing";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = c->spec[1] = "rod(4)";
        c->n[0] = c->n[1] = 4;
        for (int i = 0; i < 4; i++) {
            c->x[0][i][0] = 2 * i * R; c->x[0][i][1] = 0.0; c->x[0][i][2] = 0.0;
            c->x[1][i][0] = 6 * R + 2 * R; c->x[1][i][1] = (2 * i - 3) * R; c->x[1][i][2] = 0.0;
        }
        what[n] = "rod(4) across another's end, in its plane";
        want[n++] = 0;
    }
    {
        config *c = &cs[n];
        c->spec[0] = "u(2:6,90)";
        c->spec[1] = "rod(4)";
        c->n[0] = make_u(2, 6, 90, c->x[0]);
        c->n[1] = 4;
        for (int i = 0; i < 4; i++) {
            c->x[1][i][0] = 5 * R; c->x[1][i][1] = 1.8 * R; c->x[1][i][2] = (2 * i - 3) * R;
        }
        what[n] = "rod(4) through a U's opening";
        want[n++] = 1;
    }
    return n;
}

static void random_rotation(uint64_t *s, double M[9])
{
    /* a uniform random unit quaternion */
    double q[4], n2 = 0.0;
    do {
        n2 = 0.0;
        for (int k = 0; k < 4; k++) {
            q[k] = 2.0 * rng_uniform(s) - 1.0;
            n2 += q[k] * q[k];
        }
    } while (n2 > 1.0 || n2 < 1e-6);
    double n = sqrt(n2), w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    memcpy(M, m, sizeof m);
}

static void test_hand_built(void)
{
    config cs[16];
    int want[16];
    const char *what[16];
    memset(cs, 0, sizeof cs);
    int n = build(cs, want, what);
    uint64_t rng = 12345;
    for (int k = 0; k < n; k++) {
        char msg[256];
        snprintf(msg, sizeof msg, "(1) %s: no overlap (gap %.3g R >= -1e-9 R)", what[k], min_gap(&cs[k]) / R);
        CHECK(msg, min_gap(&cs[k]) >= -1e-9 * R);
        snprintf(msg, sizeof msg, "(1) %s: %s", what[k], want[k] ? "entangled" : "not entangled");
        CHECK_ABS(msg, measure(&cs[k]), want[k], 0);
        int same = 0, tries = 200;
        for (int r = 0; r < tries; r++) {
            config c = cs[k];
            double M[9], t[3];
            random_rotation(&rng, M);
            for (int d = 0; d < 3; d++)
                t[d] = 10.0 * (rng_uniform(&rng) - 0.5);
            move(c.x[0], c.n[0], M, t);
            move(c.x[1], c.n[1], M, t);
            same += measure(&c) == want[k];
        }
        snprintf(msg, sizeof msg, "(2) %s: the same after %d random rotations and translations", what[k], tries);
        CHECK_ABS(msg, same, tries, 0);
    }
    free_made();
}

static void test_grid_against_all_pairs(void)
{
    const char *specs[4] = {"u(2:6,90)", "z(3:4,90)", "u(3:4,60)", "sphere"};
    tg_shape *sh[4];
    tg_ent_shape es[4];
    tg_error err = {0};
    int ok = 1;
    for (int k = 0; k < 4; k++)
        ok &= tg_shape_create(specs[k], R, 1000.0, &sh[k], &err) == TG_OK &&
              tg_ent_shape_make(sh[k], &es[k], &err) == TG_OK;
    CHECK("(3) shapes made", ok);
    if (!ok)
        return;
    const int nc = 1500;
    int *shape_of = malloc(nc * sizeof *shape_of), *first = malloc(nc * sizeof *first);
    int *c1 = malloc(nc * sizeof *c1), *c2 = malloc(nc * sizeof *c2);
    double *x = malloc(3 * 8 * (size_t)nc * sizeof *x);
    uint64_t rng = 777;
    /* a box of about one cluster's volume each: the shapes overlap freely,
     * which the measure does not mind, so that many pairs cross */
    double L = cbrt((double)nc) * 6.0 * R;
    int at = 0;
    for (int c = 0; c < nc; c++) {
        int k = c % 4;
        shape_of[c] = k;
        first[c] = at;
        double M[9], t[3];
        random_rotation(&rng, M);
        for (int d = 0; d < 3; d++)
            t[d] = L * rng_uniform(&rng);
        for (int i = 0; i < sh[k]->n; i++, at++)
            for (int d = 0; d < 3; d++)
                x[3 * at + d] = M[3 * d] * sh[k]->pos[3 * i] + M[3 * d + 1] * sh[k]->pos[3 * i + 1] +
                                M[3 * d + 2] * sh[k]->pos[3 * i + 2] + t[d];
    }
    tg_ent_bed bed = {nc, shape_of, first, x};
    tg_ent_work w = {0};
    tg_ent_count_all_pairs(es, &bed, c2);
    long diff = 0, total = 0;
    tg_status st = TG_OK;
    for (int nt = 1; nt <= 2; nt++) {
#ifdef _OPENMP
        omp_set_num_threads(nt);
#endif
        st |= tg_ent_count(es, &bed, c1, &w, &err);
        for (int c = 0; c < nc; c++)
            diff += c1[c] != c2[c];
    }
    for (int c = 0; c < nc; c++)
        total += c2[c];
    CHECK("(3) the grid's count ran", st == TG_OK);
    printf("     %ld entangled pair ends among %d clusters\n", total, nc);
    CHECK("(3) the random bed has entangled pairs to compare (> 200 pair ends)", total > 200);
    CHECK_ABS("(3) clusters whose grid count (1 and 2 threads) differs from all pairs tested", (double)diff, 0, 0);
    tg_ent_work_free(&w);
    for (int k = 0; k < 4; k++) {
        tg_ent_shape_free(&es[k]);
        tg_shape_free(sh[k]);
    }
    free(shape_of); free(first); free(c1); free(c2); free(x);
}

/* The settled bed's mean count of one shape; NAN on failure. */
static double settled_mean(const char *shape, double *fraction)
{
    char dir[1024], path[1200], set_shape[300];
    tg_case c;
    tg_error err = {0};
    tg_run *run = NULL;
    snprintf(set_shape, sizeof set_shape, "particles.shapes=%s", shape);
    char *sets[] = {set_shape, "particles.radius=0.01", "particles.count=150",
                    "vessel.diameter=0.4", "vessel.outlet_diameter=0.25", "settle.max_time=0.4",
                    "run.end_time=10", "run.threads=2", "run.checkpoint_interval=0"};
    if (tg_make_tmpdir("entangle", dir, sizeof dir) || tg_write_test_case(dir, path, sizeof path)) {
        printf("FAIL cannot set up the work folder\n");
        return NAN;
    }
    double mean = NAN;
    if (tg_case_load(path, sizeof sets / sizeof *sets, sets, &c, &err) != TG_OK ||
        tg_run_create(&c, NULL, &run, &err) != TG_OK) {
        printf("FAIL %s: %s\n", shape, err.msg);
        goto done;
    }
    while (tg_run_phase(run) < TG_PHASE_DISCHARGE) {
        if (tg_run_execute(run, tg_sim_time(tg_run_sim(run)) + 0.1, &err) != TG_OK) {
            printf("FAIL %s: %s\n", shape, err.msg);
            goto done;
        }
    }
    long sum = 0;
    int n = 0, hooked = 0;
    for (int i = 0; i < run->inserted; i++)
        if (run->cl[i].layer >= 0) {
            n++;
            sum += run->ent_settled[i];
            hooked += run->ent_settled[i] > 0;
        }
    mean = n ? (double)sum / n : NAN;
    *fraction = n ? (double)hooked / n : NAN;
    /* the run's own counts (its cell grid) against every pair tested, on
     * the bed as it is now */
    tg_entangle_stats es;
    if (tg_run_entanglement(run, &es, &err) == TG_OK) {
        int *all = malloc((size_t)(run->ent_n > 0 ? run->ent_n : 1) * sizeof *all), diff = 0;
        tg_ent_bed bed = {run->ent_n, run->ent_shape_of, run->ent_first, run->ent_x};
        tg_ent_count_all_pairs(run->ent_shape, &bed, all);
        for (int c2 = 0; c2 < run->ent_n; c2++)
            diff += all[c2] != run->ent_count[c2];
        char m[200];
        snprintf(m, sizeof m, "(4) %s: the run's counts = every pair tested (%d clusters)", shape, run->ent_n);
        CHECK_ABS(m, diff, 0, 0);
        free(all);
    } else {
        CHECK("(4) tg_run_entanglement", 0);
    }
    printf("     %s: %d settled clusters, mean count %.4f, fraction entangled %.4f (%s)\n", shape, n,
           mean, *fraction, run->settle_end);
done:
    tg_run_free(run);
    tg_rm_rf(dir);
    return mean;
}

static void test_settled_beds(void)
{
    double f[4];
    double u = settled_mean("u(2:6,90)", &f[0]);
    double tri = settled_mean("u(3:4,60)", &f[1]);
    double z = settled_mean("z(3:4,180)", &f[2]);
    double sp = settled_mean("sphere", &f[3]);
    CHECK_ABS("(4) spheres: mean count", sp, 0.0, 0.0);
    CHECK_ABS("(4) closed triangle u(3:4,60): mean count", tri, 0.0, 0.0);
    CHECK("(4) u(2:6,90): mean count above 0.1", u > 0.1);
    CHECK("(4) z(3:4,180): measured (>= 0)", z >= 0.0);
}

/* The value of "key value" in text, NAN if absent. */
static double key_value(const char *text, const char *key)
{
    size_t l = strlen(key);
    for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
        if (!strncmp(p, key, l) && p[l] == ' ')
            return atof(p + l + 1);
    return NAN;
}

/* The value in column `col` (by the header's names) of the first row of
 * csv that starts with `row`; NAN if absent. */
static double csv_at(const char *csv, const char *row, const char *col)
{
    if (!csv)
        return NAN;
    int idx = -1, k = 0;
    size_t l = strlen(col);
    for (const char *p = csv; *p && *p != '\n'; k++) {
        if (!strncmp(p, col, l) && (p[l] == ',' || p[l] == '\n'))
            idx = k;
        p += strcspn(p, ",\n");
        if (*p == ',') p++;
    }
    for (const char *p = strchr(csv, '\n'); idx >= 0 && p && *++p; p = strchr(p, '\n'))
        if (!strncmp(p, row, strlen(row))) {
            for (int j = 0; j < idx && p; j++)
                p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
            return p ? atof(p) : NAN;
        }
    return NAN;
}

static void test_command(void)
{
    char dir[1024], case_path[1200], out[1200], txt[1300];
    if (tg_make_tmpdir("entangle_cmd", dir, sizeof dir) || tg_write_test_case(dir, case_path, sizeof case_path)) {
        CHECK("(5) work folder", 0);
        return;
    }
    snprintf(out, sizeof out, "%s/run", dir);
    const char *sets[] = {"run.snapshot_interval=0.5", "run.threads=2"};
    tg_args a = {0};
    tg_args_run(&a, case_path, out, 2, sets);
    CHECK("(5) tangle run of the tests' case", tg_run_cmd(&a, NULL, NULL) == 0);
    tg_args_free(&a);
    char path[1400];
    snprintf(path, sizeof path, "%s/summary.txt", out);
    char *sum = tg_read_file(path, NULL);
    double t_open = sum ? key_value(sum, "time_open_s") : NAN;
    tg_snap_entry *list = NULL;
    int ns = 0, at_open = 0;
    tg_error err = {0};
    if (tg_snap_list(out, &list, &ns, &err) == TG_OK)
        for (int k = 0; k < ns; k++)
            at_open += fabs(list[k].time - t_open) < 1e-6 && fmod(t_open, 0.5) > 1e-6;
    free(list);
    printf("     outlet opened at %.6f s; %d snapshots\n", t_open, ns);
    CHECK_ABS("(5) snapshots at the opening (not a multiple of the interval)", at_open, 1, 0);
    /* the settled bed */
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, "entangle");
    tg_args_add(&a, out);
    snprintf(txt, sizeof txt, "%s/entangle.txt", dir);
    CHECK("(5) tangle entangle DIR", tg_run_cmd(&a, txt, NULL) == 0);
    tg_args_free(&a);
    char *e = tg_read_file(txt, NULL);
    CHECK_ABS("(5) its time is the opening", e ? key_value(e, "time_s") : NAN, t_open, 1e-6);
    CHECK_ABS("(5) its mean = summary's settled_entangled_mean",
              e ? key_value(e, "entangled_mean") : NAN, sum ? key_value(sum, "settled_entangled_mean") : NAN, 1e-6);
    CHECK_ABS("(5) its fraction = summary's settled_entangled_fraction",
              e ? key_value(e, "entangled_fraction") : NAN,
              sum ? key_value(sum, "settled_entangled_fraction") : NAN, 1e-6);
    free(e);
    /* a time: the row of the time series at t = 1 s */
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, "entangle");
    tg_args_add(&a, out);
    tg_args_add(&a, "--time");
    tg_args_add(&a, "1");
    CHECK("(5) tangle entangle DIR --time 1", tg_run_cmd(&a, txt, NULL) == 0);
    tg_args_free(&a);
    e = tg_read_file(txt, NULL);
    snprintf(path, sizeof path, "%s/timeseries.csv", out);
    char *ts = tg_read_file(path, NULL);
    double rm = csv_at(ts, "1.000000,", "entangled_mean"), rf = csv_at(ts, "1.000000,", "entangled_fraction");
    CHECK_ABS("(5) --time 1: the snapshot at 1 s", e ? key_value(e, "time_s") : NAN, 1.0, 1e-6);
    CHECK_ABS("(5) --time 1: mean = the time series' entangled_mean at 1 s", e ? key_value(e, "entangled_mean") : NAN, rm, 1e-5);
    CHECK_ABS("(5) --time 1: fraction = its entangled_fraction", e ? key_value(e, "entangled_fraction") : NAN, rf, 1e-5);
    free(e);
    free(ts);
    free(sum);
    tg_rm_rf(dir);
}

int main(void)
{
    test_hand_built();
    test_grid_against_all_pairs();
    test_command();
    test_settled_beds();
    return check_done();
}
