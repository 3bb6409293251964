/* The double-precision reference renderer: piecewise-exact splitting and Gauss substeps. */

/*
 * How the integral is solved (docs/reference.md has the measured figures).
 *
 * Data: the volume's stored samples (vl_raw_volume_value) are mapped to data units by
 * the scene's [volume] slope and intercept before classification; the map is linear, so
 * it commutes with trilinear interpolation.
 *
 * Units: the ray parameter t is physical; inside a piece we integrate over s, the
 * distance in voxels (t / vox_len), so the extinction rho = vl_tf_extinction(opacity,
 * unit_vox) is per s and the optical depth is the plain integral of rho ds.
 *
 * 1. Pieces. The ray is clipped to the box and cut at every crossing of a voxel-centre
 *    plane (trilinear) or cell face (nearest). Between two crossings the eight voxels
 *    around the ray do not change, and each axis' interpolation weight is linear in s
 *    (constant where the ray is in the clamped outer half-voxel shell), so the
 *    trilinear value is a cubic polynomial v(s), whose coefficients we expand exactly.
 *    Nearest: v is constant on a piece and the piece is integrated in closed form.
 * 2. Empty space. v on a piece is a convex combination of the eight voxels, so when the
 *    transfer function's opacity is 0 over [min, max] of those voxels (checked at the
 *    ends and at every transfer-function point inside) the piece contributes nothing
 *    and absorbs nothing: skipping it is exact.
 * 3. Sub-intervals. Each piece is cut again at the critical points of v (so v is
 *    monotone on every sub-interval) and at every s where v crosses a transfer-function
 *    point value (bisection to the last bit on the monotone stretch). On a sub-interval
 *    colour and opacity are one linear function of v, so rho(s) = -ln(1 - a(v(s))) is
 *    analytic: steps and kinks of the transfer function never fall inside a substep.
 * 4. Substeps. A sub-interval is split into substeps no longer than substep_vox, no
 *    longer than 1/rho_max, and no longer than half the distance to the nearest
 *    logarithmic singularity of rho (where the opacity would reach 1, estimated as
 *    (1 - a)/|da/ds| at the end where the opacity is highest); the last rule grades the
 *    substeps geometrically where the opacity climbs towards 1. On a substep of length
 *    h with the 4 Gauss-Legendre nodes x_i (weights w_i):
 *        tau   = h sum w_i rho_i                         (exact for rho of degree <= 7)
 *        tau_i = h sum_j A_ij rho_j                      (collocation: depth to node i)
 *        B    += T [ cbar (1 - e^-tau) + h sum w_i (c_i - cbar) rho_i e^-tau_i ]
 *        T    *= e^-tau
 *    with cbar = sum w_i c_i. The first term integrates c rho e^-tau exactly when the
 *    colour is constant, whatever rho does (a homogeneous region is exact for any
 *    opacity); the second is the small correction for varying colour. Regions where
 *    colour and opacity are constant (one voxel value, or a flat stretch of the
 *    transfer function) are integrated in closed form.
 * 5. Opacity 1. rho = +inf: the ray stops at the first point where the opacity reaches
 *    1 (the start of a sub-interval whose opacity is 1 there, or the end of one whose
 *    opacity climbs to 1, where rho has an integrable logarithmic singularity that the
 *    graded substeps resolve to within 1e-13 voxels); the colour there is added with
 *    the transmittance left and nothing behind it counts.
 * 6. A ray whose transmittance falls below 1e-20 stops: what it could still add is
 *    below 1e-20 times the largest colour or background. No other early termination.
 * 7. Effects ([effects], docs/scene-format.md). The emitted colour at a Gauss node
 *    becomes c' + albedo p(cos theta) E T_L: c' the Blinn-Phong colour with n the
 *    outward normal -grad f / |grad f| of the trilinear field f (central differences of
 *    f one voxel spacing either side, in physical units), and T_L the transmittance from
 *    the node to the box along the light, integrated by this same ray code through the
 *    same extinction. With gradient opacity rho is scaled by the gradient factor at the
 *    node. Neither is polynomial in s, so with effects every stretch, constant ones too,
 *    goes through the Gauss substeps: the error then falls with the substep (measured,
 *    docs/reference.md) instead of being exact on homogeneous regions.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "reference.h"
#include "vl_pool.h"
#include "tf.h"
#include "volume.h"
#include "vl_error.h"

#define GAUSS_N 4
#define T_NEGLIGIBLE 1e-20
#define SINGULAR_TAIL_VOX 1e-13 /* the part of a ray next to an opacity-1 point left out */
#define MAX_DEPTH 64
#define MAX_CUTS (3 * VL_TF_MAX_POINTS + 8)
/* Gradient opacity reaches 1 at this gradient, in 16-bit map units (65535 = the volume's
 * range) per smallest voxel spacing: the definition of docs/scene-format.md. */
#define GRADIENT_FULL_Q16 8192.0
#define PI 3.14159265358979323846

