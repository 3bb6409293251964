/* The accuracy plot: time per frame against error, both on log axes, as SVG or PNG. */
#ifndef VL_ACCURACY_PLOT_H
#define VL_ACCURACY_PLOT_H

#include <stddef.h>
#include <stdio.h>
#include "vl_io.h"

typedef struct {
    double time_ms;    /* median time per frame */
    double rmse;       /* against the reference, 0..1 linear RGB */
    int on_front;      /* on the Pareto front: drawn highlighted and connected */
    int group;         /* colour: index into vl_acc_plot.group_names */
    const char *label; /* shown next to front points and as the SVG tooltip */
} vl_acc_point;

#define VL_ACC_PLOT_MAX_GROUPS 8

typedef struct {
    const char *title;
    const char *subtitle; /* may be NULL */
    const char *const *group_names;
    int n_groups; /* at most VL_ACC_PLOT_MAX_GROUPS */
    const vl_acc_point *pts;
    size_t n;
} vl_acc_plot;

/* Writes the plot as a standalone SVG document: exactly one <circle> per point with a
 * finite, positive time and a finite error (an error of 0 sits on the bottom edge).
 * 0, or -1 if writing failed. */
int vl_acc_plot_svg(FILE *f, const vl_acc_plot *p);

/* Draws the same plot into an RGB image (fixed size) and saves it with
 * vl_image_save_u8 (PNG for a .png path). 0 or a negative code with err filled. */
int vl_acc_plot_png(const char *path, const vl_acc_plot *p, vl_err *err);

/* Size of the plot in pixels (the same for SVG and PNG). */
#define VL_ACC_PLOT_WIDTH 900
#define VL_ACC_PLOT_HEIGHT 600

#endif
