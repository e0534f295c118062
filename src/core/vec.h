/* vec.h: 3-vectors, quaternions and 3x3 rotations, all inline.
 *
 * Quaternions are (w, x, y, z) with w the scalar part, and rotate body-frame
 * vectors into the world frame: r_world = R(q) r_body.
 */
#ifndef TG_VEC_H
#define TG_VEC_H

#include <math.h>

typedef struct { double x, y, z; } tg_vec3;
typedef struct { double w, x, y, z; } tg_quat;

static inline tg_vec3 v3(double x, double y, double z) { tg_vec3 r = {x, y, z}; return r; }
static inline tg_vec3 v3_add(tg_vec3 a, tg_vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline tg_vec3 v3_sub(tg_vec3 a, tg_vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline tg_vec3 v3_scale(tg_vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline tg_vec3 v3_axpy(tg_vec3 y, double a, tg_vec3 x) { return v3(y.x + a * x.x, y.y + a * x.y, y.z + a * x.z); }
static inline double v3_dot(tg_vec3 a, tg_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline tg_vec3 v3_cross(tg_vec3 a, tg_vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* 1 if the three principal moments I are equal (a spherical top) */
/* & rather than &&: no branch, so that a loop of these has none */
static inline int v3_equal3(tg_vec3 I) { return (I.x == I.y) & (I.y == I.z); }
static inline double v3_norm(tg_vec3 a) { return sqrt(v3_dot(a, a)); }

static inline tg_quat quat_mul(tg_quat a, tg_quat b)
{
    tg_quat r = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                 a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                 a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                 a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
    return r;
}

static inline tg_quat quat_normalize(tg_quat q)
{
    double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    tg_quat r = {q.w / n, q.x / n, q.y / n, q.z / n};
    return r;
}

/* Brings a quaternion that is a unit one to within rounding back onto the
 * unit sphere: one Newton step for 1/|q| from 1, q (3 - |q|^2) / 2, exact to
 * O(e^2) for |q|^2 = 1 + e and free of the square root and divide that make
 * quat_normalize slow; far from unit length it falls back to that. */
static inline tg_quat quat_renorm(tg_quat q)
{
    double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    if (fabs(n2 - 1.0) > 1e-6)
        return quat_normalize(q);
    double s = 1.5 - 0.5 * n2;
    tg_quat r = {q.w * s, q.x * s, q.y * s, q.z * s};
    return r;
}

/* A 3x3 matrix by rows, passed by value: nine scalars, which the vectoriser
 * keeps in registers inside a loop of lanes, where it gave up on a local
 * array of nine (the bodies' first pass, advance.h). */
typedef struct tg_mat3 {
    double xx, xy, xz, yx, yy, yz, zx, zy, zz;
} tg_mat3;

/* Rotation matrix of a unit quaternion. */
static inline tg_mat3 quat_mat3(tg_quat q)
{
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    return (tg_mat3){1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                     2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

static inline tg_vec3 mat3_mul(tg_mat3 m, tg_vec3 v)
{
    return v3(m.xx * v.x + m.xy * v.y + m.xz * v.z,
              m.yx * v.x + m.yy * v.y + m.yz * v.z,
              m.zx * v.x + m.zy * v.y + m.zz * v.z);
}

/* m^T v */
static inline tg_vec3 mat3_tmul(tg_mat3 m, tg_vec3 v)
{
    return v3(m.xx * v.x + m.yx * v.y + m.zx * v.z,
              m.xy * v.x + m.yy * v.y + m.zy * v.z,
              m.xz * v.x + m.yz * v.y + m.zz * v.z);
}

static inline tg_vec3 quat_rotate(tg_quat q, tg_vec3 v) { return mat3_mul(quat_mat3(q), v); }

/* sin and cos of x. The rotation angles of one step are tiny (|x| ~ 1e-4),
 * where a short Taylor series is exact to the last bit or so and several
 * times cheaper than libm; it also makes the integrator's result independent
 * of the libm in use. For |x| <= 1/32 the first omitted terms are below
 * x * 2.5e-18 (sin) and 2.4e-22 (cos), far under half an ulp. */
#define TG_SINCOS_SMALL 0.03125 /* |x| up to this: the series */
/* cos(x) from x2 = x^2 by its series (both functions below use it) */
static inline double tg_cos_series(double x2)
{
    return 1.0 - x2 * (1.0 / 2.0) * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0) * (1.0 - x2 * (1.0 / 56.0))));
}
static inline void tg_sincos_small(double x, double *s, double *c)
{
    double x2 = x * x;
    *s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0))));
    *c = tg_cos_series(x2);
}
static inline void tg_sincos(double x, double *s, double *c)
{
    if (fabs(x) <= TG_SINCOS_SMALL) {
        tg_sincos_small(x, s, c);
    } else {
        *s = sin(x);
        *c = cos(x);
    }
}

/* cos(x) and sin(x)/x from x2 = x^2, the same way (no square root for small x). */
#define TG_SINC2_SMALL (TG_SINCOS_SMALL * TG_SINCOS_SMALL) /* x2 up to this: the series */
static inline void tg_cos_sinc2_small(double x2, double *c, double *sinc)
{
    *sinc = 1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0) * (1.0 - x2 * (1.0 / 72.0))));
    *c = tg_cos_series(x2);
}
static inline void tg_cos_sinc2(double x2, double *c, double *sinc)
{
    if (x2 <= TG_SINC2_SMALL) {
        tg_cos_sinc2_small(x2, c, sinc);
    } else {
        double x = sqrt(x2);
        *sinc = sin(x) / x;
        *c = cos(x);
    }
}

#endif
