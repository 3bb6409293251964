/* The kiosk loop: slices in, knob events in, tiles out to the display, nothing redone
 * that did not change. */
#ifndef VL_KIOSK_H
#define VL_KIOSK_H

#include <stddef.h>
#include <stdint.h>
#include "display.h"
#include "file_source.h"
#include "knob.h"
#include "slice_ring.h"
#include "v4l2_source.h"

/*
 * One vl_kiosk_step() is one frame period:
 *   1. the sources offer what is due (file replay pumped, V4L2 polled without waiting);
 *   2. every complete slice in the inbox is committed into the volume (the snapshot
 *      rule: this frame renders against the slices complete at its start);
 *   3. the knob drivers are polled (never blocking) and their events, with any the caller
 *      injects (the desktop simulation), go through the mapping;
 *   4. only if a slice was committed, a parameter changed, or always_render is set, the
 *      frame is prepared (the renderer rebuilds its tables only when the transfer
 *      function or step changed), rendered tile by tile, each tile converted to the
 *      display's format and flushed, then the frame is marked done and shown.
 * Errors while running (a source that ends or fails, an absent knob device, a display
 * that refuses a frame) are logged once, again at most every log_repeat_s with the count
 * of repeats, and once more when they clear; the loop keeps going.
 */

typedef void (*vl_kiosk_log_fn)(void *user, const char *line);

typedef struct {
    uint32_t threads;           /* render threads; 0 (default) = one per core */
    int always_render;          /* 1: render every step, changed or not (default 0) */
    uint32_t log_repeat_s;      /* a standing error is logged again at most this often (60) */
    uint32_t gpio_retry_ms;     /* absent GPIO encoders are requested again this often (2000) */
    vl_kiosk_log_fn log;        /* default: "voxlum kiosk: LINE" to stderr */
    void *log_user;
} vl_kiosk_config;

typedef struct {
    uint64_t steps;             /* vl_kiosk_step calls */
    uint64_t frames;            /* frames rendered and handed to the display */
    uint64_t frames_skipped;    /* steps where nothing changed */
    uint64_t slices_shown;      /* slices committed and then shown in a frame */
    uint64_t knob_events;       /* from the drivers and injected */
    uint64_t param_changes;     /* steps where the mapping changed a parameter */
    uint64_t display_errors;    /* frames the display refused (or part of) */
    uint64_t render_us_sum, render_us_max;  /* prepare + render + flush of a frame */
} vl_kiosk_counters;

/* What the kiosk drives. It owns none of it; everything must outlive the kiosk. */
typedef struct {
    const vl_scene *scene;      /* the scene; the kiosk renders a copy under the mapping */
    vl_volume *volume;          /* written only by vl_kiosk_step (commits) */
    vl_slice_inbox *inbox;      /* NULL: the volume never changes */
    vl_file_source *file_source;    /* pumped each step, or NULL */
    vl_v4l2_source *v4l2_source;    /* polled each step, or NULL */
    vl_display *display;
    const vl_knob_config *knobs;    /* mapping and devices; NULL: defaults, no devices */
} vl_kiosk_parts;

typedef struct vl_kiosk vl_kiosk;

void vl_kiosk_config_defaults(vl_kiosk_config *c);
/* Makes the renderer for the scene's image size and opens the knob devices the knob
 * configuration names (absent devices are logged and looked for again, not an error).
 * Errors: VL_ERR_ARG, VL_ERR_NOMEM, with one line in err. */
int vl_kiosk_create(vl_kiosk **out, const vl_kiosk_config *cfg, const vl_kiosk_parts *parts,
                    char *err, size_t err_len);
void vl_kiosk_destroy(vl_kiosk *k);

/* One frame period at now_us (the sources' and injected events' clock; the caller's, so a
 * simulation may run on virtual time). extra[0..n_extra) are injected knob events, fed to
 * the mapping after the drivers' own. Returns 1 if a frame was shown, 0 if not. */
int vl_kiosk_step(vl_kiosk *k, uint64_t now_us, const vl_knob_event *extra, int n_extra);

/* 1 once the file source has sent its last slice (never for V4L2 or no source). */
int vl_kiosk_source_done(const vl_kiosk *k);
vl_kiosk_counters vl_kiosk_get_counters(const vl_kiosk *k);
/* The mapping's current parameters. */
const vl_knob_params *vl_kiosk_params(const vl_kiosk *k);
/* The scene as last rendered (transfer function and camera under the mapping). */
const vl_scene *vl_kiosk_scene(const vl_kiosk *k);

#endif
