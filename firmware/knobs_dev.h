/* The knob drivers: HID dials through hidapi (hidraw backend) and GPIO rotary encoders
 * through libgpiod (v1 API). Both are polled without blocking, so a kiosk's render loop
 * never waits on them, and a dial that goes away is picked up again when it returns. */
#ifndef VL_KNOBS_DEV_H
#define VL_KNOBS_DEV_H

#include <stddef.h>
#include <stdint.h>
#include "knob.h"

/* CLOCK_MONOTONIC in microseconds: the clock of every knob event. */
uint64_t vl_knobs_now_us(void);

/* ---- HID (knobs_hid.c) ---- */

typedef struct vl_knobs_hid vl_knobs_hid;

typedef struct {
    char path[64]; /* /dev/hidrawN */
    uint16_t vid, pid;
    uint16_t usage_page, usage; /* as hidapi reports the first top-level collection */
    char product[96];
    int n_knobs, n_buttons;
    vl_hid_layout_kind layout;
    int descriptor_ok;  /* the report descriptor was read and parsed */
    char controls[256]; /* what the decoder uses, e.g. "Dial rel 16b @16 id 17" */
} vl_knobs_hid_info;

/* Opens every device a match takes (matches in order; the first that takes a device
 * gives its knob_base). Devices that are absent now are looked for every rescan_ms. */
int vl_knobs_hid_create(vl_knobs_hid **out, const vl_knob_hid_match *matches, int n_matches,
                        uint32_t rescan_ms);
void vl_knobs_hid_destroy(vl_knobs_hid *h);
/* Reads every pending report of every open device and rescans when due. Never blocks.
 * Returns the number of events written to ev (at most max). */
int vl_knobs_hid_poll(vl_knobs_hid *h, uint64_t now_us, vl_knob_event *ev, int max);
/* Attach and detach notices since the last call, one per call ("attached /dev/hidraw0
 * 256c:0060 ..."); 0 when there are none. */
int vl_knobs_hid_notice(vl_knobs_hid *h, char *buf, size_t len);
int vl_knobs_hid_open_count(const vl_knobs_hid *h);
/* The hidraw path of open device i (0 .. open_count - 1), or NULL: an event loop opens
 * it too, as a wake-up to poll for POLLIN (each reader of a hidraw node gets every report),
 * and reads its own copy empty before calling vl_knobs_hid_poll. */
const char *vl_knobs_hid_open_path(const vl_knobs_hid *h, int i);
/* When the next rescan for absent devices is due (vl_knobs_now_us clock). */
uint64_t vl_knobs_hid_next_scan_us(const vl_knobs_hid *h);
/* Every hidraw device present, whether or not it has knobs. Returns the count written. */
int vl_knobs_hid_list(vl_knobs_hid_info *out, int max);

/* ---- GPIO (knobs_gpio.c) ---- */

typedef struct vl_knobs_gpio vl_knobs_gpio;

/* Levels fed to an encoder's decoder, for tracing and for lockstep tests. */
typedef void (*vl_knobs_gpio_trace_fn)(void *ctx, int encoder, unsigned a, unsigned b);

/* Requests A, B (and the button) of every encoder for both-edge events. On failure err
 * says which chip or line, and the result is VL_ERR_NO_DEVICE or VL_ERR_IO. */
int vl_knobs_gpio_create(vl_knobs_gpio **out, const vl_knob_encoder *enc, int n_enc, char *err,
                         size_t err_len);
void vl_knobs_gpio_destroy(vl_knobs_gpio *g);
void vl_knobs_gpio_set_trace(vl_knobs_gpio *g, vl_knobs_gpio_trace_fn fn, void *ctx);
/* File descriptors to poll for POLLIN. Returns the count written. */
int vl_knobs_gpio_fds(const vl_knobs_gpio *g, int *fds, int max);
/* Reads pending edges, decodes from the levels read after them, settles buttons whose
 * debounce time is up. Never blocks. *wait_us (if not NULL): time until a button is due,
 * UINT64_MAX when none waits. Returns the number of events written. */
int vl_knobs_gpio_poll(vl_knobs_gpio *g, uint64_t now_us, vl_knob_event *ev, int max,
                       uint64_t *wait_us);

typedef struct {
    char name[32], label[64];
    unsigned n_lines;
} vl_knobs_gpio_chip;
/* The GPIO chips present. Returns the count written. */
int vl_knobs_gpio_list(vl_knobs_gpio_chip *out, int max);

#endif
