/* Contact at the edges of the analytic vessel wall (SPEC §1.6: "walls are
 * exact analytic surfaces ... with correct contact at their edges").
 *
 * The vessel is one surface of revolution, profile (r, z):
 *   (0,0) --shutter-- (r_out,0) --cone-- (R,z_cone) --cylinder-- (R,z_top)
 * with R = 0.9 m, r_out = 0.4 m, a 30 deg cone (z_cone = 0.5 tan 30), as
 * run.c builds it. Feature numbers: vertex v -> 2v, segment k -> 2k+1, so
 *   0 axis point, 1 shutter, 2 outlet rim, 3 cone, 4 seam, 5 cylinder, 6 top.
 * Opening the shutter (first_seg = 1) makes the rim (2) a free, convex edge;
 * the seam (4) is a concave corner seen from inside.
 *
 * What is physically expected, and checked:
 * (1) Geometry of tg_wall_hits, against hand-computed overlaps and normals
 *     within 1e-12:
 *     - a sphere against the cone or the cylinder: one face contact, normal
 *       the face's inward normal, overlap = radius - distance to the face;
 *     - in the seam (concave): both faces push, each along its own normal,
 *       and no vertex contact (that would count the corner twice);
 *     - on the open rim (convex): exactly one contact, the vertex, with
 *       normal along the line from the nearest rim-circle point to the centre
 *       and overlap = radius - that distance, for every direction of the
 *       centre from the rim outside the cone's strip; the overlap and normal
 *       are continuous where the vertex region meets the cone's strip;
 *     - with the shutter closed, a sphere by the shutter-cone corner gets
 *       only the shutter; at the axis (rho = 0) it gets one contact, normal
 *       +z, overlap radius - z;
 *     - deep in a concave corner (large overlaps, e.g. a sphere driven into
 *       the shutter-cone corner during filling) each face's contact is the
 *       distance to that finite face, which past the face's end is the
 *       distance to the corner vertex: the sum of the overlaps must not jump
 *       when the centre crosses the normal line through a face's end.
 * (2) A sphere (R = 15 mm, paper material, shutter open, gravity on) placed
 *     on the cone just above the rim rolls down, over the rim edge, and drops
 *     into the outlet; a second one starts on the rim itself. A sphere
 *     cannot rest on a convex edge: a single point contact can only balance
 *     gravity if the contact normal is vertical, and at the open rim every
 *     vertex normal leans at least 30 deg towards the axis (the rim-side
 *     limit is the cone's normal), so it rolls or slides off inwards. Every
 *     step: at most one wall contact; feature cone face or rim vertex only;
 *     the contact force's component along the expected normal (cone normal,
 *     or rim point -> centre) equals the Hertz normal force of SPEC §1.2 for
 *     the hand-computed overlap and approach speed (so the normal direction
 *     and overlap are the exact ones); the tangential part obeys Coulomb; the
 *     total wall force changes by less than 0.02 W per step, including at the
 *     face -> vertex hand-over (losing the tangential spring there would jump
 *     by the rolling friction, 2/7 W sin 30 = 0.14 W; two contacts at once by
 *     about W).
 * (3) A sphere rolling up the cone into the seam. It cannot roll over a
 *     concave corner: it rolls up, meets the cylinder, bounces back (e=0.97)
 *     and rolls back down. The cylinder contact starts from zero force
 *     (Hertz, no jump), the cone contact carries on undisturbed, both act
 *     along their own face normals, no vertex contact ever appears, and the
 *     force changes by less than 0.1 W per step (the smooth Hertz rate at the
 *     2 cm/s arrival speed used is ~0.03 W per step).
 * (4) Shutter: a sphere dropped (from touching) onto the closed shutter near
 *     the rim settles with exactly one contact, the shutter face, pushing up
 *     with its weight within 1%; after first_seg = 1 a sphere over the hole
 *     falls freely (no contact, exact free-fall), and one whose footprint
 *     overlaps the rim circle hits the rim edge only (vertex contacts, normal
 *     checked as in (2)) and still falls through the outlet.
 * (5) The bound that the rebuild's near-wall marking asks first
 *     (tg_wall_may_touch: 0 = certainly no contact) never passes over a
 *     sphere that tg_wall_hits touches: 400,000 random centres in and around
 *     the vessel (shutter closed and open), radii from 1 mm to 10 cm, a
 *     quarter of them within 1e-9 m of the contact distance from a random
 *     point of a face, along its normal, where the two tests' rounding
 *     differs (a bound tighter by 1e-9 of the radius fails here).
 *     It must also pass over most of the far ones (else it is no bound).
 * (6) tg_wall_hits, which passes over the segments far from a sphere and the
 *     vertices at their ends before its test, against the test of every
 *     feature as docs/model.md (§6) writes it, computed here: the same
 *     features in the same order, the same overlaps and normals (to 1e-12),
 *     for 600,000 random centres and radii around the vessel (shutter closed
 *     and open) and around a zig-zag profile whose segments are shorter than
 *     the largest spheres (so a sphere reaches several segments and edges),
 *     a third of them within 1e-9 m of the contact distance from a face and
 *     a third from a vertex, where a bound too tight would lose a contact.
 */
#include "check.h"
#include "step/sim.h"
#include <string.h>

#define RV 0.9        /* vessel radius */
#define ROUT 0.4      /* outlet radius */
#define ZTOP 3.0
#define RAD 0.015     /* sphere radius */
#define DT 5e-5

static const double S30 = 0.5;
static double C30, T30, ZC; /* cos 30, tan 30, z of the seam */

static tg_material mat_p; /* the test's material */
static double Ystar, damp_c;

static void constants(void)
{
    C30 = cos(M_PI / 6.0);
    T30 = tan(M_PI / 6.0);
    ZC = (RV - ROUT) * T30;
    mat_p = tg_material_paper();
    /* SPEC §1.2 for a sphere on a wall of the same material */
    Ystar = 1.0 / (2.0 * (1.0 - mat_p.nu * mat_p.nu) / mat_p.E);
    double le = log(mat_p.e);
    damp_c = 2.0 * sqrt(5.0 / 6.0) * fabs(le / sqrt(le * le + M_PI * M_PI));
}

/* Hertz normal force of SPEC §1.2 on a sphere (radius RAD, mass m) against a
 * wall: overlap delta, approach speed vn (> 0 approaching), clamped at 0. */
static double hertz_fn(double delta, double vn, double m)
{
    double Sn = 2.0 * Ystar * sqrt(RAD * delta);
    double fn = (2.0 / 3.0) * Sn * delta + damp_c * sqrt(Sn * m) * vn;
    return fn > 0.0 ? fn : 0.0;
}

