/* The kiosk: slices in, knob events in, tiles out to the display, under a frame budget,
 * nothing redone that did not change. */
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
 * The kiosk owns no clock and no thread of its own: the event loop (kiosk_app.c) tells it
 * what time it is. vl_kiosk_update(now) is called whenever something may have happened
 * (a knob device fd readable, slices offered, a deadline reached); it
 *   1. commits every complete slice of the inbox into the volume (the snapshot rule),
 *   2. reads the knob drivers (never blocking) and the events injected since the last
 *      update, through the mapping,
 *   3. decides what to show:
 *      - a parameter changed while input is active: a coarse frame (a larger step, a lower
 *        resolution scaled up, or both: the finest level whose measured time fits
 *        frame_budget_ms), unless the full frame itself fits the budget;
 *      - slices changed: only the tiles whose rays can cross the changed slices are
 *        rendered at full quality (pixel-equal to a full render), if that fits the
 *        budget; else a coarse frame;
 *      - input idle for idle_ms after a coarse frame: the full-quality frame, which is
 *        byte-identical to `voxlum render` of the same scene and values;
 *   4. flushes only the tiles that changed.
 * vl_kiosk_deadline() says when the kiosk wants its next update without any input
 * (the refined frame, the overlay's expiry, a device retry). A full frame that misses the
 * budget is dropped when knob input comes while it renders (cfg.input_pending).
 *
 * Errors while running (an absent knob device, a display that refuses a frame) are logged
 * once, again at most every log_repeat_s with the count of repeats, and once more when
 * they clear; the kiosk keeps going.
 */

typedef void (*vl_kiosk_log_fn)(void *user, const char *line);

typedef enum { VL_FRAME_COARSE, VL_FRAME_REFINED } vl_frame_kind;

/* One flushed frame, as the --log CSV has it. */
typedef struct {
    uint64_t frame;  /* from 0 */
    uint64_t end_us; /* end of the flush, on the caller's clock */
    vl_frame_kind kind;
    double render_ms; /* prepare + render + convert (+ scale up) */
    uint32_t tiles;   /* tiles flushed */
    int has_latency;
    double latency_ms; /* from the knob event or slice arrival that caused it */
} vl_kiosk_frame;
typedef void (*vl_kiosk_frame_fn)(void *user, const vl_kiosk_frame *f);

typedef struct {
    uint32_t threads;       /* render threads; 0 (default) = the scene's, then one per core */
    double frame_budget_ms; /* default 100 */
    double idle_ms;         /* default 250 */
    int overlay;            /* default 1 (drawn where firmware/overlay.h exists) */
    double overlay_seconds; /* default 2 */
    int coarse;             /* 1 (default): coarse frames while input is active */
    int virtual_clock;      /* 1: the caller's clock is not CLOCK_MONOTONIC (a
                                 * simulation): device retries set no deadline */
    uint32_t log_repeat_s;  /* a standing error is logged again at most this often (60) */
    uint32_t gpio_retry_ms; /* absent GPIO encoders are requested again this often (2000) */
    vl_kiosk_log_fn log;    /* default: "voxlum kiosk: LINE" to stderr */
    void *log_user;
    vl_kiosk_frame_fn on_frame; /* called after every flushed frame, or NULL */
    void *frame_user;
    /* Asked by the loop's thread between the tiles of a full frame that misses the
     * budget, elapsed_us into it: 1 when knob input waits, and the frame is dropped for
     * the coarse frame the input calls for (vl_kiosk_update then returns 0 with the time
     * spent in *took_us). NULL: full frames always finish. */
    int (*input_pending)(void *user, uint64_t elapsed_us);
    void *input_user;
} vl_kiosk_config;

typedef struct {
    uint64_t updates; /* vl_kiosk_update calls */
    uint64_t frames;  /* frames flushed */
    uint64_t coarse_frames, refined_frames, partial_frames;
    uint64_t tiles_flushed;
    uint64_t slices_shown;   /* slices committed and then shown in a frame */
    uint64_t knob_events;    /* from the drivers and injected */
    uint64_t param_changes;  /* updates where the mapping changed a parameter */
    uint64_t display_errors; /* frames the display refused (or part of) */
    uint64_t late_frames;    /* frames whose latency exceeded the budget */
    uint64_t aborted_frames; /* full frames dropped for input that came meanwhile */
    uint64_t render_us_sum, render_us_max;
} vl_kiosk_counters;

/* The state of the slice source, for the overlay. */
typedef enum {
    VL_SOURCE_NONE,
    VL_SOURCE_LIVE,
    VL_SOURCE_WAITING,
    VL_SOURCE_STALLED,
    VL_SOURCE_LOST,
    VL_SOURCE_DONE
} vl_source_state;

/* What the overlay says; vl_kiosk_overlay_lines turns it into text. */
typedef struct {
    const char *param; /* the parameter a knob last moved, or NULL */
    double value;
    uint64_t param_us; /* when it moved */
    double overlay_seconds;
    vl_source_state source;
    uint64_t source_since_us; /* stalled: the last slice's time */
    double frame_hz, slice_hz;
    int black; /* the data lie outside the transfer function's visible range */
    double data_min, data_max, visible_min, visible_max;
} vl_kiosk_status;

#define VL_OVERLAY_MAX_LINES 4
#define VL_OVERLAY_LINE_MAX 64
/* The overlay's lines at now_us (a clock that started at 0 with the kiosk, for "since").
 * Returns how many were written (0 .. VL_OVERLAY_MAX_LINES). */
int vl_kiosk_overlay_lines(const vl_kiosk_status *st, uint64_t now_us,
                           char lines[VL_OVERLAY_MAX_LINES][VL_OVERLAY_LINE_MAX]);

/* What the kiosk drives. It owns none of it; everything must outlive the kiosk. */
typedef struct {
    const vl_scene *scene; /* the scene; the kiosk renders a copy under the mapping */
    vl_volume *volume;     /* written only by vl_kiosk_update (commits) */
    vl_slice_inbox *inbox; /* NULL: the volume never changes */
    vl_display *display;
    const vl_knob_config *knobs; /* mapping and devices; NULL: defaults, no devices */
} vl_kiosk_parts;

typedef struct vl_kiosk vl_kiosk;

void vl_kiosk_config_defaults(vl_kiosk_config *c);
/* Makes the renderer for the scene's image size, the frame buffers and the thread pool,
 * and opens the knob devices the knob configuration names (absent devices are logged and
 * looked for again, not an error). Errors: VL_ERR_ARG, VL_ERR_NOMEM, one line in err. */
int vl_kiosk_create(vl_kiosk **out, const vl_kiosk_config *cfg, const vl_kiosk_parts *parts,
                    char *err, size_t err_len);
void vl_kiosk_destroy(vl_kiosk *k);

/* Knob events from elsewhere (the desktop simulation's script), stamped on the caller's
 * clock; they go through the mapping at the next update. */
void vl_kiosk_inject(vl_kiosk *k, const vl_knob_event *ev, int n);
/* Slices were offered to the inbox at arrival_us (the first such time since the last
 * frame is the latency's start for a frame they cause). */
void vl_kiosk_note_slices(vl_kiosk *k, uint64_t arrival_us);
/* The source's state, for the overlay. */
void vl_kiosk_set_source_state(vl_kiosk *k, vl_source_state s, uint64_t since_us);
/* One update at now_us (see above). The time the update spent rendering (real time,
 * microseconds; 0 when it rendered nothing) is written to *took_us, so a simulation on
 * virtual time can advance its clock by it. Returns 1 if a frame was flushed, 0 if not. */
int vl_kiosk_update(vl_kiosk *k, uint64_t now_us, uint64_t *took_us);
/* When the kiosk wants an update without input (UINT64_MAX: never). */
uint64_t vl_kiosk_deadline(const vl_kiosk *k);
/* The knob devices' file descriptors to poll for POLLIN (GPIO lines, hidraw nodes).
 * Returns the count written. */
int vl_kiosk_knob_fds(vl_kiosk *k, int *fds, int max);
/* Takes a new scene (SIGHUP): the mapping starts again from it; the volume is kept.
 * The image size and format must stay those the kiosk was made for. */
int vl_kiosk_reload(vl_kiosk *k, const vl_scene *scene, const vl_knob_config *knobs, char *err,
                    size_t err_len);

vl_kiosk_counters vl_kiosk_get_counters(const vl_kiosk *k);
const vl_knob_params *vl_kiosk_params(const vl_kiosk *k);
/* The scene as last rendered at full quality (transfer function and camera under the mapping). */
const vl_scene *vl_kiosk_scene(const vl_kiosk *k);
vl_kiosk_status vl_kiosk_get_status(const vl_kiosk *k);
/* The coarse levels (step factor, resolution divisor) and the one chosen last. */
void vl_kiosk_coarse_choice(const vl_kiosk *k, double *step_factor, uint32_t *res_divisor);

#endif