struct vl_reference {
    const vl_raw_volume *vol;
    vl_scene_transfer tf;
    vl_interpolation interpolation;
    double background[3];
    double slope, intercept; /* data units = slope * stored + intercept */
    vl_camera cam;
    double substep_vox;
    uint32_t threads;
    int n_breaks;
    double breaks[VL_TF_MAX_POINTS]; /* distinct transfer-function point values */
    double gx[GAUSS_N], gw[GAUSS_N]; /* Gauss-Legendre on [0, 1] */
    double ga[GAUSS_N][GAUSS_N];     /* integral over [0, x_i] of Lagrange basis j */
    vl_scene_effects fx;
    int shading, scattering, gop;
    double light[3];     /* the light's direction of travel, volume frame, unit */
    double gop_per_data; /* gradient factor per data unit per physical unit */
};

/* What a ray integrates: the picture, or only the extinction on the way from the light. */
typedef enum { RAY_VIEW, RAY_LIGHT } ray_mode;

/* Colour and opacity as one linear function of the value. */
typedef struct {
    double v0;
    double a0, da;
    double c0[3], dc[3];
} tf_segment;

typedef struct {
    const vl_reference *r;
    double T, B[3];
    int stopped;
    vl_reference_stats *st;
    ray_mode mode;
    int varying;                  /* effects on this ray: no closed-form stretches */
    double origin[3], dir[3], t0; /* the ray, and where the current piece starts */
    double half[3];               /* Blinn-Phong half vector (0 if undefined) */
    double scatter[3];            /* albedo p(cos theta) E for this ray */
} ray_state;

/* A piece: v(s) = p[0] + p[1] s + p[2] s^2 + p[3] s^3 for s in [0, len] voxels. */
typedef struct {
    double p[4];
    double len;
} cubic;

void vl_reference_opts_defaults(vl_reference_opts *o)
{
    o->substep_vox = VL_REFERENCE_SUBSTEP_VOX;
    o->threads = 0;
    o->progress = NULL;
    o->progress_ctx = NULL;
}

static double clamp01(double x)
{
    return x < 0 ? 0 : x > 1 ? 1 : x;
}

/* ---- transfer function ---------------------------------------------------------- */

/* The segment vl_tf_eval uses at value v (same choice at steps: taken from above). */
static void tf_lookup(const vl_scene_transfer *tf, double v, tf_segment *seg)
{
    int n = tf->n_points;
    const vl_tf_point *p = tf->points;
    memset(seg, 0, sizeof *seg);
    if (n == 0)
        return;
    const vl_tf_point *a, *b;
    if (v <= p[0].value) {
        a = b = &p[0];
    } else if (v >= p[n - 1].value) {
        a = b = &p[n - 1];
    } else {
        int lo = 0, hi = n - 1; /* p[lo].value <= v < p[hi].value */
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (p[mid].value <= v)
                lo = mid;
            else
                hi = mid;
        }
        a = &p[lo];
        b = &p[hi];
    }
    seg->v0 = a->value;
    seg->a0 = a->opacity;
    seg->c0[0] = a->r;
    seg->c0[1] = a->g;
    seg->c0[2] = a->b;
    if (b->value > a->value) {
        double k = 1.0 / (b->value - a->value);
        seg->da = (b->opacity - a->opacity) * k;
        seg->dc[0] = (b->r - a->r) * k;
        seg->dc[1] = (b->g - a->g) * k;
        seg->dc[2] = (b->b - a->b) * k;
    }
}

static double seg_opacity(const tf_segment *seg, double v)
{
    return clamp01(seg->a0 + (v - seg->v0) * seg->da);
}

static void seg_colour(const tf_segment *seg, double v, double c[3])
{
    for (int k = 0; k < 3; k++)
        c[k] = clamp01(seg->c0[k] + (v - seg->v0) * seg->dc[k]);
}

/* Largest opacity over values [lo, hi]: piecewise linear, so at the ends or a point. */
static double tf_max_opacity(const vl_scene_transfer *tf, double lo, double hi)
{
    tf_segment seg;
    tf_lookup(tf, lo, &seg);
    double m = seg_opacity(&seg, lo);
    tf_lookup(tf, hi, &seg);
    double mh = seg_opacity(&seg, hi);
    if (mh > m)
        m = mh;
    for (int i = 0; i < tf->n_points; i++) {
        const vl_tf_point *p = &tf->points[i];
        if (p->value >= lo && p->value <= hi && p->opacity > m)
            m = p->opacity;
    }
    return m;
}

/* ---- the cubic along a piece ---------------------------------------------------- */

static double cubic_at(const cubic *c, double s)
{
    return c->p[0] + s * (c->p[1] + s * (c->p[2] + s * c->p[3]));
}

static double cubic_slope(const cubic *c, double s)
{
    return c->p[1] + s * (2.0 * c->p[2] + s * 3.0 * c->p[3]);
}

