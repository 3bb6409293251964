/* Transfer function evaluation and the per-frame opacity/colour tables (exact for any step). */
#include <math.h>
#include "tf.h"
#include "vl_error.h"
#include "vl_fixed.h"

void vl_tf_eval(const vl_scene_transfer *tf, double value, double rgba[4])
{
    int n = tf->n_points;
    const vl_tf_point *p = tf->points;
    if (n == 0) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0;
        return;
    }
    const vl_tf_point *a = &p[0], *b = &p[0];
    if (value <= p[0].value) {
        a = b = &p[0];
    } else if (value >= p[n - 1].value) {
        a = b = &p[n - 1];
    } else {
        /* the last point at or below value: equal values make a step, taken from above */
        int i = 0;
        while (i + 1 < n && p[i + 1].value <= value)
            i++;
        a = &p[i];
        b = &p[i + 1];
    }
    double w = b->value > a->value ? (value - a->value) / (b->value - a->value) : 0.0;
    rgba[0] = a->r + w * (b->r - a->r);
    rgba[1] = a->g + w * (b->g - a->g);
    rgba[2] = a->b + w * (b->b - a->b);
    rgba[3] = a->opacity + w * (b->opacity - a->opacity);
}

double vl_tf_extinction(double opacity, double unit_vox)
{
    if (opacity >= 1.0)
        return HUGE_VAL;
    if (opacity <= 0.0)
        return 0.0;
    return -log1p(-opacity) / unit_vox;
}

static uint32_t to_q30(double x)
{
    if (!(x > 0))
        return 0;
    if (x >= 3.99)
        x = 3.99;
    return (uint32_t)(x * VL_ONE_Q30 + 0.5);
}

/* Q15 with a floor of one LSB for anything that is not exactly zero (faint tissue stays). */
static uint16_t to_q15(double x)
{
    if (!(x > 0))
        return 0;
    if (x >= 1)
        return (uint16_t)VL_ONE_Q15U;
    uint32_t q = (uint32_t)(x * VL_ONE_Q15U + 0.5);
    return (uint16_t)(q ? q : 1);
}

static void step16_entry(vl_tf_step16_entry *e, const double rgba[4], double alpha)
{
    e->alpha_q15 = to_q15(alpha);
    for (int c = 0; c < 3; c++) {
        double col = rgba[c] < 0 ? 0 : rgba[c] > 1 ? 1 : rgba[c];
        e->c_q15[c] = to_q15(col);
    }
}

/* Opacity of one step of a material with opacity `opacity` per unit distance. */
static double step_alpha(double opacity, double unit_vox, double step_vox)
{
    double rho = vl_tf_extinction(opacity, unit_vox);
    return isinf(rho) ? 1.0 : -expm1(-rho * step_vox);
}

/* Whether the interior table built has three equal colour channels in every entry. */
static int interior_grey(const vl_tf_table *t)
{
    for (uint32_t i = 0; t->interior == VL_TF_FAST16 && i < VL_FAST_TF_ENTRIES; i++) {
        const uint16_t *c16 = t->fast16[i].c_q15;
        if (c16[0] != c16[1] || c16[0] != c16[2])
            return 0;
    }
    for (uint32_t i = 0; t->interior != VL_TF_FAST16 && i < VL_TF_ENTRIES; i++) {
        const uint32_t *ca = t->step[i].ca_q30;
        const uint16_t *c16 = t->step16[i].c_q15;
        if (t->interior == VL_TF_STEP30 ? ca[0] != ca[1] || ca[0] != ca[2]
                                        : c16[0] != c16[1] || c16[0] != c16[2])
            return 0;
    }
    return 1;
}

