/* entangle.c: the hook test of entangle.h. */
#include "entangle.h"
#include "step/sim.h"
#include "core/vec.h"
#include <stdlib.h>
#include <string.h>

/* Contact within a cluster: centres at most this far beyond the sum of the
 * radii (shapes are built with touching spheres, to rounding). */
#define TOUCH_REL 1e-6
/* A ring is passed through only if its hole is wider than the bond's
 * sphere by this fraction: the close-packed hexagonal hole of u(3:4,60)
 * fits a sphere of the same radius exactly, a passage of no width. */
#define CLEAR_REL 1e-3
/* Crossings closer to a triangle's plane than this fraction of the bond's
 * length do not count: a bond in the plane of a polygon (clusters side by
 * side) lies beside it, not through it, whatever the rounding says. */
#define PLANE_REL 1e-9
/* Points per triangle side where the hole's width is sampled. */
#define CLEAR_SAMPLES 96

static tg_vec3 at(const double *x, int i) { return v3(x[3 * i], x[3 * i + 1], x[3 * i + 2]); }

static int touching(const tg_shape *s, int i, int j)
{
    tg_vec3 d = v3_sub(at(s->pos, i), at(s->pos, j));
    return v3_norm(d) <= (s->rad[i] + s->rad[j]) * (1.0 + TOUCH_REL);
}

/* The distance from p to the nearest sphere surface of s (body frame). */
static double gap_at(const tg_shape *s, tg_vec3 p)
{
    double g = 1e300;
    for (int k = 0; k < s->n; k++) {
        double d = v3_norm(v3_sub(p, at(s->pos, k))) - s->rad[k];
        if (d < g)
            g = d;
    }
    return g;
}

static tg_vec3 mean_of(const double *x, int first, int n)
{
    tg_vec3 g = v3(0, 0, 0);
    for (int k = 0; k < n; k++)
        g = v3_add(g, at(x, first + k));
    return v3_scale(g, 1.0 / n);
}

tg_status tg_ent_shape_make(const tg_shape *s, tg_ent_shape *e, tg_error *err)
{
    memset(e, 0, sizeof *e);
    int n = s->n;
    e->n = n;
    e->chain = malloc((size_t)n * sizeof *e->chain);
    e->bond = malloc(2 * (size_t)n * sizeof *e->bond);
    e->bond_r = malloc((size_t)n * sizeof *e->bond_r);
    e->bond_len = malloc((size_t)n * sizeof *e->bond_len);
    if (!e->chain || !e->bond || !e->bond_r || !e->bond_len) {
        tg_ent_shape_free(e);
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    }
    memcpy(e->chain, s->chain, (size_t)n * sizeof *e->chain);
    tg_vec3 g = mean_of(s->pos, 0, n);
    for (int k = 0; k < n; k++) {
        double d = v3_norm(v3_sub(at(s->pos, k), g));
        if (d > e->reach)
            e->reach = d;
    }
    /* the chain's segments, and the closing one, where their spheres touch */
    int nseg = n > 2 ? n : n - 1;
    for (int k = 0; k < nseg; k++) {
        int i = e->chain[k], j = e->chain[(k + 1) % n];
        if (k == n - 1)
            e->ring = touching(s, i, j);
        if (!touching(s, i, j))
            continue;
        e->bond[2 * e->nbond] = i;
        e->bond[2 * e->nbond + 1] = j;
        e->bond_len[e->nbond] = v3_norm(v3_sub(at(s->pos, i), at(s->pos, j)));
        e->bond_r[e->nbond++] = s->rad[i] < s->rad[j] ? s->rad[i] : s->rad[j];
    }
    /* an area: some fan triangle is not flat */
    double big = 0.0, scale = e->reach > 0.0 ? e->reach : 1.0;
    for (int k = 0; n >= 3 && k < n; k++) {
        tg_vec3 a = v3_sub(at(s->pos, e->chain[k]), g), b = v3_sub(at(s->pos, e->chain[(k + 1) % n]), g);
        double area = v3_norm(v3_cross(a, b));
        if (area > big)
            big = area;
    }
    e->polygon = big > 1e-9 * scale * scale;
    /* planar: every centre within rounding of the plane through the mean
     * with the polygon's (Newell) normal */
    if (e->polygon) {
        tg_vec3 nn = v3(0, 0, 0);
        for (int k = 0; k < n; k++)
            nn = v3_add(nn, v3_cross(v3_sub(at(s->pos, e->chain[k]), g),
                                     v3_sub(at(s->pos, e->chain[(k + 1) % n]), g)));
        double len = v3_norm(nn);
        e->planar = len > 0.0;
        for (int k = 0; k < n && e->planar; k++)
            if (fabs(v3_dot(nn, v3_sub(at(s->pos, k), g))) > 1e-9 * scale * len)
                e->planar = 0;
    }
    if (e->ring && e->polygon) {
        /* the hole's width: the largest gap over a grid of points on every
         * fan triangle (the sampling misses the largest by at most the grid
         * step, 1/96 of a side) */
        e->clearance = 0.0;
        for (int k = 0; k < n; k++) {
            tg_vec3 a = at(s->pos, e->chain[k]), b = at(s->pos, e->chain[(k + 1) % n]);
            for (int u = 0; u <= CLEAR_SAMPLES; u++)
                for (int v = 0; u + v <= CLEAR_SAMPLES; v++) {
                    double fu = (double)u / CLEAR_SAMPLES, fv = (double)v / CLEAR_SAMPLES;
                    tg_vec3 p = v3_add(g, v3_add(v3_scale(v3_sub(a, g), fu), v3_scale(v3_sub(b, g), fv)));
                    double gp = gap_at(s, p);
                    if (gp > e->clearance)
                        e->clearance = gp;
                }
        }
    }
    return TG_OK;
}

