/* Knobs: the events every input device reduces to, the pure decoders behind them
 * (HID reports, quadrature, button debounce) and the mapping to render parameters.
 * Nothing here calls the OS; knobs_dev.h has the hidapi and libgpiod drivers. */
#ifndef VL_KNOB_H
#define VL_KNOB_H

#include <stddef.h>
#include <stdint.h>
#include "scene.h"
#include "vl_ini.h"

/* ---- events ---------------------------------------------------------------------- */

typedef enum { VL_KNOB_TURN, VL_KNOB_PRESS, VL_KNOB_RELEASE } vl_knob_kind;

typedef struct {
    uint64_t time_us; /* CLOCK_MONOTONIC */
    int32_t delta;    /* detents, positive = clockwise; 0 for buttons */
    uint16_t knob;    /* knob id (docs/knobs.md: how devices number their knobs) */
    uint8_t button;   /* button of that knob; 0 is the knob's own push */
    uint8_t kind;     /* vl_knob_kind */
} vl_knob_event;

const char *vl_knob_kind_name(vl_knob_kind k);

/* ---- quadrature decoder (knobs_quad.c) -----------------------------------------------
 * Fed with the LEVELS of A and B read after each edge, never with edge types: under load
 * the kernel labels an edge by re-reading the line, so types can be wrong while levels
 * read afterwards are always a true state. Bounce walks back and forth between two
 * neighbouring Gray states and cancels out; a detent is emitted only when the position
 * reaches the next multiple of the steps per detent, so bounce around a detent cannot
 * count twice. A jump over one state (a missed edge) counts two steps in the direction
 * of travel, or is held until the next single step says which way the knob turns. The
 * direction of travel ignores chatter: a step straight back to the state before does not
 * turn it around, so a missed edge right after contact bounce still counts forwards. */

#define VL_QUAD_FULL_STEP 4 /* one whole Gray cycle per detent */
#define VL_QUAD_HALF_STEP 2 /* rests at 00 and 11 */

typedef struct {
    int32_t pos;        /* quarter steps since init */
    int32_t detent_pos; /* pos of the last detent boundary emitted */
    uint32_t skipped;   /* jumps over a state seen (missed edges) */
    uint8_t state;      /* A << 1 | B as last fed */
    uint8_t prev_state; /* the state before it (4: none yet) */
    int8_t dir;         /* direction of travel, 0 before any; steps straight back
                             * to the previous state (chatter) do not change it */
    uint8_t pending;    /* a jump of unknown direction awaits the next step */
    uint8_t steps;      /* quarter steps per detent */
} vl_quad;

/* a, b: levels at start; the encoder is taken to rest there. */
int vl_quad_init(vl_quad *q, int steps_per_detent, unsigned a, unsigned b);
/* Levels after an edge; returns the detents completed (signed, usually -1, 0 or 1). */
int vl_quad_feed(vl_quad *q, unsigned a, unsigned b);

/* ---- button debounce (knobs_quad.c) -----------------------------------------------
 * The level is trusted only once no edge has come for debounce_us; then the caller reads
 * the line afresh (lost or mislabelled edges cannot fool it) and settles. */
typedef struct {
    uint64_t last_edge_us;
    uint32_t debounce_us;
    uint8_t stable;  /* debounced level */
    uint8_t waiting; /* an edge came and the line has not been settled since */
} vl_debounce;

void vl_debounce_init(vl_debounce *d, unsigned level, uint32_t debounce_us);
void vl_debounce_edge(vl_debounce *d, uint64_t t_us);
/* 1 when the line has been quiet long enough to read and settle; *wait_us (if not NULL)
 * gets how long until then (0 when due or idle). */
int vl_debounce_due(const vl_debounce *d, uint64_t now_us, uint64_t *wait_us);
/* With the level read now: +1 it went to 1, -1 to 0, 0 no change. */
int vl_debounce_settle(vl_debounce *d, unsigned level);

/* ---- HID report descriptors (knobs_hid_desc.c) ------------------------------------- */

#define VL_HID_USAGE(page, id) (((uint32_t)(page) << 16) | (uint32_t)(id))
#define VL_HID_PAGE(u) ((uint16_t)((u) >> 16))
#define VL_HID_ID(u) ((uint16_t)((u)&0xffffu))

#define VL_HID_GD_DIAL VL_HID_USAGE(0x01, 0x37)
#define VL_HID_GD_WHEEL VL_HID_USAGE(0x01, 0x38)
#define VL_HID_CC_VOLUME VL_HID_USAGE(0x0c, 0xe0)
#define VL_HID_CC_VOL_UP VL_HID_USAGE(0x0c, 0xe9)
#define VL_HID_CC_VOL_DOWN VL_HID_USAGE(0x0c, 0xea)
#define VL_HID_CC_AC_PAN VL_HID_USAGE(0x0c, 0x238)
#define VL_HID_PAGE_KEYBOARD 0x07
#define VL_HID_PAGE_BUTTON 0x09