/* A sim with gravity (0, 0, -9.81), the vessel as its only wall (index 0,
 * which record() assumes) and the sphere shape (index 0). */
static tg_sim *make_sim(int *wall)
{
    tg_sim_params p = tg_sim_params_default();
    p.dt = DT;
    p.threads = 1;
    tg_sim *sim;
    tg_error err;
    if (tg_sim_create(&p, &sim, &err) != TG_OK) {
        printf("FAIL sim_create: %s\n", err.msg);
        return NULL;
    }
    int m = tg_sim_add_material(sim, &mat_p);
    double pr[4] = {0.0, ROUT, RV, RV}, pz[4] = {0.0, 0.0, ZC, ZTOP};
    *wall = tg_sim_add_profile(sim, 4, pr, pz, m);
    tg_shape *sh;
    tg_shape_create("sphere", RAD, mat_p.density, &sh, &err);
    tg_sim_add_shape(sim, sh);
    return sim;
}

static void vcheck(const char *what, tg_vec3 got, tg_vec3 want, double tol)
{
    char w[160];
    snprintf(w, sizeof w, "%s: normal x", what);
    CHECK_ABS(w, got.x, want.x, tol);
    snprintf(w, sizeof w, "%s: normal y", what);
    CHECK_ABS(w, got.y, want.y, tol);
    snprintf(w, sizeof w, "%s: normal z", what);
    CHECK_ABS(w, got.z, want.z, tol);
}

/* A point of the meridian half-plane at azimuth phi. */
static tg_vec3 mer(double rho, double z, double phi)
{
    return v3(rho * cos(phi), rho * sin(phi), z);
}

/* ---- (1) geometry -------------------------------------------------------- */

static int find_key(const tg_wallhit *h, int n, int key)
{
    for (int k = 0; k < n; k++)
        if (h[k].key == key)
            return k;
    return -1;
}

static void one_hit(const char *what, const tg_wall *w, tg_vec3 c, int key, double ov,
                    tg_vec3 normal)
{
    tg_wallhit h[8];
    int n = tg_wall_hits(w, 0, c, RAD, h, 8);
    char s[160];
    snprintf(s, sizeof s, "%s: contacts", what);
    CHECK_ABS(s, n, 1, 0);
    if (n < 1)
        return;
    snprintf(s, sizeof s, "%s: feature", what);
    CHECK_ABS(s, h[0].key, key, 0);
    snprintf(s, sizeof s, "%s: overlap", what);
    CHECK_ABS(s, h[0].overlap, ov, 1e-12);
    vcheck(what, h[0].normal, normal, 1e-12);
}

