/* HID dials through hidapi (hidraw): enumerate, match, open, read without blocking, and
 * pick devices up again after an unplug by re-enumerating periodically. */
#define _DEFAULT_SOURCE
#include <hidapi/hidapi.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <wchar.h>
#include "knobs_dev.h"
#include "vl_error.h"

#define MAX_OPEN 16
#define MAX_NOTICES 16
#define REPORT_MAX 256
#define READS_PER_POLL 64 /* bounds the time one poll takes when a device floods */

typedef struct {
    hid_device *hd;
    char path[64];
    uint16_t knob_base;
    vl_hid_dev *dev;
} open_dev;

struct vl_knobs_hid {
    vl_knob_hid_match matches[VL_KNOB_MAX_HID];
    int n_matches;
    uint32_t rescan_ms;
    uint64_t next_scan_us;
    open_dev open[MAX_OPEN];
    int n_open;
    char notices[MAX_NOTICES][192];
    int n_notices;
};

uint64_t vl_knobs_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static void notice(vl_knobs_hid *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void notice(vl_knobs_hid *h, const char *fmt, ...)
{
    if (h->n_notices >= MAX_NOTICES)
        return; /* tools drain them every poll; a kiosk need not */
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(h->notices[h->n_notices++], sizeof h->notices[0], fmt, ap);
    va_end(ap);
}

/* The report descriptor of /dev/hidrawN from sysfs (hidapi 0.13 has no call for it). */
static size_t read_descriptor(const char *path, uint8_t *buf, size_t cap)
{
    const char *base = strrchr(path, '/');
    char sys[160];
    snprintf(sys, sizeof sys, "/sys/class/hidraw/%s/device/report_descriptor",
             base ? base + 1 : path);
    FILE *f = fopen(sys, "rb");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

/* Parses the device's descriptor into dv; returns its knob count (0: none, or unreadable). */
static int describe(const struct hid_device_info *info, vl_hid_dev *dv, int *desc_ok)
{
    static uint8_t desc[4096]; /* HID_MAX_DESCRIPTOR_SIZE; knobs are polled from one thread */
    size_t n = read_descriptor(info->path, desc, sizeof desc);
    *desc_ok = n > 0;
    return vl_hid_dev_init(dv, info->vendor_id, info->product_id, desc, n);
}

static int takes(const vl_knob_hid_match *m, const struct hid_device_info *info,
                 const vl_hid_dev *dv)
{
    int useful = dv->n_knobs > 0 || dv->n_buttons > 0;
    switch (m->kind) {
    case VL_HID_MATCH_ANY:
        return dv->n_knobs > 0;
    case VL_HID_MATCH_ID:
        return info->vendor_id == m->vid && info->product_id == m->pid && useful;
    case VL_HID_MATCH_USAGE:
        return useful && (vl_hid_desc_has_usage(&dv->desc, m->usage) ||
                          VL_HID_USAGE(info->usage_page, info->usage) == m->usage);
    }
    return 0;
}

static int is_open(const vl_knobs_hid *h, const char *path)
{
    for (int i = 0; i < h->n_open; i++)
        if (!strcmp(h->open[i].path, path))
            return 1;
    return 0;
}

static void try_open(vl_knobs_hid *h, const struct hid_device_info *info, vl_hid_dev *dv)
{
    int desc_ok;
    if (h->n_open >= MAX_OPEN || describe(info, dv, &desc_ok) < 0)
        return;
    int m = 0;
    while (m < h->n_matches && !takes(&h->matches[m], info, dv))
        m++;
    if (m == h->n_matches)
        return;
    hid_device *hd = hid_open_path(info->path);
    if (!hd)
        return; /* permissions, or it went away again: the next scan retries */
    hid_set_nonblocking(hd, 1);
    open_dev *o = &h->open[h->n_open];
    o->dev = malloc(sizeof *o->dev);
    if (!o->dev) {
        hid_close(hd);
        return;
    }
    *o->dev = *dv;
    o->hd = hd;
    o->knob_base = h->matches[m].knob_base;
    snprintf(o->path, sizeof o->path, "%s", info->path);
    h->n_open++;
    notice(h, "attached %s %04x:%04x \"%ls\" knobs=%d buttons=%u layout=%s knob_base=%u", o->path,
           info->vendor_id, info->product_id, info->product_string ? info->product_string : L"",
           dv->n_knobs, dv->n_buttons, vl_hid_layout_name((vl_hid_layout_kind)dv->kind),
           o->knob_base);
}

static void rescan(vl_knobs_hid *h)
{
    struct hid_device_info *all = hid_enumerate(0, 0);
    vl_hid_dev *dv = malloc(sizeof *dv);
    if (dv)
        for (struct hid_device_info *i = all; i; i = i->next)
            if (i->path && !is_open(h, i->path))
                try_open(h, i, dv);
    free(dv);
    hid_free_enumeration(all);
}

static void close_dev(vl_knobs_hid *h, int i)
{
    hid_close(h->open[i].hd);
    free(h->open[i].dev);
    h->open[i] = h->open[--h->n_open];
}

int vl_knobs_hid_create(vl_knobs_hid **out, const vl_knob_hid_match *matches, int n_matches,
                        uint32_t rescan_ms)
{
    *out = NULL;
    if (n_matches < 0 || n_matches > VL_KNOB_MAX_HID)
        return VL_ERR_ARG;
    if (hid_init())
        return VL_ERR_IO;
    vl_knobs_hid *h = calloc(1, sizeof *h);
    if (!h)
        return VL_ERR_NOMEM;
    memcpy(h->matches, matches, (size_t)n_matches * sizeof *matches);
    h->n_matches = n_matches;
    h->rescan_ms = rescan_ms ? rescan_ms : 1000;
    rescan(h);
    h->next_scan_us = vl_knobs_now_us() + (uint64_t)h->rescan_ms * 1000;
    *out = h;
    return VL_OK;
}

void vl_knobs_hid_destroy(vl_knobs_hid *h)
{
    if (!h)
        return;
    while (h->n_open)
        close_dev(h, h->n_open - 1);
    free(h);
    hid_exit();
}

int vl_knobs_hid_poll(vl_knobs_hid *h, uint64_t now_us, vl_knob_event *ev, int max)
{
    int n = 0;
    for (int i = 0; i < h->n_open; i++) {
        open_dev *o = &h->open[i];
        int gone = 0;
        for (int k = 0; k < READS_PER_POLL && n < max; k++) {
            uint8_t rep[REPORT_MAX];
            int r = hid_read(o->hd, rep, sizeof rep);
            if (r == 0)
                break;
            if (r < 0) {
                gone = 1;
                break;
            }
            n += vl_hid_dev_decode(o->dev, rep, (size_t)r, vl_knobs_now_us(), o->knob_base, ev + n,
                                   max - n);
        }
        if (gone) {
            notice(h, "detached %s", o->path);
            close_dev(h, i--);
        }
    }
    if (now_us >= h->next_scan_us) {
        rescan(h);
        h->next_scan_us = now_us + (uint64_t)h->rescan_ms * 1000;
    }
    return n;
}

int vl_knobs_hid_notice(vl_knobs_hid *h, char *buf, size_t len)
{
    if (!h->n_notices)
        return 0;
    snprintf(buf, len, "%s", h->notices[0]);
    memmove(h->notices[0], h->notices[1], (size_t)(h->n_notices - 1) * sizeof h->notices[0]);
    h->n_notices--;
    return 1;
}

int vl_knobs_hid_open_count(const vl_knobs_hid *h)
{
    return h->n_open;
}

const char *vl_knobs_hid_open_path(const vl_knobs_hid *h, int i)
{
    return i >= 0 && i < h->n_open ? h->open[i].path : NULL;
}

uint64_t vl_knobs_hid_next_scan_us(const vl_knobs_hid *h)
{
    return h->next_scan_us;
}

static void summarize(const vl_hid_dev *dv, char *s, size_t len)
{
    size_t at = 0;
    s[0] = 0;
    for (int r = 0; r < dv->n_rotaries && at < len; r++) {
        const vl_hid_rotary *ro = &dv->rot[r];
        if (ro->kind == VL_HID_ROT_UPDOWN) {
            at += (size_t)snprintf(s + at, len - at, "%sknob %u: Volume Up/Down", at ? ", " : "",
                                   ro->knob);
            continue;
        }
        const vl_hid_control *c = &dv->desc.controls[ro->control];
        const char *name = vl_hid_usage_name(c->usage);
        at += (size_t)snprintf(s + at, len - at, "%sknob %u: %s %s %ub at bit %u report %u",
                               at ? ", " : "", ro->knob, name ? name : "?",
                               ro->kind == VL_HID_ROT_RELATIVE ? "rel" : "abs", c->bit_size,
                               c->bit_offset, c->report_id);
    }
    if (dv->n_chords && at < len)
        at += (size_t)snprintf(s + at, len - at, "%s%u key chords", at ? ", " : "", dv->n_chords);
    if (dv->kind != VL_HID_LAYOUT_GENERIC && at < len)
        snprintf(s + at, len - at, "%sbuilt-in layout", at ? ", " : "");
}

int vl_knobs_hid_list(vl_knobs_hid_info *out, int max)
{
    if (hid_init())
        return 0;
    struct hid_device_info *all = hid_enumerate(0, 0);
    vl_hid_dev *dv = malloc(sizeof *dv);
    int n = 0;
    for (struct hid_device_info *i = all; i && dv && n < max; i = i->next) {
        int dup = 0;
        for (int k = 0; k < n; k++)
            dup |= !strcmp(out[k].path, i->path);
        if (dup || !i->path)
            continue;
        vl_knobs_hid_info *o = &out[n++];
        memset(o, 0, sizeof *o);
        snprintf(o->path, sizeof o->path, "%s", i->path);
        o->vid = i->vendor_id;
        o->pid = i->product_id;
        o->usage_page = i->usage_page;
        o->usage = i->usage;
        snprintf(o->product, sizeof o->product, "%ls", i->product_string ? i->product_string : L"");
        o->n_knobs = describe(i, dv, &o->descriptor_ok);
        o->n_buttons = (int)dv->n_buttons;
        o->layout = (vl_hid_layout_kind)dv->kind;
        summarize(dv, o->controls, sizeof o->controls);
    }
    free(dv);
    hid_free_enumeration(all);
    return n;
}