void tg_ent_shape_free(tg_ent_shape *e)
{
    free(e->chain);
    free(e->bond);
    free(e->bond_r);
    free(e->bond_len);
    memset(e, 0, sizeof *e);
}

void tg_ent_work_free(tg_ent_work *w)
{
    free(w->g);
    free(w->nrm);
    free(w->order);
    free(w->cell_start);
    memset(w, 0, sizeof *w);
}

/* 1 if the segment e0-e1 passes through the triangle (a, b, c): its ends
 * on the two sides of the plane, each farther from it than tol, and the
 * crossing inside the triangle or on its edges. */
static int crosses(tg_vec3 e0, tg_vec3 e1, tg_vec3 a, tg_vec3 b, tg_vec3 c, double tol)
{
    tg_vec3 nrm = v3_cross(v3_sub(b, a), v3_sub(c, a));
    double nn = v3_norm(nrm);
    if (nn == 0.0)
        return 0;
    double d0 = v3_dot(nrm, v3_sub(e0, a)), d1 = v3_dot(nrm, v3_sub(e1, a));
    if (!((d0 > tol * nn && d1 < -tol * nn) || (d0 < -tol * nn && d1 > tol * nn)))
        return 0;
    tg_vec3 p = v3_axpy(e0, d0 / (d0 - d1), v3_sub(e1, e0));
    return v3_dot(v3_cross(v3_sub(b, a), v3_sub(p, a)), nrm) >= 0.0 &&
           v3_dot(v3_cross(v3_sub(c, b), v3_sub(p, b)), nrm) >= 0.0 &&
           v3_dot(v3_cross(v3_sub(a, c), v3_sub(p, c)), nrm) >= 0.0;
}

/* The unit normal of cluster c's polygon (Newell's sum of its fan's
 * normals), for a planar one: a bond whose ends are on one side of that
 * plane passes through none of its triangles. */
static tg_vec3 plane_of(const tg_ent_shape *shapes, const tg_ent_bed *bed, int c, tg_vec3 g)
{
    const tg_ent_shape *S = &shapes[bed->shape[c]];
    tg_vec3 nn = v3(0, 0, 0);
    if (!S->planar)
        return nn;
    const int f = bed->first[c];
    for (int k = 0; k < S->n; k++)
        nn = v3_add(nn, v3_cross(v3_sub(at(bed->x, f + S->chain[k]), g),
                                 v3_sub(at(bed->x, f + S->chain[(k + 1) % S->n]), g)));
    return v3_scale(nn, 1.0 / v3_norm(nn));
}

/* 1 if p, a point of the plane through g with unit normal n, lies in one
 * of the fan triangles (g, c_j, c_j+1) of cluster h's planar polygon (on
 * an edge counts): crosses() for all of them, with the crossing found once. */
