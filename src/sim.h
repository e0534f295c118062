/* sim.h: the simulation struct and the internal interfaces between modules.
 *
 * Layout (see docs/architecture.md):
 *  - bodies are sorted by the cell of their centre of mass at every
 *    neighbour rebuild (compacted on removal);
 *  - element spheres follow them, each body's spheres consecutive, and carry
 *    a persistent id (pid) so that contact histories can follow them;
 *  - a Verlet half list stores each candidate pair once, under the sphere of
 *    lower pid, sorted by partner pid, in two parts: the pairs in contact
 *    at the rebuild and those apart then (tg_late). Forces are computed per
 *    pair into a record, then each body sums its spheres' records in a fixed
 *    order, so the result is bitwise the same at any thread count.
 */
#ifndef TG_SIM_H
#define TG_SIM_H

#include "tangle.h"
#include "vec.h"
#include <stdint.h>

#define TG_MAX_MAT 8
#define TG_WALL_SLOTS 4 /* wall contacts remembered per sphere */
/* A pair's force record is two groups of three doubles, in two arrays: the
 * force on i (rec) and the contact point (rpt; in a bed of spheres,
 * sim->tau, the torque about either sphere's centre). GCC vectorises groups of 3
 * or 8 stores, not of 6 or 7 ('make bench' shows it, in ns per pair).
 * Records live only from the block of the pair pass that writes them to the
 * bodies that read them, a few blocks later: they are kept in per-thread
 * rings (tg_sched), not per pair of the list. */
/* Loops shorter than this run inline on the calling thread: entering an
 * OpenMP region costs microseconds even when its if-clause turns it off,
 * more than a small loop. TG_FOR(n, i, body) runs body for i in [0, n);
 * TG_FOR_R adds OpenMP clauses (reductions); TG_FOR_IF takes the test
 * itself (a loop over chunks of items tests the items, not the chunks). */
#define TG_OMP_MIN 256
#define TG_MAX_THREADS 256 /* threads the force pass and the neighbour scan use, at most */
#define TG_PRAGMA(x) _Pragma(#x)
#define TG_FOR_IF(par, n, i, clauses, ...)                                                    \
    do {                                                                                      \
        const int n_ = (n);                                                                   \
        if (par) {                                                                            \
            TG_PRAGMA(omp parallel for schedule(static) clauses)                              \
            for (int i = 0; i < n_; i++) { __VA_ARGS__ }                                      \
        } else {                                                                              \
            for (int i = 0; i < n_; i++) { __VA_ARGS__ }                                      \
        }                                                                                     \
    } while (0)
#define TG_FOR_R(n, i, clauses, ...) TG_FOR_IF((n) > TG_OMP_MIN, n, i, clauses, __VA_ARGS__)
#define TG_FOR(n, i, ...) TG_FOR_R(n, i, , __VA_ARGS__)

/* The pair pass (pairs.h) is compiled three times on x86-64 with GCC or
 * Clang (CMakeLists.txt defines TG_SIMD_LEVELS there): for the baseline, for
 * x86-64-v3 (AVX2) and for x86-64-v4 (AVX-512), and the widest the processor
 * has is used (sim->simd, set at creation; the environment variable
 * TG_SIMD = 0, 3 or 4 caps it, for tests). With -ffp-contract=off every
 * version computes the same bits: only the width of the lanes differs
 * (tests/test_determinism.c checks it). */

/* Calls name_x86v4, name_x86v3 or name_base with the arguments, the widest
 * that sim->simd allows (each a void function of one level's file). */