static void geometry(void)
{
    printf("-- (1) geometry of tg_wall_hits\n");
    int wi;
    tg_sim *sim = make_sim(&wi);
    tg_wall *w = &sim->walls[wi];
    const double phi = 0.7; /* azimuth: a generic meridian */
    tg_vec3 er = v3(cos(phi), sin(phi), 0.0), ez = v3(0, 0, 1);
    tg_vec3 ncone = v3_axpy(v3_scale(er, -S30), C30, ez); /* inward cone normal */
    tg_vec3 ncyl = v3_scale(er, -1.0);

    for (int open = 0; open <= 1; open++) {
        w->first_seg = open;
        const char *tag = open ? "open" : "closed";
        char s[160];
        /* cone face: foot 0.2 m up the slope, centre 10 mm off it */
        double sft = 0.2, d = 0.010;
        tg_vec3 c = mer(ROUT + sft * C30 - d * S30, sft * S30 + d * C30, phi);
        snprintf(s, sizeof s, "cone face (shutter %s)", tag);
        one_hit(s, w, c, 3, RAD - d, ncone);
        /* cylinder face at z = 1 m, centre 12 mm from it */
        d = 0.012;
        snprintf(s, sizeof s, "cylinder face (shutter %s)", tag);
        one_hit(s, w, mer(RV - d, 1.0, phi), 5, RAD - d, ncyl);

        /* seam (concave): centre 10 mm from the cylinder, 5 mm above the seam */
        tg_wallhit h[8];
        c = mer(RV - 0.010, ZC + 0.005, phi);
        int n = tg_wall_hits(w, 0, c, RAD, h, 8);
        snprintf(s, sizeof s, "seam (shutter %s): two face contacts", tag);
        CHECK_ABS(s, n, 2, 0);
        int kc = find_key(h, n, 3), ky = find_key(h, n, 5);
        snprintf(s, sizeof s, "seam (shutter %s): cone and cylinder, no vertex", tag);
        CHECK(s, kc >= 0 && ky >= 0 && find_key(h, n, 4) < 0);
        if (kc >= 0 && ky >= 0) {
            /* distance to the cone line through (R, z_cone): (q - V) . n */
            double dc = -0.010 * -S30 + 0.005 * C30;
            snprintf(s, sizeof s, "seam (shutter %s): cone overlap", tag);
            CHECK_ABS(s, h[kc].overlap, RAD - dc, 1e-12);
            snprintf(s, sizeof s, "seam (shutter %s): cone", tag);
            vcheck(s, h[kc].normal, ncone, 1e-12);
            snprintf(s, sizeof s, "seam (shutter %s): cylinder overlap", tag);
            CHECK_ABS(s, h[ky].overlap, RAD - 0.010, 1e-12);
            snprintf(s, sizeof s, "seam (shutter %s): cylinder", tag);
            vcheck(s, h[ky].normal, ncyl, 1e-12);
        }
        /* a sphere sitting in the seam, touching both faces with 0.1 mm
         * overlap: centre on the bisector, at distance RAD - 1e-4 from both */
        double dd = RAD - 1e-4;
        /* centre = V + (-dd, b) with (-dd)(-S30) + b C30 = dd */
        double b = dd * (1.0 - S30) / C30;
        c = mer(RV - dd, ZC + b, phi);
        n = tg_wall_hits(w, 0, c, RAD, h, 8);
        kc = find_key(h, n, 3);
        ky = find_key(h, n, 5);
        snprintf(s, sizeof s, "sphere in the seam (shutter %s): cone + cylinder only", tag);
        CHECK(s, n == 2 && kc >= 0 && ky >= 0);
        if (n == 2 && kc >= 0 && ky >= 0) {
            snprintf(s, sizeof s, "sphere in the seam (shutter %s): cone overlap", tag);
            CHECK_ABS(s, h[kc].overlap, 1e-4, 1e-12);
            snprintf(s, sizeof s, "sphere in the seam (shutter %s): cylinder overlap", tag);
            CHECK_ABS(s, h[ky].overlap, 1e-4, 1e-12);
        }
    }

    /* open rim (convex edge): centre at distance d from the rim point in the
     * direction psi of the (r, z) plane. The vertex region is psi in
     * [120, 300] deg (beyond the start of the cone: (q - rim).(C30,S30) <= 0);
     * psi = 120 deg is the cone's normal. */
    w->first_seg = 1;
    const double d = 0.011;
    const double psis[] = {120.0, 125.0, 150.0, 180.0, 210.0, 250.0, 299.0};
    for (size_t k = 0; k < sizeof psis / sizeof psis[0]; k++) {
        double ps = psis[k] * M_PI / 180.0;
        tg_vec3 c = mer(ROUT + d * cos(ps), d * sin(ps), phi);
        tg_vec3 nrm = v3_axpy(v3_scale(er, cos(ps)), sin(ps), ez);
        char s[160];
        snprintf(s, sizeof s, "open rim, centre at %g deg from the rim", psis[k]);
        one_hit(s, w, c, 2, RAD - d, nrm);
    }
    /* just inside the cone's strip (psi = 120 - a): the cone face, overlap
     * RAD - d cos a; continuous with the vertex at a -> 0 */
    {
        double a = 1e-7, ps = 2.0 * M_PI / 3.0 - a;
        tg_vec3 c = mer(ROUT + d * cos(ps), d * sin(ps), phi);
        one_hit("open rim, centre 1e-7 rad inside the cone strip", w, c, 3, RAD - d * cos(a),
                ncone);
        a = 0.3;
        ps = 2.0 * M_PI / 3.0 - a;
        c = mer(ROUT + d * cos(ps), d * sin(ps), phi);
        one_hit("open rim, centre 0.3 rad inside the cone strip", w, c, 3, RAD - d * cos(a),
                ncone);
    }
    /* the rim point is the nearest point of the rim circle: the centre off
     * the meridian plane of x is still handled by its own meridian */
    {
        double ps = 200.0 * M_PI / 180.0, ph2 = -2.5;
        tg_vec3 er2 = v3(cos(ph2), sin(ph2), 0.0);
        tg_vec3 c = mer(ROUT + d * cos(ps), d * sin(ps), ph2);
        tg_vec3 rimpt = v3_scale(er2, ROUT);
        tg_vec3 nrm = v3_scale(v3_sub(c, rimpt), 1.0 / v3_norm(v3_sub(c, rimpt)));
        one_hit("open rim, azimuth -2.5 rad", w, c, 2, RAD - v3_norm(v3_sub(c, rimpt)), nrm);
    }
    /* nothing within reach: a sphere in the middle of the hole */
    {
        tg_wallhit h[8];
        CHECK_ABS("open outlet, sphere at the axis: contacts",
                  tg_wall_hits(w, 0, v3(0, 0, 0.001), RAD, h, 8), 0, 0);
    }

    /* shutter closed */
    w->first_seg = 0;
    /* by the shutter-cone corner (concave, 150 deg): centre 16 mm from the
     * rim point at 150 deg (13.9 mm inside the rim, 8 mm up): only the
     * shutter. The cone's nearest point is its end, the rim point, out of
     * reach. */
    {
        double ps = 150.0 * M_PI / 180.0;
        tg_vec3 c = mer(ROUT + 0.016 * cos(ps), 0.016 * sin(ps), phi);
        one_hit("closed shutter, by the shutter-cone corner", w, c, 1, RAD - 0.016 * sin(ps), ez);
    }
    /* at the axis above the shutter: one contact, +z, overlap RAD - z. (The
     * library reports it as vertex 0, the axis point of the profile, which
     * gives the same force as the face.) */
    {
        tg_wallhit h[8];
        int n = tg_wall_hits(w, 0, v3(0, 0, 0.012), RAD, h, 8);
        CHECK_ABS("closed shutter, at the axis: contacts", n, 1, 0);
        if (n == 1) {
            CHECK("closed shutter, at the axis: shutter face or axis point",
                  h[0].key == 0 || h[0].key == 1);
            CHECK_ABS("closed shutter, at the axis: overlap", h[0].overlap, RAD - 0.012, 1e-12);
            vcheck("closed shutter, at the axis", h[0].normal, ez, 1e-12);
        }
        n = tg_wall_hits(w, 0, v3(1e-9, 0, 0.012), RAD, h, 8);
        CHECK_ABS("closed shutter, 1 nm off the axis: contacts", n, 1, 0);
        if (n == 1) {
            CHECK_ABS("closed shutter, 1 nm off the axis: feature", h[0].key, 1, 0);
            CHECK_ABS("closed shutter, 1 nm off the axis: overlap", h[0].overlap, RAD - 0.012,
                      1e-12);
            vcheck("closed shutter, 1 nm off the axis", h[0].normal, ez, 1e-12);
        }
    }
    /* Concave corner, deep in it. Each face's contact is the distance to that
     * face (a finite segment); where the centre is past the end of a face,
     * that face's nearest point is its end, the corner vertex, so in a
     * concave corner the vertex carries on that face's contact and nothing
     * jumps when the centre crosses the normal line through a face's end.
     * It takes large overlaps to get there (the centre must be within RAD
     * of the vertex while outside one face's strip: an overlap of at least
     * RAD (1 - cos 30) = 0.134 RAD with the other face at this 150 deg
     * corner), which the fill's impacts reach (SPEC §1.7). */
    {
        /* (a) centre 0.9 RAD above the shutter, crossing rho = r_out, the
         * normal line through the shutter's end: shutter overlap 0.1 RAD on
         * both sides (face, then its end point at 0.9 RAD), cone 0.22 RAD */
        double z = 0.9 * RAD, eps = 1e-9;
        tg_wallhit h[8];
        double tot[2];
        int cnt[2];
        for (int side = 0; side < 2; side++) {
            int n = tg_wall_hits(w, 0, mer(ROUT + (side ? eps : -eps), z, phi), RAD, h, 8);
            cnt[side] = n;
            tot[side] = 0.0;
            for (int k = 0; k < n; k++)
                tot[side] += h[k].overlap;
        }
        printf("     deep in the shutter-cone corner, rho = r_out -/+ 1 nm, z = 0.9 RAD: "
               "%d / %d contacts, overlaps sum to %.6g / %.6g RAD\n",
               cnt[0], cnt[1], tot[0] / RAD, tot[1] / RAD);
        CHECK_ABS("deep in the shutter-cone corner (cone overlap 0.22 RAD): sum of the "
                  "overlaps continuous across the end of the shutter (RAD)",
                  tot[1] / RAD, tot[0] / RAD, 1e-6);
        /* (b) centre 10 mm from the rim point crossing psi = 120 deg, the
         * normal line through the cone's lower end: cone overlap RAD - d on
         * both sides, shutter RAD - d sin psi */
        double dd = 0.010;
        for (int side = 0; side < 2; side++) {
            double ps = 2.0 * M_PI / 3.0 + (side ? 1e-7 : -1e-7);
            int n = tg_wall_hits(w, 0, mer(ROUT + dd * cos(ps), dd * sin(ps), phi), RAD, h, 8);
            cnt[side] = n;
            tot[side] = 0.0;
            for (int k = 0; k < n; k++)
                tot[side] += h[k].overlap;
        }
        printf("     deep in the shutter-cone corner, 10 mm from the rim at 120 -/+ 1e-7 rad: "
               "%d / %d contacts, overlaps sum to %.6g / %.6g RAD\n",
               cnt[0], cnt[1], tot[0] / RAD, tot[1] / RAD);
        CHECK_ABS("deep in the shutter-cone corner (shutter overlap 0.42 RAD): sum of the "
                  "overlaps continuous across the end of the cone (RAD)",
                  tot[1] / RAD, tot[0] / RAD, 1e-6);
        /* (c) centre 10 mm from the rim point at 150 deg: the shutter
         * (overlap RAD - d/2, +z) and the cone's end point (overlap RAD - d,
         * along rim point -> centre) */
        double ps = 150.0 * M_PI / 180.0;
        int n = tg_wall_hits(w, 0, mer(ROUT + dd * cos(ps), dd * sin(ps), phi), RAD, h, 8);
        int ks = find_key(h, n, 1), kv = find_key(h, n, 2);
        CHECK_ABS("deep in the shutter-cone corner, 10 mm from the rim at 150 deg: contacts", n,
                  2, 0);
        CHECK("deep in the shutter-cone corner, 10 mm from the rim at 150 deg: shutter face "
              "and rim vertex",
              ks >= 0 && kv >= 0);
        if (ks >= 0 && kv >= 0) {
            CHECK_ABS("deep in the corner at 150 deg: shutter overlap", h[ks].overlap,
                      RAD - dd * sin(ps), 1e-12);
            vcheck("deep in the corner at 150 deg: shutter", h[ks].normal, ez, 1e-12);
            CHECK_ABS("deep in the corner at 150 deg: rim vertex overlap", h[kv].overlap, RAD - dd,
                      1e-12);
            vcheck("deep in the corner at 150 deg: rim vertex", h[kv].normal,
                   v3_axpy(v3_scale(er, cos(ps)), sin(ps), ez), 1e-12);
        }
    }
    tg_sim_free(sim);
}