static int in_fan(const double *x, int f, const tg_ent_shape *H, tg_vec3 g, tg_vec3 n, tg_vec3 p)
{
    tg_vec3 q = v3_sub(p, g);
    for (int j = 0; j < H->n; j++) {
        tg_vec3 a = at(x, f + H->chain[j]), b = at(x, f + H->chain[(j + 1) % H->n]);
        tg_vec3 ua = v3_sub(a, g), ub = v3_sub(b, g);
        double o = v3_dot(v3_cross(ua, ub), n); /* the triangle's turn about n */
        if (o == 0.0)
            continue;
        double s1 = v3_dot(v3_cross(ua, q), n), s2 = v3_dot(v3_cross(v3_sub(b, a), v3_sub(p, a)), n);
        double s3 = v3_dot(v3_cross(v3_scale(ub, -1.0), v3_sub(p, b)), n);
        if (o > 0.0 ? (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) : (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0))
            return 1;
    }
    return 0;
}

/* 1 if a bond of cluster t passes through the polygon of cluster h; gh is
 * h's centres' mean, nh its plane's normal (planar h), gt t's mean. */
static int hooks(const tg_ent_shape *shapes, const tg_ent_bed *bed, int h, int t, tg_vec3 gh,
                 tg_vec3 nh, tg_vec3 gt, tg_vec3 nt)
{
    const tg_ent_shape *H = &shapes[bed->shape[h]], *T = &shapes[bed->shape[t]];
    if (!H->polygon || T->nbond == 0)
        return 0;
    /* all of t on one side of a planar h's plane: no bond of it crosses.
     * t's centres lie within its reach of gt, and, for a planar t, in its
     * plane, so within reach sqrt(1 - (nh.nt)^2) of gt along nh */
    if (H->planar) {
        double c = v3_dot(nh, nt), span = T->planar ? T->reach * sqrt(fmax(0.0, 1.0 - c * c)) : T->reach;
        if (fabs(v3_dot(nh, v3_sub(gt, gh))) > span + 2e-9 * T->reach)
            return 0;
    }
    const int fh = bed->first[h], ft = bed->first[t];
    /* a planar polygon: each sphere of t's side of the plane first, so that
     * a bond costs a comparison unless it crosses the plane */
    double side[64];
    const int useside = H->planar && T->n <= 64;
    if (useside)
        for (int k = 0; k < T->n; k++)
            side[k] = v3_dot(nh, v3_sub(at(bed->x, ft + k), gh));
    for (int k = 0; k < T->nbond; k++) {
        if (H->ring && !(H->clearance > T->bond_r[k] * (1.0 + CLEAR_REL)))
            continue;
        const int i0 = T->bond[2 * k], i1 = T->bond[2 * k + 1];
        const double half = 0.5 * T->bond_len[k], tol = PLANE_REL * T->bond_len[k];
        tg_vec3 e0 = at(bed->x, ft + i0), e1 = at(bed->x, ft + i1);
        double d0 = 0.0, d1 = 0.0;
        if (H->planar) {
            d0 = useside ? side[i0] : v3_dot(nh, v3_sub(e0, gh));
            d1 = useside ? side[i1] : v3_dot(nh, v3_sub(e1, gh));
            if (!((d0 > tol && d1 < -tol) || (d0 < -tol && d1 > tol)))
                continue;
        }
        tg_vec3 d = v3_sub(e1, e0);
        tg_vec3 dm = v3_sub(v3_axpy(e0, 0.5, d), gh);
        double r = H->reach + half;
        if (v3_dot(dm, dm) > r * r)
            continue; /* the bond cannot reach the polygon */
        if (H->planar) {
            if (in_fan(bed->x, fh, H, gh, nh, v3_axpy(e0, d0 / (d0 - d1), d)))
                return 1;
            continue;
        }
        for (int j = 0; j < H->n; j++) {
            tg_vec3 a = at(bed->x, fh + H->chain[j]), b = at(bed->x, fh + H->chain[(j + 1) % H->n]);
            if (crosses(e0, e1, gh, a, b, tol))
                return 1;
        }
    }
    return 0;
}

static int pair_with_means(const tg_ent_shape *shapes, const tg_ent_bed *bed, int a, int b,
                           tg_vec3 ga, tg_vec3 gb, tg_vec3 na, tg_vec3 nb)
{
    return hooks(shapes, bed, a, b, ga, na, gb, nb) || hooks(shapes, bed, b, a, gb, nb, ga, na);
}