#define VL_HID_IN_CONSTANT 0x01u /* Input item flags, as the descriptor says */
#define VL_HID_IN_VARIABLE 0x02u
#define VL_HID_IN_RELATIVE 0x04u

#define VL_HID_MAX_CONTROLS 512
#define VL_HID_MAX_ARRAYS 32
#define VL_HID_MAX_POOL 4096
#define VL_HID_MAX_COLLECTIONS 64

/* One element of a variable Input item. */
typedef struct {
    uint32_t usage;       /* page << 16 | id */
    uint32_t application; /* usage of the application collection around it */
    uint32_t bit_offset;  /* from the first byte as read, report ID byte included */
    int32_t logical_min, logical_max;
    uint8_t bit_size;  /* 1..32 */
    uint8_t report_id; /* 0: the descriptor uses no report IDs */
    uint8_t flags;     /* VL_HID_IN_* */
} vl_hid_control;

/* An array Input item: count slots of bit_size bits, each holding an index into usages. */
typedef struct {
    uint32_t application;
    uint32_t bit_offset;
    int32_t logical_min, logical_max;
    uint32_t usage_first; /* into vl_hid_desc.pool */
    uint32_t n_usages;
    uint8_t bit_size;
    uint8_t count;
    uint8_t report_id;
} vl_hid_array;

typedef struct {
    vl_hid_control controls[VL_HID_MAX_CONTROLS];
    vl_hid_array arrays[VL_HID_MAX_ARRAYS];
    uint32_t pool[VL_HID_MAX_POOL];                /* usages of the arrays */
    uint32_t applications[VL_HID_MAX_COLLECTIONS]; /* top-level collections' usages */
    uint32_t input_bits[256];                      /* per report ID, ID byte excluded */
    uint32_t n_controls, n_arrays, n_pool, n_applications;
    uint32_t dropped; /* elements beyond the tables above (still laid out right) */
    int uses_report_ids;
} vl_hid_desc;

/* Parses a report descriptor. 0, or VL_ERR_FORMAT for truncated items, unbalanced
 * collections or push/pop, absurd sizes. */
int vl_hid_desc_parse(vl_hid_desc *d, const uint8_t *bytes, size_t len);
/* Bytes of input report `id` as read (ID byte included when the device numbers reports). */
uint32_t vl_hid_desc_report_bytes(const vl_hid_desc *d, uint8_t id);
/* Extracts bits little-endian as HID lays them out; sign-extends when is_signed. 0 past the end. */
int32_t vl_hid_extract(const uint8_t *rep, size_t len, uint32_t bit_offset, uint32_t bit_size,
                       int is_signed);
/* 1 if the descriptor mentions the usage anywhere: application, control, array. */
int vl_hid_desc_has_usage(const vl_hid_desc *d, uint32_t usage);

/* ---- a HID device as knobs: a layout plus the state between reports -------------- */

typedef enum {
    VL_HID_LAYOUT_GENERIC,   /* from the descriptor */
    VL_HID_LAYOUT_POWERMATE, /* Griffin PowerMate: byte 0 bit 0 button, byte 1 int8 delta */
    VL_HID_LAYOUT_SHUTTLE,   /* Contour Shuttle: byte 1 jog position (wraps), 3-4 buttons */
} vl_hid_layout_kind;

typedef enum {
    VL_HID_ROT_RELATIVE, /* a relative control: its value is the delta */
    VL_HID_ROT_ABSOLUTE, /* an absolute Dial/Wheel: delta between reports, wrapping */
    VL_HID_ROT_UPDOWN,   /* Volume Increment/Decrement presses: +1/-1 */
} vl_hid_rot_kind;

#define VL_HID_MAX_ROTARIES 8
#define VL_HID_MAX_CHORDS 16
#define VL_HID_MAX_ACTIVE 64

typedef struct {
    uint8_t kind;  /* vl_hid_rot_kind */
    uint8_t knob;  /* knob index within the device */
    uint8_t valid; /* absolute: a previous value is known */
    uint8_t is_signed;
    uint32_t control; /* index into desc.controls (relative, absolute) */
    int32_t last;     /* absolute: previous value */
} vl_hid_rotary;

/* Devices that send keys instead of a dial: the chord's keys held together is one
 * detent (delta != 0) or a button (delta == 0). Built in per VID:PID. */