/* Roots of the derivative strictly inside (0, len), ascending; returns their number. */
static int cubic_critical(const cubic *c, double out[2])
{
    double qa = 3.0 * c->p[3], qb = 2.0 * c->p[2], qc = c->p[1];
    double r[2];
    int n = 0;
    if (qa == 0) {
        if (qb != 0)
            r[n++] = -qc / qb;
    } else {
        double disc = qb * qb - 4.0 * qa * qc;
        if (disc >= 0) {
            double q = -0.5 * (qb + (qb >= 0 ? sqrt(disc) : -sqrt(disc)));
            r[n++] = q / qa;
            if (q != 0)
                r[n++] = qc / q;
        }
    }
    int m = 0;
    for (int i = 0; i < n; i++)
        if (r[i] > 0 && r[i] < c->len)
            out[m++] = r[i];
    if (m == 2 && out[0] > out[1]) {
        double t = out[0];
        out[0] = out[1];
        out[1] = t;
    }
    return m;
}

/* The s in [a, b] where the monotone v crosses value, to the last bit. */
static double cubic_solve(const cubic *c, double a, double b, double value)
{
    int neg_a = cubic_at(c, a) - value < 0;
    for (int i = 0; i < 200; i++) {
        double m = 0.5 * (a + b);
        if (!(m > a && m < b))
            break;
        if ((cubic_at(c, m) - value < 0) == neg_a)
            a = m;
        else
            b = m;
    }
    return 0.5 * (a + b);
}

/* ---- effects ---------------------------------------------------------------------- */

static void ray_internal(const vl_reference *r, ray_mode mode, const double origin[3],
                         const double dir[3], double t_min, double rgb[3], double *transmittance,
                         vl_reference_stats *stats);

double vl_reference_field(const vl_reference *r, const double x[3])
{
    const vl_raw_volume *vol = r->vol;
    uint32_t i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        uint32_t n = vol->dims[a];
        double u = x[a] / vol->spacing[a] - 0.5;
        if (n == 1 || u <= 0) {
            i0[a] = i1[a] = 0;
            f[a] = 0;
        } else if (u >= (double)(n - 1)) {
            i0[a] = i1[a] = n - 1;
            f[a] = 0;
        } else {
            double fl = floor(u);
            i0[a] = fl > (double)(n - 2) ? n - 2 : (uint32_t)fl;
            i1[a] = i0[a] + 1;
            f[a] = u - (double)i0[a];
        }
    }
    size_t nx = vol->dims[0], nxy = nx * vol->dims[1];
    double v = 0;
    for (int k = 0; k < 8; k++) {
        size_t xi = k & 1 ? i1[0] : i0[0], yi = k & 2 ? i1[1] : i0[1], zi = k & 4 ? i1[2] : i0[2];
        double w = (k & 1 ? f[0] : 1 - f[0]) * (k & 2 ? f[1] : 1 - f[1]) *
                   (k & 4 ? f[2] : 1 - f[2]);
        if (w != 0)
            v += w * vl_raw_volume_value(vol, xi + nx * yi + nxy * zi);
    }
    return r->intercept + r->slope * v;
}

void vl_reference_gradient(const vl_reference *r, const double x[3], double g[3])
{
    for (int a = 0; a < 3; a++) {
        double h = r->vol->spacing[a], lo[3] = {x[0], x[1], x[2]}, hi[3] = {x[0], x[1], x[2]};
        lo[a] -= h;
        hi[a] += h;
        g[a] = (vl_reference_field(r, hi) - vl_reference_field(r, lo)) / (2 * h);
    }
}

double vl_reference_light(const vl_reference *r, const double x[3])
{
    double rgb[3], t = 1;
    const double *l = r->light;
    double back[3] = {-l[0], -l[1], -l[2]};
    ray_internal(r, RAY_LIGHT, x, back, 0, rgb, &t, NULL);
    return t;
}