/* ---- helpers for the dynamic checks -------------------------------------- */

typedef struct rec {
    long steps;
    int max_contacts;    /* most wall contacts of the sphere in one step */
    int bad_feature;     /* a feature other than the allowed ones appeared */
    long seen[8];        /* steps in contact with each feature */
    long both;           /* steps with two contacts */
    double max_jump;     /* largest |F_k - F_{k-1}| of the total wall force, N */
    double jump_t;       /* when */
    double max_fn_err;   /* largest |F . n_expected - Hertz fn|, N */
    double max_geo_err;  /* largest error of a contact's normal (unit) or
                            overlap (m) against the hand-computed one */
    double max_coulomb;  /* largest |F_t| - mu F . n, N (<= 0 when Coulomb holds) */
    double max_cyl_first;/* cylinder force at its first step of contact, N */
    double handover_jump;/* |F_k - F_{k-1}| at the step the cone face hands
                            over to the rim vertex, N (-1: never) */
    int last_mask;       /* features touching at the previous step */
    double last[3];
} rec;

static int sphere_index(const tg_sim *sim, int body)
{
    return sim->b.sph_of[sim->b.first[body]];
}

/* Expected normal and overlap of feature `key` of the vessel for a centre c. */
static int expected(int key, tg_vec3 c, tg_vec3 *n, double *delta)
{
    double rho = sqrt(c.x * c.x + c.y * c.y);
    tg_vec3 er = v3(c.x / rho, c.y / rho, 0.0), ez = v3(0, 0, 1);
    switch (key) {
    case 1: /* shutter */
        *n = ez;
        *delta = RAD - c.z;
        return 1;
    case 2: { /* rim point -> centre */
        tg_vec3 a = v3_sub(c, v3_scale(er, ROUT));
        double d = v3_norm(a);
        *n = v3_scale(a, 1.0 / d);
        *delta = RAD - d;
        return 1;
    }
    case 3: /* cone: distance to its line through the rim */
        *n = v3_axpy(v3_scale(er, -S30), C30, ez);
        *delta = RAD - ((rho - ROUT) * -S30 + c.z * C30);
        return 1;
    case 5:
        *n = v3_scale(er, -1.0);
        *delta = RAD - (RV - rho);
        return 1;
    }
    return 0;
}

/* One step's bookkeeping for the sphere of body 0. `allowed` is a bit mask
 * of the features that may touch it. */
static void record(tg_sim *sim, rec *r, unsigned allowed)
{
    int s = sphere_index(sim, 0);
    const tg_spheres *S = &sim->s;
    tg_vec3 c = v3(S->kin[s].x, S->kin[s].y, S->kin[s].z);
    tg_vec3 v = v3(S->kin[s].vx, S->kin[s].vy, S->kin[s].vz); /* the velocity the force used */
    double m = S->mass[s];
    double F[3] = {0, 0, 0};
    int nc = 0;
    unsigned mask = 0;
    tg_wallhit hits[8];
    int nh = tg_wall_hits(&sim->walls[0], 0, c, RAD, hits, 8);
    for (int k = 0; k < TG_WALL_SLOTS && tg_sphere_wkey(S, s); k++) {
        int key = tg_sphere_wkey(S, s)[k];
        if (key < 0)
            continue;
        nc++;
        int f = key % 256;
        if (f < 8) {
            r->seen[f]++;
            mask |= 1u << f;
        }
        if (f >= 8 || !(allowed & (1u << f)))
            r->bad_feature = 1;
        const double *fw = tg_sphere_wf(S, s) + 3 * k;
        for (int d = 0; d < 3; d++)
            F[d] += fw[d];
        tg_vec3 n;
        double delta;
        if (expected(f, c, &n, &delta)) {
            int h = find_key(hits, nh, key);
            if (h < 0) {
                r->bad_feature = 1;
            } else {
                double e = fabs(hits[h].overlap - delta);
                e = fmax(e, v3_norm(v3_sub(hits[h].normal, n)));
                if (e > r->max_geo_err)
                    r->max_geo_err = e;
            }
            tg_vec3 fv = v3(fw[0], fw[1], fw[2]);
            double fn_lib = v3_dot(fv, n);
            double fn = hertz_fn(delta, -v3_dot(v, n), m);
            double e = fabs(fn_lib - fn);
            if (e > r->max_fn_err)
                r->max_fn_err = e;
            double ft = v3_norm(v3_axpy(fv, -fn_lib, n));
            if (ft - mat_p.mu * fn_lib > r->max_coulomb)
                r->max_coulomb = ft - mat_p.mu * fn_lib;
            if (f == 5 && r->seen[5] == 1)
                r->max_cyl_first = v3_norm(fv);
        }
    }
    if (nc > r->max_contacts)
        r->max_contacts = nc;
    if (nc == 2)
        r->both++;
    if (r->steps > 0) {
        double j = sqrt((F[0] - r->last[0]) * (F[0] - r->last[0]) +
                        (F[1] - r->last[1]) * (F[1] - r->last[1]) +
                        (F[2] - r->last[2]) * (F[2] - r->last[2]));
        if (j > r->max_jump) {
            r->max_jump = j;
            r->jump_t = tg_sim_time(sim);
        }
        if ((r->last_mask & (1u << 3)) && mask == (1u << 2))
            r->handover_jump = j;
    }
    r->last_mask = (int)mask;
    memcpy(r->last, F, sizeof F);
    r->steps++;
}