typedef struct {
    uint8_t keys[4]; /* keyboard usage IDs, 0xe0-0xe7 for the modifiers */
    uint8_t n_keys;
    int8_t delta;
    uint8_t knob, button;
} vl_hid_chord;

typedef struct {
    uint16_t vid, pid;
    uint8_t kind; /* vl_hid_layout_kind */
    uint8_t n_rotaries, n_chords, n_knobs;
    uint32_t n_buttons; /* Button-page usages, chord buttons and layout buttons */
    vl_hid_rotary rot[VL_HID_MAX_ROTARIES];
    vl_hid_chord chords[VL_HID_MAX_CHORDS];
    uint32_t chord_held; /* bit i: chord i matched in the last keyboard report */
    /* button-like usages (1-bit controls, array entries) active after the last report */
    uint32_t active[VL_HID_MAX_ACTIVE];
    uint8_t active_report[VL_HID_MAX_ACTIVE];
    uint32_t n_active;
    int32_t layout_last;     /* built-in layouts: previous jog position, -1 none */
    uint32_t layout_buttons; /* built-in layouts: previous button bits */
    vl_hid_desc desc;
} vl_hid_dev;

/* Chooses the layout for VID:PID (built-in or from the descriptor) and resets the state.
 * Returns the number of knobs (rotating controls) found, 0 if the device has none. */
int vl_hid_dev_init(vl_hid_dev *dv, uint16_t vid, uint16_t pid, const uint8_t *desc, size_t len);
/* Decodes one input report into at most max events (knob ids from knob_base up).
 * Returns the number of events. Reports that do not fit the layout give none. */
int vl_hid_dev_decode(vl_hid_dev *dv, const uint8_t *rep, size_t len, uint64_t t_us,
                      uint16_t knob_base, vl_knob_event *ev, int max);
const char *vl_hid_layout_name(vl_hid_layout_kind k);
/* Usage names for listings ("Dial", "Wheel", ...); NULL when unnamed. */
const char *vl_hid_usage_name(uint32_t usage);

/* ---- mapping: knob events -> render parameters (knob_map.c) ------------------------ */

typedef enum {
    VL_PARAM_OPACITY_SCALE, /* multiplies every opacity (then clamped to 1) */
    VL_PARAM_WINDOW_CENTRE, /* data units: where the middle of the TF's span sits */
    VL_PARAM_WINDOW_WIDTH,  /* data units: how wide the TF's span is */
    VL_PARAM_THRESHOLD,     /* data units: opacity 0 below; off at its minimum */
    VL_PARAM_PRESET,        /* which transfer function; 0 is the scene's own */
    VL_PARAM_AZIMUTH_DEG,
    VL_PARAM_ELEVATION_DEG,
    VL_PARAM_COUNT
} vl_knob_param;

typedef enum {
    VL_ACTION_NONE,
    VL_ACTION_PRESET_NEXT,
    VL_ACTION_PRESET_PREV,
    VL_ACTION_RESET,
    VL_ACTION_COUNT
} vl_knob_action;

typedef struct {
    double opacity_scale, window_centre, window_width, threshold;
    int preset;
    double azimuth_deg, elevation_deg;
} vl_knob_params;

/* What changed, so the caller rebuilds only what it must. */
#define VL_KNOB_CHANGED_TF 1u
#define VL_KNOB_CHANGED_CAMERA 2u

#define VL_KNOB_MAX_TURNS 32
#define VL_KNOB_MAX_BUTTONS 32
#define VL_KNOB_MAX_PRESETS 8
#define VL_KNOB_MAX_HID 8
#define VL_KNOB_MAX_ENCODERS 8
#define VL_KNOB_NAME_MAX 64

typedef struct {
    uint16_t knob;
    uint8_t param; /* vl_knob_param */
    uint8_t invert;
    double step;     /* parameter units per detent; 0 = the parameter's step */
    double accel;    /* extra gain at the fastest turn; 0 = none */
    double accel_ms; /* detents closer than this are accelerated */
} vl_knob_turn_binding;

typedef struct {
    uint16_t knob;
    uint8_t button;
    uint8_t action; /* vl_knob_action */
} vl_knob_button_binding;

/* Limits and step of one parameter; has_* say what the configuration set (the rest
 * comes from the scene, see vl_knob_map_init). */
typedef struct {
    double min, max, initial, step;
    uint8_t has_min, has_max, has_initial, has_step;
    uint8_t wrap; /* past max comes min again (azimuth, preset) */
} vl_knob_limit;

typedef enum { VL_HID_MATCH_ANY, VL_HID_MATCH_ID, VL_HID_MATCH_USAGE } vl_hid_match_kind;

