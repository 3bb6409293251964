/* Transfer function evaluation and the per-frame opacity/colour tables (exact for any step). */
#include <math.h>
#include "tf.h"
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

void vl_tf_table_build(vl_tf_table *t, const vl_scene_transfer *tf, vl_value_map map,
                       double step_vox)
{
    for (uint32_t i = 0; i < VL_TF_ENTRIES; i++) {
        double q = (double)(i << VL_TF_SHIFT);
        double rgba[4];
        vl_tf_eval(tf, map.offset + map.scale * q, rgba);
        double rho = vl_tf_extinction(rgba[3], tf->unit_vox);
        double alpha = isinf(rho) ? 1.0 : -expm1(-rho * step_vox);
        vl_tf_step_entry *s = &t->step[i];
        vl_tf_rho_entry *r = &t->rho[i];
        s->alpha_q30 = to_q30(alpha);
        for (int c = 0; c < 3; c++) {
            double col = rgba[c] < 0 ? 0 : rgba[c] > 1 ? 1 : rgba[c];
            s->ca_q30[c] = to_q30(col * alpha);
            r->c_q30[c] = to_q30(col);
        }
        double rho_q40 = rho * 1099511627776.0;
        r->rho_q40 = isinf(rho) ? VL_RHO_OPAQUE_Q40
                     : rho_q40 >= (double)VL_RHO_MAX_Q40 ? VL_RHO_MAX_Q40
                                                         : (uint64_t)(rho_q40 + 0.5);
        r->pad = 0;
    }
    t->step_vox = step_vox;
}