int tg_ent_pair(const tg_ent_shape *shapes, const tg_ent_bed *bed, int a, int b)
{
    tg_vec3 ga = mean_of(bed->x, bed->first[a], shapes[bed->shape[a]].n);
    tg_vec3 gb = mean_of(bed->x, bed->first[b], shapes[bed->shape[b]].n);
    return pair_with_means(shapes, bed, a, b, ga, gb, plane_of(shapes, bed, a, ga),
                           plane_of(shapes, bed, b, gb));
}

void tg_ent_count_all_pairs(const tg_ent_shape *shapes, const tg_ent_bed *bed, int *count)
{
    memset(count, 0, (size_t)bed->nc * sizeof *count);
    for (int a = 0; a < bed->nc; a++)
        for (int b = a + 1; b < bed->nc; b++)
            if (tg_ent_pair(shapes, bed, a, b)) {
                count[a]++;
                count[b]++;
            }
}

tg_status tg_ent_count(const tg_ent_shape *shapes, const tg_ent_bed *bed, int *count,
                       tg_ent_work *w, tg_error *err)
{
    const int nc = bed->nc;
    if (nc > 0) /* an empty bed (a rank that holds none) may have no array */
        memset(count, 0, (size_t)nc * sizeof *count);
    if (nc < 2)
        return TG_OK;
    if (tg_grow((void **)&w->g, &w->cap_g, 3 * (size_t)nc, sizeof *w->g) ||
        tg_grow((void **)&w->nrm, &w->cap_n, 3 * (size_t)nc, sizeof *w->nrm) ||
        tg_grow((void **)&w->order, &w->cap_c, (size_t)nc, sizeof *w->order))
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    /* cells as wide as two of the largest reaches: clusters whose means
     * are farther apart than the sum of their reaches cannot touch */
    double reach = 0.0, lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int c = 0; c < nc; c++) {
        const tg_ent_shape *S = &shapes[bed->shape[c]];
        tg_vec3 g = mean_of(bed->x, bed->first[c], S->n);
        tg_vec3 nn = plane_of(shapes, bed, c, g);
        double gg[3] = {g.x, g.y, g.z}, ng[3] = {nn.x, nn.y, nn.z};
        for (int d = 0; d < 3; d++) {
            w->g[3 * c + d] = gg[d];
            w->nrm[3 * c + d] = ng[d];
            if (gg[d] < lo[d]) lo[d] = gg[d];
            if (gg[d] > hi[d]) hi[d] = gg[d];
        }
        if (S->reach > reach)
            reach = S->reach;
    }
    double cell = 2.0 * reach > 0.0 ? 2.0 * reach * (1.0 + 1e-9) : 1.0;
    int dim[3];
    size_t ncell = 1;
    for (int d = 0; d < 3; d++) {
        double span = (hi[d] - lo[d]) / cell;
        dim[d] = span < 1e6 ? (int)span + 1 : 1000000;
        ncell *= (size_t)dim[d];
    }
    if (ncell > 8 * (size_t)nc + 64) { /* a sparse bed: coarser cells, same result */
        double f = cbrt((double)ncell / (8.0 * nc + 64));
        cell *= f;
        ncell = 1;
        for (int d = 0; d < 3; d++) {
            dim[d] = (int)((hi[d] - lo[d]) / cell) + 1;
            ncell *= (size_t)dim[d];
        }
    }
    if (tg_grow((void **)&w->cell_start, &w->cap_cells, ncell + 1, sizeof *w->cell_start))
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    /* counting sort of the clusters by cell, in index order within a cell */
    memset(w->cell_start, 0, (ncell + 1) * sizeof *w->cell_start);
