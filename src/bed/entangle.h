/* entangle.h: which clusters hook which (docs/model.md, "Entanglement").
 *
 * A cluster's chain of sphere centres (tg_shape.chain), closed by the
 * segment from its last sphere back to its first, is its polygon, split
 * into a fan of triangles from the centres' mean. Its bonds are the chain's
 * segments whose two spheres touch (the closing one too, for a ring).
 * Clusters A and B are entangled when a bond of B passes through A's
 * polygon or a bond of A through B's; a ring (a chain whose ends touch)
 * whose hole is too small for the bond's spheres to pass is never passed
 * through. Works on sphere positions alone, so the same code measures a
 * running simulation and a snapshot read back from disk.
 */
#ifndef TG_ENTANGLE_H
#define TG_ENTANGLE_H

#include "tangle.h"

/* What the measure needs of a shape, from its body-frame spheres. */
typedef struct tg_ent_shape {
    int n;            /* spheres */
    int *chain;       /* n local indices, chain order */
    int polygon;      /* 1 if the closed chain spans an area (3+ spheres, not all on a line) */
    int ring;         /* 1 if the chain's two ends touch: its hole must be passed through */
    double clearance; /* ring: the widest gap of its hole, largest over the polygon of the
                         distance to the nearest sphere's surface, m */
    int nbond;
    int *bond;        /* 2 per bond: local indices */
    double *bond_r;   /* per bond: the smaller radius of its two spheres, m */
    double *bond_len; /* per bond: its length, m (a rigid body's bonds keep it) */
    double reach;     /* largest distance of a sphere centre from the centres' mean, m */
    int planar;       /* 1 if the polygon lies in one plane (u shapes; z at 0 and 180) */
} tg_ent_shape;

tg_status tg_ent_shape_make(const tg_shape *s, tg_ent_shape *out, tg_error *err);
void tg_ent_shape_free(tg_ent_shape *e);

/* The clusters to measure: cluster c has shape shape[c] and its spheres'
 * centres at x[3 (first[c] + k)], k = 0 .. n-1 in the shape's local order. */
typedef struct tg_ent_bed {
    int nc;
    const int *shape;
    const int *first;
    const double *x;
} tg_ent_bed;

/* Scratch space kept between measurements (zeroed before first use). */
typedef struct tg_ent_work {
    double *g;        /* 3 per cluster: centres' mean */
    double *nrm;      /* 3 per cluster: unit normal of a planar polygon */
    int *order, *cell_start;
    size_t cap_g, cap_n, cap_c, cap_cells;
} tg_ent_work;
void tg_ent_work_free(tg_ent_work *w);

/* 1 if clusters a and b of the bed are entangled. */
int tg_ent_pair(const tg_ent_shape *shapes, const tg_ent_bed *bed, int a, int b);

/* count[c] = the number of clusters that cluster c is entangled with,
 * found among the clusters whose spheres can reach one another (a cell
 * grid on the centres' means: linear in the number of clusters). */
tg_status tg_ent_count(const tg_ent_shape *shapes, const tg_ent_bed *bed, int *count,
                       tg_ent_work *w, tg_error *err);
/* The figures of tg_entangle_stats from the counts and the clusters'
 * resident flags. */
void tg_ent_summarise(int nc, const int *count, const int *resident, tg_entangle_stats *out);
/* The same by testing every pair (tests). */
void tg_ent_count_all_pairs(const tg_ent_shape *shapes, const tg_ent_bed *bed, int *count);

#endif