double vl_reference_phase(double g, double cos_theta)
{
    double d = 1 + g * g - 2 * g * cos_theta;
    return (1 - g * g) / (4 * PI * d * sqrt(d));
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The position at voxel distance s into the current piece. */
static void node_position(const ray_state *rs, double s, double x[3])
{
    double t = rs->t0 + s * rs->r->cam.vox_len;
    for (int a = 0; a < 3; a++)
        x[a] = rs->origin[a] + rs->dir[a] * t;
}

/* The gradient factor of rho at x (1 without gradient opacity). */
static double gradient_factor(const vl_reference *r, const double g[3])
{
    double m = sqrt(dot3(g, g)) * r->gop_per_data;
    return m < 1 ? m : 1;
}

/* The colour a node emits per unit extinction, c' + albedo p E T_L; *rho scaled by the
 * gradient factor. */
static void node_effects(const ray_state *rs, double s, const double c[3], double out[3],
                         double *rho)
{
    const vl_reference *r = rs->r;
    double x[3], g[3] = {0, 0, 0};
    node_position(rs, s, x);
    if (r->shading || r->gop)
        vl_reference_gradient(r, x, g);
    if (r->gop)
        *rho *= gradient_factor(r, g);
    for (int k = 0; k < 3; k++)
        out[k] = c[k];
    if (rs->mode == RAY_LIGHT)
        return;
    if (r->shading) {
        double len = sqrt(dot3(g, g)), nl = 0, nh = 0;
        if (len > 0 && isfinite(len)) {
            double n[3] = {-g[0] / len, -g[1] / len, -g[2] / len};
            double l[3] = {-r->light[0], -r->light[1], -r->light[2]};
            nl = dot3(n, l);
            nh = dot3(n, rs->half);
        }
        double lit = r->fx.ambient + r->fx.diffuse * (nl > 0 ? nl : 0);
        double spec = r->fx.specular * (nh > 0 ? pow(nh, r->fx.shininess) : 0);
        for (int k = 0; k < 3; k++)
            out[k] = c[k] * lit + spec;
    }
    if (r->scattering) {
        double tl = vl_reference_light(r, x);
        for (int k = 0; k < 3; k++)
            out[k] += rs->scatter[k] * tl;
    }
}

/* ---- integration ---------------------------------------------------------------- */

static void stop_at(ray_state *rs, const double c0[3], double s)
{
    double c[3] = {c0[0], c0[1], c0[2]}, rho = 1;
    if (rs->varying)
        node_effects(rs, s, c0, c, &rho);
    for (int k = 0; k < 3; k++)
        rs->B[k] += rs->T * c[k];
    rs->T = 0;
    rs->stopped = 1;
}

/* Constant colour and opacity over len voxels. */
static void constant_stretch(ray_state *rs, const double c[3], double rho, double len)
{
    double tau = rho * len;
    double absorbed = -expm1(-tau);
    for (int k = 0; k < 3; k++)
        rs->B[k] += rs->T * c[k] * absorbed;
    rs->T *= exp(-tau);
}

static void gauss_substep(ray_state *rs, const cubic *cu, const tf_segment *seg, double a, double b)
{
    const vl_reference *r = rs->r;
    double h = b - a, rho[GAUSS_N], col[GAUSS_N][3];
    double tau = 0, cbar[3] = {0, 0, 0};
    for (int i = 0; i < GAUSS_N; i++) {
        double v = cubic_at(cu, a + h * r->gx[i]);
        double alpha = seg_opacity(seg, v);
        if (alpha > 1.0 - 1e-16) /* rounding next to an opacity-1 end: keep rho finite */
            alpha = 1.0 - 1e-16;
        rho[i] = vl_tf_extinction(alpha, r->tf.unit_vox);
        seg_colour(seg, v, col[i]);
        if (rs->varying) {
            double c[3] = {col[i][0], col[i][1], col[i][2]};
            node_effects(rs, a + h * r->gx[i], c, col[i], &rho[i]);
        }
        tau += r->gw[i] * rho[i];
        for (int k = 0; k < 3; k++)
            cbar[k] += r->gw[i] * col[i][k];
    }
    tau *= h;
    double absorbed = -expm1(-tau), em[3];
    for (int k = 0; k < 3; k++)
        em[k] = cbar[k] * absorbed;
    for (int i = 0; i < GAUSS_N; i++) {
        double tau_i = 0;
        for (int j = 0; j < GAUSS_N; j++)
            tau_i += r->ga[i][j] * rho[j];
        double wt = h * r->gw[i] * rho[i] * exp(-h * tau_i);
        for (int k = 0; k < 3; k++)
            em[k] += wt * (col[i][k] - cbar[k]);
    }
    for (int k = 0; k < 3; k++)
        rs->B[k] += rs->T * em[k];
    rs->T *= exp(-tau);
    rs->st->substeps++;
}

/* [a, b] of a monotone sub-interval with one transfer-function segment: substeps
 * bounded by the substep, 1/rho and half the distance to an opacity-1 singularity. */
static void graded(ray_state *rs, const cubic *cu, const tf_segment *seg, double a, double b,
                   int depth)
{
    double len = b - a;
    double aa = seg_opacity(seg, cubic_at(cu, a)), ab = seg_opacity(seg, cubic_at(cu, b));
    double s_hi = ab >= aa ? b : a, a_hi = ab >= aa ? ab : aa;
    double need = rs->r->substep_vox;
    if (a_hi >= 1.0) {
        need = 0;
    } else {
        double rho_hi = vl_tf_extinction(a_hi, rs->r->tf.unit_vox);
        if (rho_hi * need > 1.0)
            need = 1.0 / rho_hi;
        double slope = fabs(seg->da * cubic_slope(cu, s_hi));
        if (slope > 0 && 0.5 * (1.0 - a_hi) / slope < need)
            need = 0.5 * (1.0 - a_hi) / slope;
    }
    if (len <= need) {
        gauss_substep(rs, cu, seg, a, b);
        return;
    }
    if (len <= SINGULAR_TAIL_VOX || depth >= MAX_DEPTH) {
        if (a_hi < 1.0)
            gauss_substep(rs, cu, seg, a, b);
        return; /* else: the tail next to the singularity, optical depth < 1e-11 */
    }
    double n = need > 0 ? ceil(len / need) : 2;
    if (n < 2)
        n = 2;
    if (n > 1e6)
        n = 1e6;
    for (double i = 0; i < n && rs->T >= T_NEGLIGIBLE; i++)
        graded(rs, cu, seg, a + len * (i / n), i + 1 == n ? b : a + len * ((i + 1) / n), depth + 1);
}

/* A sub-interval [a, b] of a piece: v monotone, no transfer-function point inside. */
static void sub_interval(ray_state *rs, const cubic *cu, double a, double b)
{
    const vl_reference *r = rs->r;
    tf_segment seg;
    tf_lookup(&r->tf, cubic_at(cu, 0.5 * (a + b)), &seg);
    double va = cubic_at(cu, a), vb = cubic_at(cu, b);
    double aa = seg_opacity(&seg, va), ab = seg_opacity(&seg, vb);
    if (aa <= 0 && ab <= 0)
        return; /* linear in a monotone v: zero throughout */
    double c[3];
    if (aa >= 1.0) {
        seg_colour(&seg, va, c);
        stop_at(rs, c, a);
        return;
    }
    if (!rs->varying && seg.da == 0 && seg.dc[0] == 0 && seg.dc[1] == 0 && seg.dc[2] == 0) {
        seg_colour(&seg, va, c);
        constant_stretch(rs, c, vl_tf_extinction(aa, r->tf.unit_vox), b - a);
        return;
    }
    graded(rs, cu, &seg, a, b, 0);
    if (ab >= 1.0) {
        seg_colour(&seg, vb, c);
        stop_at(rs, c, b);
    }
}

static void sort_cuts(double *c, int n)
{
    for (int i = 1; i < n; i++) {
        double x = c[i];
        int j = i - 1;
        while (j >= 0 && c[j] > x) {
            c[j + 1] = c[j];
            j--;
        }
        c[j + 1] = x;
    }
}

/* Voxel index along one axis at voxel coordinate u (centres at integers), clamped. */
typedef struct {
    uint32_t i0, i1;
    double f0, g; /* weight of i1: f0 + g s */
} axis_weights;

static void trilinear_piece(ray_state *rs, const double u0[3], const double du[3], double t0,
                            double t1)
{
    const vl_reference *r = rs->r;
    const vl_raw_volume *vol = r->vol;
    double vox = r->cam.vox_len, tm = 0.5 * (t0 + t1);
    axis_weights w[3];
    for (int a = 0; a < 3; a++) {
        uint32_t n = vol->dims[a];
        double um = u0[a] + du[a] * tm;
        w[a].f0 = 0;
        w[a].g = 0;
        if (n == 1 || um <= 0) {
            w[a].i0 = w[a].i1 = 0;
        } else if (um >= (double)(n - 1)) {
            w[a].i0 = w[a].i1 = n - 1;
        } else {
            double fl = floor(um);
            w[a].i0 = fl > (double)(n - 2) ? n - 2 : (uint32_t)fl;
            w[a].i1 = w[a].i0 + 1;
            w[a].f0 = u0[a] + du[a] * t0 - (double)w[a].i0;
            w[a].g = du[a] * vox;
        }
    }
    double v[8], lo = HUGE_VAL, hi = -HUGE_VAL;
    size_t nx = vol->dims[0], nxy = nx * vol->dims[1];
    for (int k = 0; k < 8; k++) {
        size_t x = k & 1 ? w[0].i1 : w[0].i0, y = k & 2 ? w[1].i1 : w[1].i0;
        size_t z = k & 4 ? w[2].i1 : w[2].i0;
        v[k] = r->intercept + r->slope * vl_raw_volume_value(vol, x + nx * y + nxy * z);
        if (v[k] < lo)
            lo = v[k];
        if (v[k] > hi)
            hi = v[k];
    }
    rs->st->pieces++;
    if (tf_max_opacity(&r->tf, lo, hi) <= 0) {
        rs->st->skipped++;
        return;
    }
    double len = (t1 - t0) / vox;
    rs->t0 = t0;
    if (lo == hi && !rs->varying) {
        double rgba[4];
        vl_tf_eval(&r->tf, lo, rgba);
        double c[3] = {clamp01(rgba[0]), clamp01(rgba[1]), clamp01(rgba[2])};
        double rho = vl_tf_extinction(rgba[3], r->tf.unit_vox);
        if (isinf(rho))
            stop_at(rs, c, 0);
        else
            constant_stretch(rs, c, rho, len);
        return;
    }
    /* v = A + B x + C y + D z + E xy + F xz + G yz + H xyz with x, y, z linear in s */
    double cA = v[0], cB = v[1] - v[0], cC = v[2] - v[0], cD = v[4] - v[0];
    double cE = v[3] - v[1] - v[2] + v[0], cF = v[5] - v[1] - v[4] + v[0];
    double cG = v[6] - v[2] - v[4] + v[0];
    double cH = v[7] - v[6] - v[5] - v[3] + v[1] + v[2] + v[4] - v[0];
    double x0 = w[0].f0, x1 = w[0].g, y0 = w[1].f0, y1 = w[1].g, z0 = w[2].f0, z1 = w[2].g;
    double xy[3] = {x0 * y0, x0 * y1 + x1 * y0, x1 * y1};
    double xz[3] = {x0 * z0, x0 * z1 + x1 * z0, x1 * z1};
    double yz[3] = {y0 * z0, y0 * z1 + y1 * z0, y1 * z1};
    double xyz[4] = {xy[0] * z0, xy[0] * z1 + xy[1] * z0, xy[1] * z1 + xy[2] * z0, xy[2] * z1};
    cubic cu;
    cu.len = len;
    cu.p[0] = cA + cB * x0 + cC * y0 + cD * z0 + cE * xy[0] + cF * xz[0] + cG * yz[0] + cH * xyz[0];
    cu.p[1] = cB * x1 + cC * y1 + cD * z1 + cE * xy[1] + cF * xz[1] + cG * yz[1] + cH * xyz[1];
    cu.p[2] = cE * xy[2] + cF * xz[2] + cG * yz[2] + cH * xyz[2];
    cu.p[3] = cH * xyz[3];

    double mono[4], cuts[MAX_CUTS];
    int n_mono = 0, n_cuts = 0;
    mono[n_mono++] = 0;
    n_mono += cubic_critical(&cu, &mono[1]);
    mono[n_mono++] = len;
    cuts[n_cuts++] = 0;
    for (int m = 0; m + 1 < n_mono; m++) {
        double sa = mono[m], sb = mono[m + 1];
        double va = cubic_at(&cu, sa), vb = cubic_at(&cu, sb);
        double vlo = va < vb ? va : vb, vhi = va < vb ? vb : va;
        for (int i = 0; i < r->n_breaks; i++)
            if (r->breaks[i] > vlo && r->breaks[i] < vhi)
                cuts[n_cuts++] = cubic_solve(&cu, sa, sb, r->breaks[i]);
        cuts[n_cuts++] = sb;
    }
    sort_cuts(cuts, n_cuts);
    for (int i = 0; i + 1 < n_cuts && !rs->stopped && rs->T >= T_NEGLIGIBLE; i++)
        if (cuts[i + 1] > cuts[i])
            sub_interval(rs, &cu, cuts[i], cuts[i + 1]);
}

static void nearest_piece(ray_state *rs, const double u0[3], const double du[3], double t0,
                          double t1)
{
    const vl_reference *r = rs->r;
    const vl_raw_volume *vol = r->vol;
    double tm = 0.5 * (t0 + t1);
    size_t idx[3];
    for (int a = 0; a < 3; a++) {
        double u = floor(u0[a] + du[a] * tm);
        idx[a] = u < 0 ? 0 : u > (double)(vol->dims[a] - 1) ? vol->dims[a] - 1 : (size_t)u;
    }
    rs->st->pieces++;
    size_t nx = vol->dims[0], nxy = nx * vol->dims[1];
    double rgba[4];
    double value = vl_raw_volume_value(vol, idx[0] + nx * idx[1] + nxy * idx[2]);
    vl_tf_eval(&r->tf, r->intercept + r->slope * value, rgba);
    double c[3] = {clamp01(rgba[0]), clamp01(rgba[1]), clamp01(rgba[2])};
    double rho = vl_tf_extinction(rgba[3], r->tf.unit_vox);
    if (rho == 0) {
        rs->st->skipped++;
        return;
    }
    if (isinf(rho))
        stop_at(rs, c, 0);
    else
        constant_stretch(rs, c, rho, (t1 - t0) / r->cam.vox_len);
}

/* ---- rays ----------------------------------------------------------------------- */

/* Next plane crossing along one axis: planes at integer u in [kmin, kmax]. */
typedef struct {
    double t;
    long k, step, kmin, kmax;
} axis_walk;

static void walk_set(axis_walk *w, double u0, double du)
{
    w->t = w->step == 0 || w->k < w->kmin || w->k > w->kmax ? HUGE_VAL : ((double)w->k - u0) / du;
}

/* The per-ray constants of the effects: the half vector and the scattered light. */
static void ray_effects(ray_state *rs)
{
    const vl_reference *r = rs->r;
    double v[3] = {-rs->dir[0], -rs->dir[1], -rs->dir[2]}; /* sample to eye */
    double h[3];
    for (int a = 0; a < 3; a++)
        h[a] = v[a] - r->light[a];
    double len = sqrt(dot3(h, h));
    for (int a = 0; a < 3; a++)
        rs->half[a] = len > 1e-9 ? h[a] / len : 0; /* light straight at the eye: none */
    double p = vl_reference_phase(r->fx.anisotropy, dot3(r->light, v));
    for (int k = 0; k < 3; k++)
        rs->scatter[k] = r->scattering ? r->fx.albedo * p * r->fx.light_color[k] : 0;
}

void vl_reference_ray(const vl_reference *r, const double origin[3], const double dir[3],
                      double t_min, double rgb[3], double *transmittance, vl_reference_stats *stats)
{
    ray_internal(r, RAY_VIEW, origin, dir, t_min, rgb, transmittance, stats);
}

static void ray_internal(const vl_reference *r, ray_mode mode, const double origin[3],
                         const double dir[3], double t_min, double rgb[3], double *transmittance,
                         vl_reference_stats *stats)
{
    vl_reference_stats dummy = {0, 0, 0};
    ray_state rs;
    memset(&rs, 0, sizeof rs);
    rs.r = r;
    rs.T = 1.0;
    rs.st = stats ? stats : &dummy;
    rs.mode = mode;
    rs.varying = r->gop || (mode == RAY_VIEW && (r->shading || r->scattering));
    for (int a = 0; a < 3; a++) {
        rs.origin[a] = origin[a];
        rs.dir[a] = dir[a];
    }
    if (mode == RAY_VIEW)
        ray_effects(&rs);
    double t_in, t_out;
    if (vl_box_clip(r->cam.box, origin, dir, t_min, &t_in, &t_out)) {
        int tri = r->interpolation == VL_TRILINEAR;
        double u0[3], du[3];
        axis_walk w[3];
        for (int a = 0; a < 3; a++) {
            double s = r->vol->spacing[a];
            u0[a] = origin[a] / s - (tri ? 0.5 : 0.0);
            du[a] = dir[a] / s;
            w[a].kmin = tri ? 0 : 1;
            w[a].kmax = (long)r->vol->dims[a] - 1;
            double u_in = u0[a] + du[a] * t_in;
            w[a].step = du[a] > 0 ? 1 : du[a] < 0 ? -1 : 0;
            if (w[a].step > 0) {
                w[a].k = (long)floor(u_in) + 1;
                if (w[a].k < w[a].kmin)
                    w[a].k = w[a].kmin;
            } else if (w[a].step < 0) {
                w[a].k = (long)ceil(u_in) - 1;
                if (w[a].k > w[a].kmax)
                    w[a].k = w[a].kmax;
            }
            walk_set(&w[a], u0[a], du[a]);
        }
        double t = t_in;
        while (t < t_out && !rs.stopped && rs.T >= T_NEGLIGIBLE) {
            double tn = t_out;
            for (int a = 0; a < 3; a++)
                if (w[a].t < tn)
                    tn = w[a].t;
            if (tn > t) {
                if (tri)
                    trilinear_piece(&rs, u0, du, t, tn);
                else
                    nearest_piece(&rs, u0, du, t, tn);
            }
            for (int a = 0; a < 3; a++)
                while (w[a].t <= tn) {
                    w[a].k += w[a].step;
                    walk_set(&w[a], u0[a], du[a]);
                }
            t = tn;
        }
    }
    for (int k = 0; k < 3; k++)
        rgb[k] = rs.B[k] + (mode == RAY_VIEW ? rs.T * r->background[k] : 0);
    if (transmittance)
        *transmittance = rs.T;
}

void vl_reference_pixel(const vl_reference *r, uint32_t px, uint32_t py, double rgb[3],
                        double *transmittance)
{
    double o[3], d[3];
    vl_camera_ray(&r->cam, px, py, o, d);
    vl_reference_ray(r, o, d, r->cam.t_min, rgb, transmittance, NULL);
}

/* ---- setup ---------------------------------------------------------------------- */

static void gauss_setup(vl_reference *r)
{
    double a = sqrt(3.0 / 7.0 - 2.0 / 7.0 * sqrt(6.0 / 5.0));
    double b = sqrt(3.0 / 7.0 + 2.0 / 7.0 * sqrt(6.0 / 5.0));
    double wa = (18.0 + sqrt(30.0)) / 36.0, wb = (18.0 - sqrt(30.0)) / 36.0;
    double x[GAUSS_N] = {0.5 * (1 - b), 0.5 * (1 - a), 0.5 * (1 + a), 0.5 * (1 + b)};
    double w[GAUSS_N] = {0.5 * wb, 0.5 * wa, 0.5 * wa, 0.5 * wb};
    for (int i = 0; i < GAUSS_N; i++) {
        r->gx[i] = x[i];
        r->gw[i] = w[i];
    }
    /* The Lagrange basis has degree 3 and the rule is exact to degree 7, so the rule
     * scaled to [0, x_i] integrates it exactly. */
    for (int i = 0; i < GAUSS_N; i++)
        for (int j = 0; j < GAUSS_N; j++) {
            double sum = 0;
            for (int k = 0; k < GAUSS_N; k++) {
                double y = x[i] * x[k], l = 1;
                for (int m = 0; m < GAUSS_N; m++)
                    if (m != j)
                        l *= (y - x[m]) / (x[j] - x[m]);
                sum += w[k] * l;
            }
            r->ga[i][j] = x[i] * sum;
        }
}

/* The light in the volume frame (camera frame: x right, y up, z towards the eye) and the
 * gradient-opacity scale, from the 16-bit map the renderer puts the volume in. */
static void effects_setup(vl_reference *r, const vl_scene *s, const vl_raw_volume *vol)
{
    const vl_scene_effects *e = &s->effects;
    const vl_camera *c = &r->cam;
    r->fx = *e;
    r->shading = e->shading;
    r->scattering = e->scattering;
    r->gop = e->shading && e->gradient_opacity;
    const double *l = e->light_direction;
    for (int a = 0; a < 3; a++)
        r->light[a] = l[0] * c->right[a] + l[1] * c->up[a] - l[2] * c->forward[a];
    double len = sqrt(dot3(r->light, r->light));
    for (int a = 0; a < 3; a++)
        r->light[a] = len > 0 ? r->light[a] / len : 0;
    vl_value_map map = vl_value_map_for_range(vol->type, vol->data_min, vol->data_max);
    double data_per_q16 = s->volume.slope * map.scale;
    r->gop_per_data = c->vox_len / (data_per_q16 * GRADIENT_FULL_Q16);
}

int vl_reference_create(vl_reference **out, const vl_scene *s, const vl_raw_volume *vol,
                        const vl_reference_opts *opts)
{
    vl_reference_opts def;
    if (!opts) {
        vl_reference_opts_defaults(&def);
        opts = &def;
    }
    double substep = opts->substep_vox == 0 ? VL_REFERENCE_SUBSTEP_VOX : opts->substep_vox;
    const vl_scene_transfer *tf = &s->transfer;
    /* the same refusals as the tools make before the fixed-point renderer: whatever is
     * accepted here integrates to finite numbers */
    if (!vol || !vol->data || vl_scene_check_volume(s, vol, "reference", NULL) != VL_OK)
        return VL_ERR_ARG;
    if (!(substep > 0) || !(tf->unit_vox > 0) || !(s->volume.slope > 0) ||
        !isfinite(s->volume.intercept))
        return VL_ERR_ARG;
    for (int i = 0; i < tf->n_points; i++)
        if (!isfinite(tf->points[i].value) ||
            (i > 0 && tf->points[i].value < tf->points[i - 1].value))
            return VL_ERR_ARG;
    vl_reference *r = calloc(1, sizeof *r);
    if (!r)
        return VL_ERR_NOMEM;
    int err = vl_camera_setup(&r->cam, &s->camera, vol->dims, vol->spacing, s->render.width,
                              s->render.height);
    if (err) {
        free(r);
        return err;
    }
    r->vol = vol;
    r->tf = *tf;
    r->interpolation = s->render.interpolation;
    r->slope = s->volume.slope;
    r->intercept = s->volume.intercept;
    for (int k = 0; k < 3; k++)
        r->background[k] = s->render.background[k];
    r->substep_vox = substep;
    r->threads = opts->threads;
    for (int i = 0; i < tf->n_points; i++)
        if (r->n_breaks == 0 || tf->points[i].value > r->breaks[r->n_breaks - 1])
            r->breaks[r->n_breaks++] = tf->points[i].value;
    gauss_setup(r);
    effects_setup(r, s, vol);
    *out = r;
    return VL_OK;
}

void vl_reference_destroy(vl_reference *r)
{
    free(r);
}

const vl_camera *vl_reference_camera(const vl_reference *r)
{
    return &r->cam;
}

/* ---- threads -------------------------------------------------------------------- */

typedef struct {
    const vl_reference *r;
    float *rgb;
    vl_reference_stats stats[VL_POOL_MAX_THREADS]; /* per worker, summed at the end */
    atomic_uint rows_done;
    vl_reference_progress_fn progress;
    void *progress_ctx;
} render_job;

static void render_row(void *ctx, uint32_t y, uint32_t worker)
{
    render_job *job = ctx;
    const vl_reference *r = job->r;
    vl_reference_stats *st = &job->stats[worker];
    for (uint32_t x = 0; x < r->cam.width; x++) {
        double o[3], d[3], c[3];
        vl_camera_ray(&r->cam, x, y, o, d);
        vl_reference_ray(r, o, d, r->cam.t_min, c, NULL, st);
        float *px = job->rgb + 3 * ((size_t)y * r->cam.width + x);
        for (int k = 0; k < 3; k++)
            px[k] = (float)c[k];
    }
    unsigned done = atomic_fetch_add(&job->rows_done, 1u) + 1u;
    if (job->progress && worker == 0) /* the calling thread only: one caller at a time */
        job->progress(job->progress_ctx, done, r->cam.height);
}

int vl_reference_render_stats(const vl_scene *s, const vl_raw_volume *vol,
                              const vl_reference_opts *opts, float *rgb, vl_reference_stats *stats)
{
    vl_reference *r;
    int err = vl_reference_create(&r, s, vol, opts);
    if (err)
        return err;
    render_job *job = calloc(1, sizeof *job);
    if (!job) {
        vl_reference_destroy(r);
        return VL_ERR_NOMEM;
    }
    job->r = r;
    job->rgb = rgb;
    atomic_init(&job->rows_done, 0u);
    job->progress = opts ? opts->progress : NULL;
    job->progress_ctx = opts ? opts->progress_ctx : NULL;
    vl_pool *pool = vl_pool_shared(r->threads);
    if (pool) {
        vl_pool_run(pool, r->cam.height, render_row, job, r->threads);
    } else { /* fewer threads: the same image, later */
        for (uint32_t y = 0; y < r->cam.height; y++)
            render_row(job, y, 0);
    }
    if (stats) {
        vl_reference_stats sum = {0, 0, 0};
        for (uint32_t i = 0; i < VL_POOL_MAX_THREADS; i++) {
            sum.pieces += job->stats[i].pieces;
            sum.skipped += job->stats[i].skipped;
            sum.substeps += job->stats[i].substeps;
        }
        *stats = sum;
    }
    free(job);
    vl_reference_destroy(r);
    return VL_OK;
}

int vl_reference_render(const vl_scene *s, const vl_raw_volume *vol, const vl_reference_opts *opts,
                        float *rgb)
{
    return vl_reference_render_stats(s, vol, opts, rgb, NULL);
}