static void add_sphere(tg_sim *sim, tg_vec3 c, tg_vec3 v, tg_vec3 w)
{
    double q[4] = {1, 0, 0, 0}, x[3] = {c.x, c.y, c.z}, vv[3] = {v.x, v.y, v.z},
           ww[3] = {w.x, w.y, w.z};
    tg_sim_add_body(sim, 0, 0, x, q, vv, ww);
    tg_sim_record_wall_forces(sim);
}

/* Static Hertz overlap under a normal load f. */
static double static_overlap(double f)
{
    return pow(f / ((4.0 / 3.0) * Ystar * sqrt(RAD)), 2.0 / 3.0);
}

static void report(const char *what, const rec *r, double W, double jump_tol)
{
    char s[200];
    printf("     %s: %ld steps; steps on shutter %ld, rim %ld, cone %ld, seam %ld, "
           "cylinder %ld; two contacts %ld; largest jump %.4g W at t = %.4f s\n",
           what, r->steps, r->seen[1], r->seen[2], r->seen[3], r->seen[4], r->seen[5], r->both,
           r->max_jump / W, r->jump_t);
    snprintf(s, sizeof s, "%s: only the expected features touch", what);
    CHECK(s, !r->bad_feature);
    snprintf(s, sizeof s, "%s: each contact's normal and overlap as hand-computed", what);
    CHECK_ABS(s, r->max_geo_err, 0.0, 1e-12);
    snprintf(s, sizeof s, "%s: normal force = Hertz along the expected normal (W)", what);
    CHECK_ABS(s, r->max_fn_err / W, 0.0, 1e-9);
    snprintf(s, sizeof s, "%s: Coulomb |Ft| <= mu Fn (excess, W)", what);
    CHECK(s, r->max_coulomb / W <= 1e-9);
    snprintf(s, sizeof s, "%s: largest step-to-step change of the wall force (W)", what);
    CHECK_ABS(s, r->max_jump / W, 0.0, jump_tol);
}

/* ---- (2) a sphere rolling over the open rim ------------------------------- */

static void rim_roll(const char *what, tg_vec3 c0)
{
    int wi;
    tg_sim *sim = make_sim(&wi);
    sim->walls[wi].first_seg = 1;
    add_sphere(sim, c0, v3(0, 0, 0), v3(0, 0, 0));
    double W = sim->b.mass[0] * 9.81;
    rec r;
    memset(&r, 0, sizeof r);
    r.handover_jump = -1.0;
    tg_error err;
    int fell = 0;
    long touching = 0;
    int episodes = 0, was = 0;
    for (long k = 0; k < 20000 && !fell; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            printf("FAIL step: %s\n", err.msg);
            break;
        }
        record(sim, &r, (1u << 2) | (1u << 3));
        int now = sim->wall_contacts > 0;
        touching += now;
        episodes += now && !was;
        was = now;
        tg_body_state b;
        tg_sim_body_get(sim, 0, &b);
        if (b.pos[2] < -0.05)
            fell = 1;
    }
    char s[200];
    snprintf(s, sizeof s, "%s: never more than one wall contact", what);
    CHECK_ABS(s, r.max_contacts, 1, 0);
    snprintf(s, sizeof s, "%s: touched the rim edge", what);
    CHECK(s, r.seen[2] > 100);
    report(what, &r, W, 0.02);
    /* rolling over a smooth edge, it leaves the wall once and for all: no
     * chatter (contact lost and found again) */
    snprintf(s, sizeof s, "%s: one uninterrupted contact", what);
    CHECK_ABS(s, episodes, 1, 0);
    if (r.seen[3] > 0) {
        snprintf(s, sizeof s, "%s: handed over from the cone face to the rim vertex", what);
        CHECK(s, r.handover_jump >= 0.0);
        snprintf(s, sizeof s, "%s: force change at the hand-over step (W)", what);
        CHECK_ABS(s, r.handover_jump / W, 0.0, 0.02);
    }
    tg_body_state b;
    tg_sim_body_get(sim, 0, &b);
    double rho = sqrt(b.pos[0] * b.pos[0] + b.pos[1] * b.pos[1]);
    printf("     %s: left the wall after %ld steps in contact; at z = %.3f m rho = %.4f m "
           "after %.3f s\n",
           what, touching, b.pos[2], rho, tg_sim_time(sim));
    snprintf(s, sizeof s, "%s: rolled off the rim into the outlet (rho < r_out - RAD at z < "
                          "-0.05 m)",
             what);
    CHECK(s, fell && rho < ROUT - RAD);
    tg_sim_free(sim);
}