#define CELL_OF(c, d) ((int)((w->g[3 * (c) + (d)] - lo[d]) / cell) < dim[d] ? (int)((w->g[3 * (c) + (d)] - lo[d]) / cell) : dim[d] - 1)
    for (int c = 0; c < nc; c++) {
        size_t id = ((size_t)CELL_OF(c, 2) * dim[1] + CELL_OF(c, 1)) * dim[0] + CELL_OF(c, 0);
        w->cell_start[id + 1]++;
    }
    for (size_t k = 0; k < ncell; k++)
        w->cell_start[k + 1] += w->cell_start[k];
    for (int c = 0; c < nc; c++) {
        size_t id = ((size_t)CELL_OF(c, 2) * dim[1] + CELL_OF(c, 1)) * dim[0] + CELL_OF(c, 0);
        w->order[w->cell_start[id]++] = c;
    }
    for (size_t k = ncell; k > 0; k--)
        w->cell_start[k] = w->cell_start[k - 1];
    w->cell_start[0] = 0;
    /* each pair once; the counts are sums of ones, the same whatever order
     * the threads add them in */
    TG_PRAGMA(omp parallel for schedule(dynamic, 64) if (nc > TG_OMP_MIN))
    for (int a = 0; a < nc; a++) {
        int ca[3] = {CELL_OF(a, 0), CELL_OF(a, 1), CELL_OF(a, 2)};
        tg_vec3 ga = at(w->g, a);
        double ra = shapes[bed->shape[a]].reach;
        /* the cell itself (partners of higher index) and the 13 cells
         * after it in (z, y, x) order: each neighbouring pair of cells once */
        for (int nb = 13; nb < 27; nb++) {
            int x = ca[0] + nb % 3 - 1, y = ca[1] + nb / 3 % 3 - 1, z = ca[2] + nb / 9 - 1;
            if (x < 0 || y < 0 || z < 0 || x >= dim[0] || y >= dim[1] || z >= dim[2])
                continue;
            size_t id = ((size_t)z * dim[1] + y) * dim[0] + x;
            for (int k = w->cell_start[id]; k < w->cell_start[id + 1]; k++) {
                int b = w->order[k];
                if (nb == 13 && b <= a)
                    continue;
                tg_vec3 gb = at(w->g, b);
                double rr = ra + shapes[bed->shape[b]].reach;
                tg_vec3 d = v3_sub(gb, ga);
                if (v3_dot(d, d) > rr * rr)
                    continue;
                if (pair_with_means(shapes, bed, a, b, ga, gb, at(w->nrm, a), at(w->nrm, b))) {
                    TG_PRAGMA(omp atomic)
                    count[a]++;
                    TG_PRAGMA(omp atomic)
                    count[b]++;
                }
            }
        }
    }
#undef CELL_OF
    return TG_OK;
}

void tg_ent_summarise(int nc, const int *count, const int *resident, tg_entangle_stats *out)
{
    memset(out, 0, sizeof *out);
    out->clusters = nc;
    long ends = 0, sum = 0;
    int hooked = 0;
    for (int c = 0; c < nc; c++) {
        ends += count[c];
        if (resident[c]) {
            out->resident++;
            sum += count[c];
            hooked += count[c] > 0;
        }
    }
    out->pairs = ends / 2;
    out->mean = out->resident ? (double)sum / out->resident : 0.0;
    out->fraction = out->resident ? (double)hooked / out->resident : 0.0;
}

tg_status tg_entangle_measure(int nshapes, tg_shape *const *shapes, int nc, const int *shape_of,
                              const int *first, const double *x, int *count,
                              tg_entangle_stats *out, tg_error *err)
{
    tg_ent_shape *es = calloc((size_t)(nshapes > 0 ? nshapes : 1), sizeof *es);
    int *cnt = count ? count : malloc((size_t)(nc > 0 ? nc : 1) * sizeof *cnt);
    int *res = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *res);
    tg_ent_work w = {0};
    tg_status st = es && cnt && res ? TG_OK : tg_error_set(err, TG_ENOMEM, "out of memory");
    for (int k = 0; st == TG_OK && k < nshapes; k++)
        st = tg_ent_shape_make(shapes[k], &es[k], err);
    for (int c = 0; st == TG_OK && c < nc; c++) {
        if (shape_of[c] < 0 || shape_of[c] >= nshapes)
            st = tg_error_set(err, TG_EINPUT, "cluster %d has shape %d, not one of the %d given", c,
                              shape_of[c], nshapes);
        else
            res[c] = mean_of(x, first[c], es[shape_of[c]].n).z > 0.0;
    }
    if (st == TG_OK) {
        tg_ent_bed bed = {nc, shape_of, first, x};
        st = tg_ent_count(es, &bed, cnt, &w, err);
    }
    if (st == TG_OK)
        tg_ent_summarise(nc, cnt, res, out);
    for (int k = 0; es && k < nshapes; k++)
        tg_ent_shape_free(&es[k]);
    tg_ent_work_free(&w);
    free(es);
    if (cnt != count)
        free(cnt);
    free(res);
    return st;
}
