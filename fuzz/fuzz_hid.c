/* libFuzzer target: a HID report descriptor, then input reports decoded through it
 * (firmware/knobs_hid_desc.c). Input: VID and PID (16-bit little-endian each), the
 * descriptor's length (16-bit little-endian) and its bytes, then reports, each a length
 * byte and that many bytes. Whatever they hold: every control lies inside its report, and
 * the events are well formed (turns carry a delta and name one of the device's knobs,
 * buttons none; a button is pressed only when released and released only when pressed);
 * otherwise abort. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "knob.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define KNOB_BASE 100 /* not 0, so that a knob id computed from nothing shows */
#define MAX_EVENTS 64

static vl_hid_dev dev;
static uint8_t held[VL_HID_MAX_ROTARIES + 1][256];
static int cut;

static uint16_t le16(const uint8_t *p)
{
    return (uint16_t)(p[0] | p[1] << 8);
}

static void check_layout(const vl_hid_desc *d)
{
    if (d->n_controls > VL_HID_MAX_CONTROLS || d->n_arrays > VL_HID_MAX_ARRAYS ||
        d->n_pool > VL_HID_MAX_POOL || d->n_applications > VL_HID_MAX_COLLECTIONS)
        abort();
    for (uint32_t i = 0; i < d->n_controls; i++) {
        const vl_hid_control *c = &d->controls[i];
        uint64_t end = (uint64_t)c->bit_offset + c->bit_size;
        if (c->bit_size < 1 || c->bit_size > 32 ||
            end > 8ull * vl_hid_desc_report_bytes(d, c->report_id))
            abort();
    }
    for (uint32_t i = 0; i < d->n_arrays; i++) {
        const vl_hid_array *a = &d->arrays[i];
        uint64_t end = (uint64_t)a->bit_offset + (uint64_t)a->bit_size * a->count;
        if (a->bit_size < 1 || a->bit_size > 32 ||
            end > 8ull * vl_hid_desc_report_bytes(d, a->report_id) ||
            (uint64_t)a->usage_first + a->n_usages > d->n_pool)
            abort();
    }
}

static void check_events(const vl_knob_event *ev, int n, uint64_t t_us)
{
    if (n < 0 || n > MAX_EVENTS)
        abort();
    for (int i = 0; i < n; i++) {
        const vl_knob_event *e = &ev[i];
        if (e->time_us != t_us || e->knob < KNOB_BASE)
            abort();
        unsigned k = (unsigned)(e->knob - KNOB_BASE);
        switch (e->kind) {
        case VL_KNOB_TURN:
            if (e->delta == 0 || k >= dev.n_knobs)
                abort();
            break;
        case VL_KNOB_PRESS:
        case VL_KNOB_RELEASE:
            if (e->delta != 0 || k > VL_HID_MAX_ROTARIES)
                abort();
            /* a full event buffer may have cut an edge (the decoder keeps its state), so
             * the pairing is checked only until a report fills it; chord buttons keep
             * their documented numbers, which a descriptor's Button usages may share */
            if (!cut && !dev.n_chords && held[k][e->button] != (e->kind == VL_KNOB_RELEASE))
                abort();
            held[k][e->button] = e->kind == VL_KNOB_PRESS;
            break;
        default:
            abort();
        }
    }
    if (n == MAX_EVENTS)
        cut = 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 6)
        return 0;
    uint16_t vid = le16(data), pid = le16(data + 2);
    size_t len = le16(data + 4);
    data += 6;
    size -= 6;
    if (len > size)
        len = size;
    int knobs = vl_hid_dev_init(&dev, vid, pid, data, len);
    if (knobs < 0 || knobs != dev.n_knobs || dev.n_rotaries > VL_HID_MAX_ROTARIES ||
        dev.n_chords > VL_HID_MAX_CHORDS)
        abort();
    if (dev.kind == VL_HID_LAYOUT_GENERIC)
        check_layout(&dev.desc);
    memset(held, 0, sizeof held);
    cut = 0;
    const uint8_t *p = data + len, *end = data + size;
    uint64_t t_us = 1000;
    vl_knob_event ev[MAX_EVENTS];
    while (p < end) {
        size_t n = *p++;
        if (n > (size_t)(end - p))
            n = (size_t)(end - p);
        /* the report in a buffer of its own size, so ASan sees a read past its end */
        uint8_t *rep = malloc(n ? n : 1);
        if (!rep)
            return 0;
        memcpy(rep, p, n);
        int got = vl_hid_dev_decode(&dev, rep, n, t_us, KNOB_BASE, ev, MAX_EVENTS);
        free(rep);
        check_events(ev, got, t_us);
        p += n;
        t_us += 8000;
    }
    return 0;
}