static void rim(void)
{
    printf("-- (2) a sphere on the open outlet rim\n");
    const double phi = 0.3;
    tg_vec3 er = v3(cos(phi), sin(phi), 0.0), ez = v3(0, 0, 1);
    tg_shape *sh;
    tg_error err;
    tg_shape_create("sphere", RAD, mat_p.density, &sh, &err);
    double W = sh->mass * 9.81;
    tg_shape_free(sh);
    /* on the cone, foot 5 mm up the slope from the rim, at the static overlap
     * of the normal load W cos 30, at rest */
    double h = RAD - static_overlap(W * C30), sft = 0.005;
    tg_vec3 c = v3_add(v3_scale(er, ROUT + sft * C30 - h * S30), v3_scale(ez, sft * S30 + h * C30));
    rim_roll("cone -> rim", c);
    /* on the rim edge itself: the centre at psi = 150 deg from the rim point
     * (inwards and up, the normal leaning 60 deg from the vertical, 30 deg
     * past the cone's normal), at the static overlap of gravity's normal
     * component W sin 30, at rest */
    double ps = 150.0 * M_PI / 180.0;
    h = RAD - static_overlap(W * S30);
    c = v3_add(v3_scale(er, ROUT + h * cos(ps)), v3_scale(ez, h * sin(ps)));
    rim_roll("on the rim at 150 deg", c);
}

/* ---- (3) rolling up the cone into the seam --------------------------------- */

static void seam(void)
{
    printf("-- (3) a sphere rolling up the cone into the cone-cylinder seam\n");
    int wi;
    tg_sim *sim = make_sim(&wi);
    sim->walls[wi].first_seg = 1; /* shutter open or closed: irrelevant here */
    tg_shape *sh;
    tg_error err;
    tg_shape_create("sphere", RAD, mat_p.density, &sh, &err);
    double W = sh->mass * 9.81;
    tg_shape_free(sh);
    const double phi = -1.1;
    tg_vec3 er = v3(cos(phi), sin(phi), 0.0), ez = v3(0, 0, 1);
    tg_vec3 et = v3_axpy(v3_scale(er, C30), S30, ez); /* up the slope */
    tg_vec3 eph = v3(-sin(phi), cos(phi), 0.0);       /* azimuthal */
    /* centre rides at height h over the cone; it touches the cylinder when
     * rho = RV - RAD, at slope coordinate s* */
    double h = RAD - static_overlap(W * C30);
    double sstar = (RV - RAD - ROUT + h * S30) / C30;
    double gap = 0.005, va = 0.02;
    /* rolling up the slope decelerates at (5/7) g sin 30 */
    double v0 = sqrt(va * va + 2.0 * (5.0 / 7.0) * 9.81 * S30 * gap);
    double s0 = sstar - gap;
    tg_vec3 c = v3_add(v3_scale(er, ROUT + s0 * C30 - h * S30), v3_scale(ez, s0 * S30 + h * C30));
    /* rolling without slip: the contact point, -h n from the centre, is at
     * rest: v0 t + omega x (-h n) = 0. With n = -S30 er + C30 ez and
     * t = C30 er + S30 ez, e_phi x n = S30 ez + C30 er = t, so
     * omega = (v0 / h) e_phi. */
    add_sphere(sim, c, v3_scale(et, v0), v3_scale(eph, v0 / h));
    rec r;
    memset(&r, 0, sizeof r);
    double vr_after = 0.0;
    int contact_ended = 0;
    for (long k = 0; k < 4000; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            printf("FAIL step: %s\n", err.msg);
            break;
        }
        record(sim, &r, (1u << 3) | (1u << 5));
        int s = sphere_index(sim, 0);
        int on_cyl = 0;
        for (int q = 0; q < TG_WALL_SLOTS && tg_sphere_wkey(&sim->s, s); q++)
            if (tg_sphere_wkey(&sim->s, s)[q] % 256 == 5)
                on_cyl = 1;
        if (r.seen[5] > 0 && !on_cyl && !contact_ended) {
            contact_ended = 1;
            tg_body_state b;
            tg_sim_body_get(sim, 0, &b);
            vr_after = b.vel[0] * er.x + b.vel[1] * er.y;
        }
    }
    char s[200];
    CHECK_ABS("seam: never more than two wall contacts", r.max_contacts, 2, 0);
    CHECK("seam: reached the cylinder (steps on both faces)", r.both > 20);
    CHECK("seam: the cone contact never lost", r.seen[3] == r.steps);
    printf("     seam: cylinder force at its first step of contact %.3g W\n",
           r.max_cyl_first / W);
    /* starting from zero: the first step's overlap is at most v_n dt =
     * 0.9 um, whose Hertz force plus damping and friction is below 0.01 W */
    CHECK_ABS("seam: cylinder force at its first step of contact (W)", r.max_cyl_first / W, 0.0,
              0.02);
    report("seam", &r, W, 0.1);
    snprintf(s, sizeof s, "seam: bounced back off the cylinder (radial velocity after, m/s)");
    CHECK(s, contact_ended && vr_after < -0.5 * va * C30);
    printf("     seam: radial velocity before %.4g m/s, after %.4g m/s\n", va * C30, vr_after);
    tg_sim_free(sim);
}

/* ---- (4) the shutter --------------------------------------------------------- */

