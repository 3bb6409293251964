/* The settings `voxlum accuracy` sweeps: a base, one-factor variations, a grid, combinations. */
#ifndef VL_ACCURACY_SWEEP_H
#define VL_ACCURACY_SWEEP_H

#include "scene.h"

typedef enum {
    VL_ACC_BASE,    /* the scene's own render settings */
    VL_ACC_GRID,    /* step x precision, everything else as the base */
    VL_ACC_ONE,     /* one factor changed from the base */
    VL_ACC_COMBO,   /* a few factors changed together */
    VL_ACC_EFFECTS, /* an effect's accuracy setting (and the step) changed */
    VL_ACC_KIND_COUNT
} vl_acc_kind;

typedef struct {
    vl_acc_kind kind;
    vl_scene_render render;   /* the base's render section with this setting's changes */
    vl_scene_effects effects; /* the base's effects, with this setting's changes */
    char label[160];          /* what differs from the base ("step=2 jitter=on"), or "base" */
} vl_acc_setting;

#define VL_ACC_MAX_SETTINGS 64

/*
 * Fills out[0..) with the sweep around `base` and returns how many settings it holds
 * (at most max). The first is always the base. A setting equal to an earlier one in
 * every swept key is left out, so the count depends on the base. quick = the small
 * sweep for tests. The design is documented in docs/accuracy.md.
 */
int vl_acc_sweep(const vl_scene_render *base, int quick, vl_acc_setting *out, int max);

/*
 * The whole sweep of a scene: vl_acc_sweep around its render section, every setting with
 * the scene's effects, then, for each effect that is on, its accuracy setting
 * (gradient_bits with shading, light_grid with scattering) at a few steps. Returns the
 * count, at most max.
 */
int vl_acc_sweep_scene(const vl_scene *base, int quick, vl_acc_setting *out, int max);

/* Whether two render sections agree in every key the sweep changes. */
int vl_acc_same_setting(const vl_scene_render *a, const vl_scene_render *b);

/* Names as the scene file spells them. */
const char *vl_acc_kind_name(vl_acc_kind k);
const char *vl_acc_precision_name(vl_precision p);
const char *vl_acc_interpolation_name(vl_interpolation i);
const char *vl_acc_algorithm_name(vl_algorithm a);
const char *vl_acc_switch_name(int on);

#endif