#ifdef TG_SIMD_LEVELS
#define TG_SIMD_CALL(sim, name, ...)                                                          \
    ((sim)->simd >= 4 ? name##_x86v4(__VA_ARGS__)                                             \
     : (sim)->simd >= 3 ? name##_x86v3(__VA_ARGS__)                                           \
                        : name##_base(__VA_ARGS__))
#else
#define TG_SIMD_CALL(sim, name, ...) name##_base(__VA_ARGS__)
#endif

/* How fast each thread got through its share of a loop (pace.c). */
typedef struct tg_pace {
    double spi[TG_MAX_THREADS]; /* seconds per item, a running mean; 0: none yet */
    int nt;                     /* the team it was measured for */
} tg_pace;

/* Constants of a material pair, computed once (SPEC §1.2). */
typedef struct tg_pairconst {
    double Ystar; /* effective Young's modulus */
    double Gstar; /* effective shear modulus */
    double mu;
    double damp;  /* 2 sqrt(5/6) |beta| */
    double t_over_n; /* sqrt(St / Sn) = sqrt(4 G* / Y*): eta_t = eta_n * this */
} tg_pairconst;

/* What the pair pass reads of a sphere, packed: a partner's nine values
 * lie in two cache lines instead of nine, one per array (the gathers from
 * nine arrays cost most of the pair pass at 400k spheres: docs/performance.md).
 * Written by the bodies (tg_body_advance) every step. */
typedef struct tg_sphkin {
    double x, y, z;    /* centre */
    double vx, vy, vz; /* velocity of the centre */
    double wx, wy, wz; /* angular velocity (the body's) */
} tg_sphkin;

/* Element spheres, structure of arrays, in body order (a body's spheres are
 * consecutive after every rebuild). */
typedef struct tg_spheres {
    int n, cap;
    uint32_t *pid;   /* persistent id */
    int32_t *body;   /* current body index */
    int32_t *local;  /* index within the body's shape */
    int32_t *mat;
    double *rad;
    double *mass;    /* mass of the whole cluster (SPEC §1.2) */
    tg_sphkin *kin;  /* position, velocity, spin (below) */
    double *x0, *y0, *z0; /* position at the last rebuild */
    int32_t *near;   /* k >= 0 if within radius + skin of a wall at the last
                        rebuild (only these can touch a wall before the next
                        one): the sphere is nlist[k]; else -1 */
    int nnear, near_cap;
    int32_t *nlist;  /* the near spheres, ascending */
    double *wrec;    /* 6 per near sphere: force and torque of its wall contacts */
    /* wall-contact history of the near spheres only (a sphere away from the
     * walls has none): TG_WALL_SLOTS slots per near sphere k */
    int32_t *wkey;   /* wall * 256 + feature, -1 when empty */
    double *wxi;     /* 3 per slot */
    double *wf;      /* 3 per slot: force on the sphere from that wall contact;
                        kept only after tg_sim_record_wall_forces */
    int32_t *okey;   /* keys and springs as the last rebuild left them, while */
    double *oxi;     /* the next one moves them over (tg_grid_mark_near_walls) */
    int hist_cap, old_cap; /* near spheres' worth in wkey.., in okey.. */
} tg_spheres;

/* Rigid bodies, structure of arrays, in insertion order. */
typedef struct tg_bodies {
    int n, cap;
    int64_t *id;
    int32_t *shape;
    int32_t *mat;
    double *mass;
    tg_vec3 *inertia;  /* principal moments */
    double *inv_mass;  /* 1 / mass and 1 / inertia, derived (not in checkpoints): */
    tg_vec3 *inv_inertia; /* divides are slow, and on the integrator's critical path */
    tg_vec3 *pos, *vel;
    tg_quat *q;
    tg_vec3 *angmom;   /* world-frame angular momentum */
    tg_vec3 *force, *torque;
    int32_t *first;    /* spheres of body b: sph_of[first[b] + k] */
    int32_t *sph_of;   /* current sphere index of (body, k) */
    int sph_cap;       /* entries of sph_of */
} tg_bodies;

/* The Verlet half list with per-pair history. The history (start, jpid,
 * xi, touch: capacity cap, xcap, cap_s) is what the previous list keeps for the
 * merge at a rebuild; the work arrays (i, j, rstart, rlist: capacity wcap,
 * wcap_s) exist in the current list only. */
typedef struct tg_pairs {
    int n, cap, wcap;
    int ns;            /* spheres the list was built for */
    int32_t *start;    /* n_spheres + 1 offsets */
    int32_t *i;        /* owner's current index (for the flat force pass) */
    int32_t *j;        /* partner's current index */
    uint32_t *jpid;    /* partner's pid (history lookup at rebuild) */
    double *xi;        /* 3 per pair: tangential spring of i relative to j */
    uint8_t *touch;    /* 1 while in contact */
    int32_t *rstart;   /* reverse index: pairs in which a sphere is j */
    int32_t *rlist;
    int cap_s, wcap_s; /* entries of start, of rstart */
    int xcap;          /* pairs' worth of xi and touch (the part in contact's only: tg_late) */
} tg_pairs;

/* The list in two parts, split at every rebuild (grid.c): sim->p holds the
 * pairs in contact at the rebuild, which the pair pass computes in full
 * (pairs.h) into records that every body sums; sim->q the pairs apart,
 * each in the same canonical form (under the owner of lower pid, by
 * partner pid). In the benchmark beds 28-42% of the list is apart at a
 * rebuild, and computing them in full was 15-23% of the step
 * (docs/performance.md). The pairs apart take only a distance test, in the
 * block of the pair pass where their owner's own pairs are (tg_sched:
 * sfirst), while its spheres are in the cache. The few that come into
 * contact before the next rebuild (late contacts: at most 0.2% of the pairs
 * apart in every benchmark bed) are computed there with the same force law
 * into the late list of the block's range, and their bodies add them after
 * all their other records (tg_spheres_force). A late contact's spring lives
 * in the late list from pass to pass (slot says where it was at the last
 * one): a pair apart has none, so sim->q holds neither springs nor contact
 * flags (xi and touch stay NULL). */
typedef struct tg_latelist {
    int n;             /* its late contacts, ascending pair of sim->q */
    size_t cap;        /* entries of each array */
    int32_t *q;        /* their pairs in sim->q */
    double *xi;        /* 3 per contact: its tangential spring */
    double *rec, *rpt; /* 3 each per contact, as the pair records (tg_sched) */
    uint8_t *touch;    /* per contact: the pair pass's flag (always 1 after it) */
    int oom;           /* no room could be made: the step fails */
} tg_latelist;

typedef struct tg_late {
    tg_latelist *cur, *old; /* per range of the force pass: this pass, the last one */
    int nlist;         /* lists of each */
    int n;             /* late contacts of the last pass in all */
    uint8_t *hit;      /* per pair of sim->q: 1 if it touched at the last pass */
    int32_t *slot;     /* per pair of sim->q with hit: its entry, k << 8 | range */
    size_t hcap;       /* entries of hit and slot */
    uint8_t *flag;     /* per sphere: 1 if it has a late contact (fcap entries) */
    size_t fcap;
} tg_late;

/* Where pair q of sim->q (hit) has its late contact: list and entry. */
#define TG_LATE_LIST(L, q) ((L)->slot[q] & 255)
#define TG_LATE_ENTRY(L, q) ((L)->slot[q] >> 8)

/* When each body's forces are complete (contact.c): the pair pass runs in
 * blocks of bs <= TG_BLOCK pairs, and a body is finished right after the block
 * that holds the last record it reads, while its records are still in
 * cache. Made at each rebuild and on loading (tg_contact_prepare).
 *
 * Where the records are: thread range t (blocks [nblk t/nt, nblk (t+1)/nt))
 * writes its first `head` blocks into its own head, kept through the pass
 * (bodies that begin in the range before, deferred, read them after the
 * barrier), and the rest into its own ring of `ring` pairs (a power of two):
 * pair p at 3 (p & (ring - 1)). A body's records span at most `span` blocks,
 * so a ring of span blocks or more holds every record until it is read.
 * Where the ranges are too short for this (small systems), one array holds
 * every pair's records (ring = 0). docs/architecture.md. */
#define TG_BLOCK 2048 /* 96 KiB of records; 512 to 8192 measured within 10% of each other */
typedef struct tg_sched {
    int nb, np, ns, nblk; /* bodies, pairs, spheres and blocks it was made for */
    int bs;            /* pairs per block (the last may have fewer) */
    int nt;            /* threads the blocks were split for: nblk is a multiple */
    int span;          /* blocks that any body's records span, at most */
    int ahead;         /* spheres a partner lies past its owner, at most (capped) */
    int head;          /* blocks of each range kept in its head (0: one array) */
    int ring;          /* pairs in each range's ring, a power of two (0: none) */
    size_t per;        /* pairs' worth of records per range: head, then ring */
    double *rec, *rpt; /* 3 doubles per pair each (rpt: point, or torque);
                          one block, rpt inside rec's */
    size_t cap_rec;    /* doubles of that block */
    int32_t *plo;      /* per body: the first pair record it reads, or -1 */
    int32_t *bstart;   /* nblk + 1 offsets into order */
    int32_t *order;    /* bodies by the block after which they are complete */
    int32_t *defer;    /* per thread, the bodies that wait for another's blocks */
    int32_t *qfirst;   /* nblk + 1: block k's near-wall spheres, nlist[qfirst[k] ..
                          qfirst[k+1]), are those whose own pairs begin in it;
                          their wall contacts are computed with it */
    int32_t *sfirst;   /* nblk + 1: and its spheres, [sfirst[k], sfirst[k+1]):
                          the pairs apart that they own are tested with it (tg_late) */
    size_t cap_b, cap_o, cap_d, cap_k, cap_q, cap_f; /* entries of the arrays */
    int ndef[TG_MAX_THREADS]; /* per thread, during the pass: bodies in defer */
    /* Range t is the blocks [cut[t], cut[t + 1]). The cuts follow how fast
     * each thread got through its blocks in the passes before (pace, per
     * block; busy: the last pass's seconds), so that the threads reach the
     * barrier together even where the cores run at different speeds or the
     * ranges cost differently (set_cuts in contact.c, pace.c). Where a range
     * ends changes nothing in what is computed. */
    int32_t cut[TG_MAX_THREADS + 1];
    int32_t bcut[TG_MAX_THREADS + 1]; /* the first body of range t's first block:
                          the bodies' first half step splits at these, so
                          that a thread steps the bodies it has just summed */
    tg_pace pace;
    double busy[TG_MAX_THREADS];
} tg_sched;

/* Where the records of a body lie (tg_sched): pair p is in the head at
 * 3 (p - hlo) if 0 <= p - hlo < hn, else in the ring at 3 (p & mask). */
typedef struct tg_recmap {
    int32_t hlo;
    uint32_t hn, mask;
    const double *hrec, *hrpt, *rrec, *rrpt;
} tg_recmap;

typedef struct tg_grid {
    double lo[3], cell;
    int dim[3];
    long ncells;
    int32_t *head;        /* ncells + 1 offsets into csph */
    int32_t *csph;        /* the spheres by cell (cell lists, at the last rebuild) */
    size_t head_cap;      /* entries */
    int32_t *cellof;      /* per sphere: its cell */
    int32_t *perm;        /* new index -> old index */
    int32_t *bmap;        /* old body index -> new, -1 if removed */
    size_t sph_cap, body_cap; /* entries of cellof/perm/csph (csph: TG_ROW_COPY more), of bmap */
    int32_t *bperm;       /* bodies: new index -> old, at the reordering */
    size_t bperm_cap;
    void *scratch;        /* reorder buffer */
    size_t scratch_bytes;
    int32_t **buf;        /* per thread: partners found by the neighbour scan */
    size_t *buf_cap;      /* entries of buf[t] */
    int nbuf;
    tg_pace pace;         /* the neighbour scan's threads, per sphere */
} tg_grid;

typedef enum { TG_WALL_PLANE = 1, TG_WALL_PROFILE = 2 } tg_wall_type;

typedef struct tg_wall {
    tg_wall_type type;
    int mat;
    int enabled;
    tg_vec3 point, normal;  /* plane */
    int npts;               /* profile */
    double *r, *z;
    double *geo;            /* TG_GEO per point, what hit_profile needs of the
                               profile alone (wall.c: profile_geometry) */
    int first_seg;          /* profile segments before this one are gone (an
                               opened shutter); feature numbers stay */
} tg_wall;

/* One contact between a sphere and a wall feature. */
typedef struct tg_wallhit {
    int32_t key;       /* wall * 256 + feature */
    double overlap;
    tg_vec3 normal;    /* unit, from the wall towards the sphere centre */
} tg_wallhit;

/* Where the time goes (tangle run --profile). */
enum { TG_PROF_PAIRS, TG_PROF_WALLS, TG_PROF_NEIGH, TG_PROF_HISTORY, TG_PROF_INTEGRATE,
       TG_PROF_N };

#include <time.h>
static inline double tg_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct tg_sim {
    tg_sim_params par;
    double t;
    long step;
    tg_shape **shapes;
    int nshapes, shapes_cap;
    tg_material mat[TG_MAX_MAT];
    int nmat;
    tg_pairconst pc[TG_MAX_MAT][TG_MAX_MAT];
    tg_bodies b;
    tg_spheres s;
    tg_pairs p;           /* the current list's pairs in contact at its rebuild */
    tg_pairs q;           /* and those apart then (tg_late) */
    tg_late late;         /* the contacts of q since the rebuild */
    tg_pairs pold;        /* the previous one, during a rebuild */
    tg_sched sched;       /* when each body's forces are complete */
    tg_grid g;
    tg_wall *walls;
    int nwalls;
    double rmax;          /* largest element radius */
    int need_rebuild;
    int forces_valid;     /* forces of the current state are known */
    uint32_t next_pid;
    int64_t next_bid;
    long rebuilds;
    int contacts, wall_contacts;
    double max_overlap;
    double prof[TG_PROF_N]; /* seconds */
    int simd;             /* 0, 3 or 4: the pair pass's lane width (above) */
    int lanes;            /* 1: bodies advanced in vector lanes (advance.h); the
                             environment variable TG_LANES=0 says none (tests) */
    long advanced_scalar; /* body advances the lanes left to the scalar way */
    int block;            /* pairs per block at most: TG_BLOCK, or less where the
                             environment variable TG_BLOCK_PAIRS says so (tests:
                             small blocks put a small bed's records in rings) */
    int cuts;             /* how the force pass's ranges are cut (tg_sched): 0 by
                             the threads' pace; 1 evenly (TG_CUTS=even); 2 at
                             random every step (TG_CUTS=jitter; tests: the
                             results must not depend on it) */
    /* what every sphere shares, set at each rebuild (tg_contact_prepare):
     * the pair pass takes these once instead of per pair */
    int mat1;             /* their one material, or -1 */
    int same_rm;          /* 1 if they all have one radius and one mass: */
    double u1[4];         /* R, M, R* = R/2, m* = M/2 (computed as per pair) */
    int tau;              /* 1 if, besides, every body is one sphere at its
                             centre: the pair records hold torques (pairs.h) */
};

/* Resizes array p (an lvalue) to n elements; on failure returns -1 from
 * the function that uses it, p as it was. */
#define TG_RESIZE(p, n)                                                                       \
    do {                                                                                      \
        void *q_ = realloc((p), (size_t)(n) * sizeof *(p));                                   \
        if (!q_)                                                                              \
            return -1;                                                                        \
        (p) = q_;                                                                             \
    } while (0)

/* The first k in [0, n) with a[k] >= v, or n (a ascending). */
static inline int tg_first_at_least(const int32_t *a, int n, int32_t v)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (a[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* 1 if a body of shape sh is one sphere at its centre of mass (then I1 =
 * I2 = I3, and the sphere's centre is the body's). */
static inline int tg_shape_centred(const tg_shape *sh)
{
    return sh->n == 1 && sh->pos[0] == 0.0 && sh->pos[1] == 0.0 && sh->pos[2] == 0.0;
}

/* error.c: sets err (if not NULL) and returns code */
tg_status tg_error_set(tg_error *err, tg_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* contact.c */
void tg_pairconst_set(tg_pairconst *pc, const tg_material *a, const tg_material *b);
int tg_contact_prepare(tg_sim *sim); /* after a rebuild or a checkpoint load; -1: out of memory */
/* The records' memory (sched.rec), at least bytes of it, for a rebuild's
 * own use until its tg_contact_prepare: the records are written and read
 * within one force pass, so it is free between passes (grid.c keeps the
 * previous list's springs in it). NULL: out of memory. */
void *tg_sched_borrow(tg_sim *sim, size_t bytes);
/* The late contacts (tg_late) in pair order, for the checkpoint: their
 * count, or with q and xi (room for the count) their pairs of sim->q and
 * springs. tg_late_set makes n of them the last pass's; -1: out of memory. */
int tg_late_get(const tg_sim *sim, int32_t *q, double *xi);
int tg_late_set(tg_sim *sim, int n, const int32_t *q, const double *xi);
/* The spring of pair q of sim->q, or NULL if it is apart. */
static inline double *tg_late_xi(const tg_late *L, int q)
{
    return L->hit[q] ? L->cur[TG_LATE_LIST(L, q)].xi + 3 * (size_t)TG_LATE_ENTRY(L, q) : NULL;
}
/* Room for the pairs of sim->q (their hit and slot), all apart; -1: out of memory. */
int tg_late_clear(tg_sim *sim);
void tg_contact_pairs(tg_sim *sim);   /* the pair pass alone (the benchmark times it) */
/* 1 if the schedule was made for another thread count than the force pass
 * would use now: tg_contact_prepare again before tg_contact_forces */
int tg_contact_stale(const tg_sim *sim);
/* All contact forces of the current state, summed onto the bodies, which
 * are then kicked by h (none when h = 0). Returns the lowest body index
 * whose state is not finite, or -1; TG_CONTACT_OOM if the late contacts
 * (tg_late) found no memory. */
#define TG_CONTACT_OOM (-2)
int tg_contact_forces(tg_sim *sim, double h);
int tg_simd_level(void); /* what the processor and TG_SIMD allow */

/* pace.c */
/* thread u of a team of nt took seconds for items: its pace's running mean */
void tg_pace_note(tg_pace *p, int nt, int u, double seconds, long items);
/* cut (nt + 1 entries) splits [0, n) into nt contiguous shares in proportion
 * to the threads' speeds (even before any is measured, or with
 * sim->cuts = 1; at random with 2): each share but the last at least minlen
 * items, the last at least lastmin (the caller makes n >= (nt - 1) minlen +
 * lastmin) */
void tg_pace_cut(const tg_sim *sim, const tg_pace *p, int nt, int n, int minlen, int lastmin,
                 int32_t *cut);

/* body.c */
/* first half of a step: kick by dt/2, drift by dt, place the spheres;
 * returns 1 if a sphere moved more than skin/2 since the last rebuild */
int tg_body_advance(tg_sim *sim, double dt);
void tg_body_place_spheres(tg_sim *sim);
/* sum the sphere forces onto the bodies list[0..n), their pair records
 * where m says (tg_recmap), then (h > 0) kick them by h; returns the lowest
 * body index with a non-finite state after the kick, or sim->b.n if none */
int tg_body_finish_list(tg_sim *sim, const int32_t *list, int n, double h, const tg_recmap *m);
tg_vec3 tg_body_omega(const tg_sim *sim, int b);
int tg_body_reserve(tg_bodies *b, int n);
int tg_spheres_reserve(tg_spheres *s, int n);
int tg_body_compact(tg_sim *sim, int32_t *bmap);
void tg_body_derive(tg_bodies *B, int b); /* inv_mass, inv_inertia from mass, inertia */
int tg_body_map_spheres(tg_sim *sim);
void tg_body_reorder(tg_sim *sim, int32_t *bmap, int32_t *perm, void *scratch);

/* grid.c */
int tg_grow(void **p, size_t *cap, size_t n, size_t sz); /* room for n of size sz, doubling */
/* Counting sort: the i in [0, n) with key[i] >= 0, by key (ascending i within
 * a key), into out; start (nkeys + 1 entries) gets each key's offset in out. */
void tg_bucket(const int32_t *key, int n, long nkeys, int32_t *start, int32_t *out);
int tg_grid_needs_rebuild(const tg_sim *sim);
int tg_grid_rebuild(tg_sim *sim);
/* the near-wall spheres and their wall histories from the positions at the
 * last rebuild; on entry near[s] indexes sphere s's history in okey/oxi (or
 * is -1); -1: out of memory */
int tg_grid_mark_near_walls(tg_sim *sim);
int tg_wall_history_reserve(tg_spheres *S, int n, int old); /* n near spheres' worth */
void tg_wall_history_retire(tg_spheres *S); /* the current histories become the old */

/* Sphere s's wall slots, or NULL if it is not near a wall (then it has none). */
static inline int32_t *tg_sphere_wkey(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 ? S->wkey + (size_t)S->near[s] * TG_WALL_SLOTS : NULL;
}
static inline double *tg_sphere_wxi(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 ? S->wxi + (size_t)S->near[s] * 3 * TG_WALL_SLOTS : NULL;
}
static inline double *tg_sphere_wf(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 && S->wf ? S->wf + (size_t)S->near[s] * 3 * TG_WALL_SLOTS : NULL;
}

/* wall.c */
int tg_wall_hits(const tg_wall *w, int wall_index, tg_vec3 c, double rad, tg_wallhit *out, int max);
int tg_wall_may_touch(const tg_wall *w, tg_vec3 c, double rad); /* 0: certainly no hit */

/* shape.c */
void tg_shape_mass_integrate(int n, const double *c, const double *r, double density, int res,
                             double *vol, double com[3], double I[9]);

#endif