void vl_tf_table_build(vl_tf_table *t, const vl_scene_transfer *tf, vl_value_map map,
                       double step_vox, vl_tf_interior interior)
{
    for (uint32_t i = 0; interior == VL_TF_FAST16 && i < VL_FAST_TF_ENTRIES; i++) {
        double rgba[4];
        vl_tf_eval(tf, map.offset + map.scale * (double)(i << VL_FAST_TF_SHIFT), rgba);
        step16_entry(&t->fast16[i], rgba, step_alpha(rgba[3], tf->unit_vox, step_vox));
    }
    for (uint32_t i = 0; i < VL_TF_ENTRIES; i++) {
        double q = (double)(i << VL_TF_SHIFT);
        double rgba[4];
        vl_tf_eval(tf, map.offset + map.scale * q, rgba);
        double rho = vl_tf_extinction(rgba[3], tf->unit_vox);
        double alpha = isinf(rho) ? 1.0 : -expm1(-rho * step_vox);
        if (interior == VL_TF_STEP16)
            step16_entry(&t->step16[i], rgba, alpha);
        vl_tf_step_entry *s = &t->step[i];
        vl_tf_rho_entry *r = &t->rho[i];
        if (interior == VL_TF_STEP30)
            s->alpha_q30 = to_q30(alpha);
        for (int c = 0; c < 3; c++) {
            double col = rgba[c] < 0 ? 0 : rgba[c] > 1 ? 1 : rgba[c];
            if (interior == VL_TF_STEP30)
                s->ca_q30[c] = to_q30(col * alpha);
            r->c_q30[c] = to_q30(col);
        }
        double rho_q40 = rho * 1099511627776.0;
        r->rho_q40 = isinf(rho)                          ? VL_RHO_OPAQUE_Q40
                     : rho_q40 >= (double)VL_RHO_MAX_Q40 ? VL_RHO_MAX_Q40
                                                         : (uint64_t)(rho_q40 + 0.5);
        r->pad = 0;
    }
    t->step_vox = step_vox;
    t->interior = interior;
    t->grey = interior_grey(t);
    for (uint32_t i = 0; i < VL_TF_ENTRIES && t->grey; i++) {
        const uint32_t *c = t->rho[i].c_q30;
        t->grey = c[0] == c[1] && c[0] == c[2];
    }
    for (uint32_t i = 0; interior == VL_TF_STEP30 && i < VL_TF_ENTRIES && t->grey; i++) {
        t->grey_step[i].alpha_q30 = t->step[i].alpha_q30;
        t->grey_step[i].ca_q30 = t->step[i].ca_q30[0];
    }
}

/*
 * Each entry integrates the brightness equation over one step whose value runs linearly
 * from the front value to the back value, by 32 midpoint sub-segments with exact
 * exponentials: the sub-segment error is far below the Q30 rounding of the result for
 * the piecewise-linear functions the table holds.
 */
#define PREINT_SUBSTEPS VL_PREINT_SUBSTEPS

void vl_tf_preint_build(vl_tf_step_entry *pre, vl_preint_scratch *scratch,
                        const vl_scene_transfer *tf, vl_value_map map, double step_vox)
{
    /* extinction and colour at the sub-bin values the integration visits */
    enum { FINE = VL_PREINT_FINE };
    double *rho = scratch->rho, (*col)[3] = scratch->col;
    double q_per_fine = (double)(1u << VL_PREINT_SHIFT) / PREINT_SUBSTEPS;
    for (uint32_t i = 0; i <= FINE; i++) {
        double rgba[4];
        vl_tf_eval(tf, map.offset + map.scale * (i * q_per_fine), rgba);
        rho[i] = vl_tf_extinction(rgba[3], tf->unit_vox);
        for (int c = 0; c < 3; c++)
            col[i][c] = rgba[c] < 0 ? 0 : rgba[c] > 1 ? 1 : rgba[c];
    }
    double h = step_vox / PREINT_SUBSTEPS;
    for (uint32_t f = 0; f < VL_PREINT_SIZE; f++)
        for (uint32_t b = 0; b < VL_PREINT_SIZE; b++) {
            /* the entries' values, in fine units */
            double v0 = (double)f * PREINT_SUBSTEPS, v1 = (double)b * PREINT_SUBSTEPS;
            double trans = 1, ca[3] = {0, 0, 0};
            for (int m = 0; m < PREINT_SUBSTEPS && trans > 0; m++) {
                double v = v0 + (v1 - v0) * (m + 0.5) / PREINT_SUBSTEPS;
                uint32_t i = (uint32_t)(v + 0.5);
                double a = isinf(rho[i]) ? 1.0 : -expm1(-rho[i] * h);
                for (int c = 0; c < 3; c++)
                    ca[c] += trans * a * col[i][c];
                trans *= 1 - a;
            }
            vl_tf_step_entry *e = &pre[f * VL_PREINT_SIZE + b];
            e->alpha_q30 = to_q30(1 - trans);
            for (int c = 0; c < 3; c++)
                e->ca_q30[c] = to_q30(ca[c]);
        }
}

int vl_tf_data_map(const vl_scene_volume *sv, vl_value_map stored, vl_value_map *data)
{
    if (!(sv->slope > 0) || !isfinite(sv->intercept))
        return VL_ERR_ARG;
    *data = stored;
    data->offset = sv->slope * stored.offset + sv->intercept;
    data->scale *= sv->slope;
    return VL_OK;
}