typedef struct {
    uint8_t kind; /* vl_hid_match_kind */
    uint16_t vid, pid;
    uint32_t usage;
    uint16_t knob_base;
} vl_knob_hid_match;

#define VL_BUTTON_AUTO 2

typedef struct {
    char chip[VL_KNOB_NAME_MAX];     /* name (gpiochip0), path, number or label */
    int line_a, line_b, line_button; /* -1: none */
    int steps;                       /* VL_QUAD_FULL_STEP or VL_QUAD_HALF_STEP */
    uint16_t knob;
    uint8_t invert;
    uint8_t button_active_low; /* 0, 1, or VL_BUTTON_AUTO: released is the level at start */
    uint32_t debounce_us;
} vl_knob_encoder;

typedef struct {
    vl_knob_turn_binding turns[VL_KNOB_MAX_TURNS];
    vl_knob_button_binding buttons[VL_KNOB_MAX_BUTTONS];
    vl_knob_limit limits[VL_PARAM_COUNT];
    vl_scene_transfer presets[VL_KNOB_MAX_PRESETS]; /* [0] unused unless has_preset0 */
    vl_knob_hid_match hid[VL_KNOB_MAX_HID];
    vl_knob_encoder encoders[VL_KNOB_MAX_ENCODERS];
    int n_turns, n_buttons, n_presets, n_hid, n_encoders;
    int has_preset0; /* preset.0 given: replaces the scene's own TF */
    uint32_t hid_rescan_ms;
} vl_knob_config;

/* Defaults: no bindings, no devices, rescan every 1000 ms. */
void vl_knob_config_defaults(vl_knob_config *c);
/* key=value lines of a [knobs] section (docs/knobs.md). Text outside a [knobs] header is
 * skipped once any [section] header appears, so a whole board file can be passed. On
 * error, err gets "name:line: problem" and the result is VL_ERR_FORMAT. */
int vl_knob_config_parse(vl_knob_config *c, const char *text, size_t len, const char *name,
                         char *err, size_t err_len);
/* One line, as from a command line: "knob.0=azimuth_deg". */
int vl_knob_config_set(vl_knob_config *c, const char *assignment, char *err, size_t err_len);
/* One key of a [knobs] section as the INI lexer (io/vl_ini.h) gives it, for a reader that
 * reads a whole file in one pass (a vl_ini_section_reader with ctx the vl_knob_config);
 * vl_knob_config_check after the last. */
int vl_knob_config_key(void *config, const vl_ini_item *it, const vl_ini_where *w, vl_err *err);
int vl_knob_config_check(const vl_knob_config *c, const char *name, vl_err *err);
/* "any", "VID:PID" (hex), "usage:PAGE:ID" (hex) */
int vl_knob_hid_match_parse(const char *s, vl_knob_hid_match *m);

const char *vl_knob_param_name(vl_knob_param p);
const char *vl_knob_action_name(vl_knob_action a);

typedef struct {
    vl_knob_config cfg;
    vl_knob_limit lim[VL_PARAM_COUNT]; /* resolved */
    vl_knob_params p;
    vl_knob_params initial;
    uint64_t last_turn_us[VL_KNOB_MAX_TURNS];
    unsigned changed; /* VL_KNOB_CHANGED_* since the last take */
} vl_knob_map;

/* Resolves the limits against the scene: window from the span of its TF points, camera
 * angles from its camera. The scene's TF becomes preset 0. */
void vl_knob_map_init(vl_knob_map *m, const vl_knob_config *cfg, const vl_scene *scene);
/* Applies one event; returns the VL_KNOB_CHANGED_* bits it caused (0 at a limit). */
unsigned vl_knob_map_feed(vl_knob_map *m, const vl_knob_event *e);
/* Returns and clears the bits gathered since the last call. */
unsigned vl_knob_map_take_changes(vl_knob_map *m);
/* The transfer function to render: the current preset under the parameters. */
void vl_knob_map_transfer(const vl_knob_map *m, vl_scene_transfer *out);
/* Transfer function and camera of the current parameters into a copy of the scene. */
void vl_knob_map_scene(const vl_knob_map *m, vl_scene *s);

/* The TF arithmetic on its own: base's point span [first, last] is placed at
 * [centre - width/2, centre + width/2]; opacities are scaled and clamped to 1; when
 * threshold_on, values below threshold get opacity 0 (a step of two points at the
 * threshold, the first transparent). */
void vl_knob_apply_transfer(const vl_scene_transfer *base, double opacity_scale,
                            double window_centre, double window_width, int threshold_on,
                            double threshold, vl_scene_transfer *out);

#endif