static void shutter_case(const char *what, double rho0, int expect_rim)
{
    int wi;
    tg_sim *sim = make_sim(&wi);
    const double phi = 2.0;
    add_sphere(sim, mer(rho0, RAD, phi), v3(0, 0, 0), v3(0, 0, 0));
    double W = sim->b.mass[0] * 9.81;
    rec r;
    memset(&r, 0, sizeof r);
    tg_error err;
    /* settle on the closed shutter: 1.5 s (the paper's e = 0.97 damps slowly) */
    for (long k = 0; k < 30000; k++) {
        tg_sim_step(sim, 1, &err);
        record(sim, &r, 1u << 1);
    }
    char s[200];
    snprintf(s, sizeof s, "%s: never more than one contact on the shutter", what);
    CHECK_ABS(s, r.max_contacts, 1, 0);
    snprintf(s, sizeof s, "%s: only the shutter face touches", what);
    CHECK(s, !r.bad_feature && r.seen[1] > 0);
    snprintf(s, sizeof s, "%s: normal force on the shutter = Hertz (W)", what);
    CHECK_ABS(s, r.max_fn_err / W, 0.0, 1e-9);
    tg_body_state b;
    tg_sim_body_get(sim, 0, &b);
    double wf[3];
    tg_sim_wall_forces(sim, wf);
    snprintf(s, sizeof s, "%s: at rest, shutter pushes up with the weight (N)", what);
    CHECK_REL(s, b.force[2], W, 0.01);
    snprintf(s, sizeof s, "%s: the wall feels the weight (tg_sim_wall_forces, N)", what);
    CHECK_REL(s, -wf[2], W, 0.01);
    snprintf(s, sizeof s, "%s: no horizontal force at rest (W)", what);
    CHECK_ABS(s, hypot(b.force[0], b.force[1]) / W, 0.0, 1e-9);

    /* open */
    sim->walls[wi].first_seg = 1;
    /* The first half-kick after opening still uses the force of the last
     * evaluation (shutter closed): v_1/2 = v0 + dt/2 (F0/m - g); from then on
     * velocity Verlet under gravity alone is exact: after n steps
     * z = z0 + n dt v_1/2 - g dt^2 n (n - 1) / 2. */
    double z0 = b.pos[2];
    double vh = b.vel[2] + 0.5 * DT * (b.force[2] / sim->b.mass[0] - 9.81);
    memset(&r, 0, sizeof r);
    long n = 0;
    for (; n < 10000; n++) {
        tg_sim_step(sim, 1, &err);
        record(sim, &r, 1u << 2);
        tg_sim_body_get(sim, 0, &b);
        if (b.pos[2] < -0.1)
            break;
    }
    double rho = hypot(b.pos[0], b.pos[1]);
    printf("     %s: after opening, fell to z = %.3f m at rho = %.4f m in %.3f s; %ld steps on "
           "the rim\n",
           what, b.pos[2], rho, (n + 1) * DT, r.seen[2]);
    snprintf(s, sizeof s, "%s: fell through the outlet", what);
    CHECK(s, b.pos[2] < -0.1 && rho < ROUT - RAD);
    if (!expect_rim) {
        snprintf(s, sizeof s, "%s: no wall contact while falling", what);
        CHECK_ABS(s, r.max_contacts, 0, 0);
        double ns = (double)(n + 1);
        snprintf(s, sizeof s, "%s: free fall z(t) (m)", what);
        CHECK_ABS(s, b.pos[2], z0 + ns * DT * vh - 0.5 * 9.81 * DT * DT * ns * (ns - 1.0), 1e-12);
    } else {
        snprintf(s, sizeof s, "%s: at most one contact, the rim edge", what);
        CHECK(s, r.max_contacts == 1 && r.seen[2] > 0);
        /* An impact on the edge, not a smooth roll: the force rises from zero
         * at the Hertz rate, dF/dt = 2 Y* sqrt(R delta) d(delta)/dt, at most
         * 2 Y* sqrt(R delta_max) v_n per unit time, where v_n is the approach
         * speed along the rim normal (fall height RAD - delta0 - sqrt(RAD^2 -
         * (r_out - rho0)^2)) and delta_max the Hertz impact overlap. That is
         * the bound on the step-to-step change (W); a second contact or a lost
         * one would add or remove the whole force, several W. */
        double m = sim->b.mass[0], d0 = static_overlap(W), off = ROUT - rho0;
        double zt = sqrt(RAD * RAD - off * off);
        double vfall = sqrt(2.0 * 9.81 * (RAD - d0 - zt)), vn = vfall * zt / RAD;
        double dmax = pow(15.0 * m * vn * vn / (16.0 * Ystar * sqrt(RAD)), 0.4);
        double bound = 2.0 * Ystar * sqrt(RAD * dmax) * vn * DT / W;
        printf("     %s: rim impact at %.4g m/s, Hertz bound on the force rate %.4g W per step\n",
               what, vn, bound);
        snprintf(s, sizeof s, "%s: after opening", what);
        report(s, &r, W, bound);
    }
    tg_sim_free(sim);
}

static void shutter(void)
{
    printf("-- (4) the shutter\n");
    /* centre 20 mm inside the rim: entirely over the hole */
    shutter_case("20 mm inside the rim", ROUT - 0.020, 0);
    /* centre 10 mm inside: its footprint overlaps the rim circle; when the
     * shutter opens it drops 3.9 mm onto the rim edge (the centre at 132 deg
     * from the rim point, in the vertex region) and is deflected inwards */
    shutter_case("10 mm inside the rim", ROUT - 0.010, 1);
}

/* (5) */
static double urand(uint64_t *st)
{
    *st = *st * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*st >> 11) * 0x1.0p-53;
}

static void near_bound(void)
{
    int wi;
    tg_sim *sim = make_sim(&wi);
    if (!sim)
        return;
    tg_wall *w = &sim->walls[wi];
    const double pr[4] = {0.0, ROUT, RV, RV}, pz[4] = {0.0, 0.0, ZC, ZTOP};
    uint64_t st = 12345;
    long missed = 0, far = 0, far_skipped = 0, hits = 0, edge = 0;
    for (int open = 0; open <= 1; open++) {
        w->first_seg = open;
        for (int n = 0; n < 200000; n++) {
            double rad = 0.001 + 0.099 * urand(&st), rho, z;
            if (n % 4 == 0) { /* at the contact distance from a face, along its normal */
                int k = open + (int)(urand(&st) * (3 - open));
                double t = urand(&st), br = pr[k + 1] - pr[k], bz = pz[k + 1] - pz[k];
                double len = sqrt(br * br + bz * bz), side = urand(&st) < 0.5 ? -1.0 : 1.0;
                double qr = pr[k] + t * br, qz = pz[k] + t * bz;
                double d = rad + 1e-9 * (2 * urand(&st) - 1);
                rho = fabs(qr - side * d * bz / len);
                z = qz + side * d * br / len;
                edge++;
            } else {
                rho = 1.2 * RV * urand(&st);
                z = -0.3 + (ZTOP + 0.6) * urand(&st);
            }
            double phi = 2 * M_PI * urand(&st);
            tg_vec3 c = v3(rho * cos(phi), rho * sin(phi), z);
            tg_wallhit h[TG_WALL_SLOTS];
            int hit = tg_wall_hits(w, wi, c, rad, h, TG_WALL_SLOTS) > 0;
            int may = tg_wall_may_touch(w, c, rad);
            hits += hit;
            missed += hit && !may;
            if (n % 4 && !hit) {
                far++;
                far_skipped += !may;
            }
        }
    }
    w->first_seg = 0;
    printf("     %ld hits (%ld centres at the contact distance), %ld of %ld far centres passed over\n",
           hits, edge, far_skipped, far);
    CHECK_ABS("(5) contacts the near-wall bound passes over", (double)missed, 0.0, 0.0);
    CHECK("(5) the bound passes over most centres without contact (> 50%)", far_skipped > far / 2);
    tg_sim_free(sim);
}

/* (6) The wall test of docs/model.md §6 for a profile, every feature
 * evaluated: faces first, then vertices, in index order. */
static int doc_hits(const tg_wall *w, int wi, tg_vec3 c, double R, tg_wallhit *out)
{
    const double *pr = w->r, *pz = w->z;
    const int last = w->npts - 1, f0 = w->first_seg;
    const double rho = sqrt(c.x * c.x + c.y * c.y), z = c.z;
    const tg_vec3 er = rho > 1e-300 ? v3(c.x / rho, c.y / rho, 0.0) : v3(1.0, 0.0, 0.0);
    double t[128];
    int n = 0;
    for (int k = f0; k < last; k++) {
        const double Dr = pr[k + 1] - pr[k], Dz = pz[k + 1] - pz[k];
        t[k] = ((rho - pr[k]) * Dr + (z - pz[k]) * Dz) / (Dr * Dr + Dz * Dz);
        if (!(t[k] > 0.0 && t[k] < 1.0))
            continue;
        const double ar = rho - (pr[k] + t[k] * Dr), az = z - (pz[k] + t[k] * Dz);
        const double d = sqrt(ar * ar + az * az), len = sqrt(Dr * Dr + Dz * Dz);
        if (d >= R)
            continue;
        const double dr = d > 1e-300 ? ar / d : -Dz / len, dz = d > 1e-300 ? az / d : Dr / len;
        out[n++] = (tg_wallhit){wi * 256 + 2 * k + 1, R - d, v3(er.x * dr, er.y * dr, dz)};
    }
    for (int v = f0; v <= last; v++) {
        const int beyond_a = v == f0 || t[v - 1] >= 1.0, beyond_b = v == last || t[v] <= 0.0;
        int concave = 0;
        if (v > f0 && v < last) {
            const double Ar = pr[v] - pr[v - 1], Az = pz[v] - pz[v - 1];
            const double Br = pr[v + 1] - pr[v], Bz = pz[v + 1] - pz[v];
            const double la = sqrt(Ar * Ar + Az * Az), lb = sqrt(Br * Br + Bz * Bz);
            const double turn = Ar * Bz - Az * Br;
            const double side = (rho - pr[v]) * (-Az / la - Bz / lb) + (z - pz[v]) * (Ar / la + Br / lb);
            concave = turn * side > 0.0;
        }
        if (concave ? !(beyond_a || beyond_b) : !(beyond_a && beyond_b))
            continue;
        const double ar = rho - pr[v], az = z - pz[v], d = sqrt(ar * ar + az * az);
        if (d >= R)
            continue;
        const double dr = d > 1e-300 ? ar / d : 0.0, dz = d > 1e-300 ? az / d : 1.0;
        out[n++] = (tg_wallhit){wi * 256 + 2 * v, R - d, v3(er.x * dr, er.y * dr, dz)};
    }
    return n;
}

static void every_feature(void)
{
    printf("-- (6) tg_wall_hits against every feature's test (docs/model.md)\n");
    tg_sim_params p = tg_sim_params_default();
    tg_sim *sim;
    tg_error err;
    if (tg_sim_create(&p, &sim, &err) != TG_OK) {
        printf("FAIL sim_create: %s\n", err.msg);
        return;
    }
    int m = tg_sim_add_material(sim, &mat_p);
    const double vr[4] = {0.0, ROUT, RV, RV}, vz[4] = {0.0, 0.0, ZC, ZTOP};
    /* convex and concave edges, segments of 7 to 31 cm */
    const double zr[9] = {0.0, 0.30, 0.35, 0.50, 0.52, 0.45, 0.60, 0.60, 0.75};
    const double zz[9] = {0.0, 0.00, 0.05, 0.02, 0.30, 0.33, 0.60, 0.90, 0.95};
    const int walls[2] = {tg_sim_add_profile(sim, 4, vr, vz, m), tg_sim_add_profile(sim, 9, zr, zz, m)};
    if (walls[0] < 0 || walls[1] < 0) {
        CHECK("(6) profiles added", 0);
        tg_sim_free(sim);
        return;
    }
    uint64_t st = 2468;
    long centres = 0, hits = 0, differ = 0;
    double dov = 0.0, dn = 0.0;
    for (int q = 0; q < 3; q++) { /* vessel closed, vessel open, zig-zag */
        tg_wall *w = &sim->walls[walls[q / 2]];
        w->first_seg = q == 1;
        const double *pr = w->r, *pz = w->z;
        const int f0 = w->first_seg, nseg = w->npts - 1 - f0;
        for (int n = 0; n < 200000; n++) {
            const double R = 0.001 + 0.099 * urand(&st);
            double rho, z;
            if (n % 3 == 0) { /* at the contact distance from a face, along its normal */
                const int k = f0 + (int)(urand(&st) * nseg);
                const double t = urand(&st), br = pr[k + 1] - pr[k], bz = pz[k + 1] - pz[k];
                const double len = sqrt(br * br + bz * bz), side = urand(&st) < 0.5 ? -1.0 : 1.0;
                const double d = R + 1e-9 * (2 * urand(&st) - 1);
                rho = fabs(pr[k] + t * br - side * d * bz / len);
                z = pz[k] + t * bz + side * d * br / len;
            } else if (n % 3 == 1) { /* at the contact distance from a vertex */
                const int v = f0 + (int)(urand(&st) * (nseg + 1));
                const double a = 2 * M_PI * urand(&st), d = R + 1e-9 * (2 * urand(&st) - 1);
                rho = fabs(pr[v] + d * cos(a));
                z = pz[v] + d * sin(a);
            } else {
                rho = 1.2 * pr[w->npts - 1] * urand(&st);
                z = -0.3 + (pz[w->npts - 1] + 0.6) * urand(&st);
            }
            const double phi = 2 * M_PI * urand(&st);
            const tg_vec3 c = v3(rho * cos(phi), rho * sin(phi), z);
            tg_wallhit a[32], b[32];
            const int wi = walls[q / 2];
            const int na = tg_wall_hits(w, wi, c, R, a, 32), nb = doc_hits(w, wi, c, R, b);
            centres++;
            hits += nb;
            int same = na == nb;
            for (int k = 0; same && k < na; k++) {
                same = a[k].key == b[k].key;
                dov = fmax(dov, fabs(a[k].overlap - b[k].overlap) / R);
                dn = fmax(dn, v3_norm(v3_sub(a[k].normal, b[k].normal)));
            }
            differ += !same;
        }
        w->first_seg = 0;
    }
    printf("     %ld centres, %ld contacts\n", centres, hits);
    CHECK_ABS("(6) centres whose features differ from every feature's test", (double)differ, 0.0, 0.0);
    CHECK_ABS("(6) largest overlap difference / R", dov, 0.0, 1e-12);
    CHECK_ABS("(6) largest normal difference", dn, 0.0, 1e-12);
    CHECK("(6) the centres found contacts (> 100,000)", hits > 100000);
    tg_sim_free(sim);
}

int main(void)
{
    constants();
    geometry();
    rim();
    seam();
    shutter();
    near_bound();
    every_feature();
    return check_done();
}
