/* HID report descriptors parsed into controls, and input reports decoded into knob events. */
#include <string.h>
#include "knob.h"
#include "vl_error.h"

#define VL_HID_BUTTON_IDS 256u /* Button 1..256 are buttons 0..255 */

#define LOCAL_MAX 1024 /* usages one main item may list (a consumer range is ~900) */
#define PUSH_MAX 8

typedef struct {
    uint32_t usage_page;
    int64_t logical_min, logical_max;
    int logical_max_raw_size;
    uint32_t logical_max_raw;
    uint32_t report_size, report_count, report_id;
} hid_globals;

typedef struct {
    hid_globals g;
    hid_globals stack[PUSH_MAX];
    int n_stack;
    uint32_t usages[LOCAL_MAX];
    uint32_t n_usages;
    uint32_t usage_min, usage_max;
    int has_min, has_max;
    uint32_t coll_usage[VL_HID_MAX_COLLECTIONS];
    uint8_t coll_type[VL_HID_MAX_COLLECTIONS];
    int depth;
} hid_parser;

static uint32_t item_unsigned(const uint8_t *p, int n)
{
    uint32_t v = 0;
    for (int i = 0; i < n; i++)
        v |= (uint32_t)p[i] << (8 * i);
    return v;
}

static int64_t item_signed(const uint8_t *p, int n)
{
    uint32_t v = item_unsigned(p, n);
    if (n == 1)
        return (int8_t)v;
    if (n == 2)
        return (int16_t)v;
    if (n == 4)
        return (int32_t)v;
    return 0;
}

/* A 1- or 2-byte usage takes the current page; a 4-byte one carries its own. */
static uint32_t full_usage(const hid_parser *ps, uint32_t v, int n)
{
    return n == 4 ? v : VL_HID_USAGE(ps->g.usage_page, v & 0xffffu);
}

static void add_usage(hid_parser *ps, uint32_t u)
{
    if (ps->n_usages < LOCAL_MAX)
        ps->usages[ps->n_usages++] = u;
}

static void add_range(hid_parser *ps)
{
    if (!ps->has_min || !ps->has_max)
        return;
    uint32_t lo = ps->usage_min, hi = ps->usage_max;
    /* A 2-byte maximum after a 4-byte minimum stays on the minimum's page. */
    if (VL_HID_PAGE(hi) != VL_HID_PAGE(lo))
        hi = (lo & 0xffff0000u) | (hi & 0xffffu);
    for (uint32_t u = lo; u <= hi && ps->n_usages < LOCAL_MAX; u++) {
        add_usage(ps, u);
        if (u == 0xffffffffu)
            break;
    }
    ps->has_min = ps->has_max = 0;
}

static void clear_locals(hid_parser *ps)
{
    ps->n_usages = 0;
    ps->has_min = ps->has_max = 0;
}

static uint32_t current_application(const hid_parser *ps)
{
    for (int i = 0; i < ps->depth; i++)
        if (ps->coll_type[i] == 1)
            return ps->coll_usage[i];
    return ps->depth > 0 ? ps->coll_usage[0] : 0;
}

/* Linux reads Logical Maximum as unsigned when the minimum is not negative. */
static void resolve_logical(const hid_globals *g, int64_t *lmin, int64_t *lmax)
{
    *lmin = g->logical_min;
    *lmax = g->logical_max;
    if (g->logical_min >= 0 && g->logical_max_raw_size > 0)
        *lmax = g->logical_max_raw;
}

static int32_t clamp32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}

static int main_input(vl_hid_desc *d, hid_parser *ps, uint32_t flags)
{
    add_range(ps);
    uint32_t id = ps->g.report_id, size = ps->g.report_size, count = ps->g.report_count;
    if (size > 255 || count > 65535 || size * count > (1u << 20))
        return VL_ERR_FORMAT;
    uint64_t start = (uint64_t)d->input_bits[id] + (d->uses_report_ids ? 8 : 0);
    if ((uint64_t)d->input_bits[id] + size * count > (1u << 20))
        return VL_ERR_FORMAT;
    d->input_bits[id] += size * count;
    if (size == 0 || count == 0 || (flags & VL_HID_IN_CONSTANT))
        return VL_OK; /* padding */
    int64_t lmin, lmax;
    resolve_logical(&ps->g, &lmin, &lmax);
    uint32_t app = current_application(ps);
    if (flags & VL_HID_IN_VARIABLE) {
        for (uint32_t i = 0; i < count; i++) {
            uint32_t u = ps->n_usages == 0 ? 0
                                           : ps->usages[i < ps->n_usages ? i : ps->n_usages - 1];
            if (u == 0 || size > 32)
                continue; /* nothing to name it by, or too wide to be a knob */
            if (d->n_controls >= VL_HID_MAX_CONTROLS) {
                d->dropped++;
                continue;
            }
            vl_hid_control *c = &d->controls[d->n_controls++];
            c->usage = u;
            c->application = app;
            c->bit_offset = (uint32_t)(start + (uint64_t)i * size);
            c->bit_size = (uint8_t)size;
            c->report_id = (uint8_t)id;
            c->flags = (uint8_t)(flags & 0x07u);
            c->logical_min = clamp32(lmin);
            c->logical_max = clamp32(lmax);
        }
        return VL_OK;
    }
    if (size > 32 || ps->n_usages == 0)
        return VL_OK;
    if (d->n_arrays >= VL_HID_MAX_ARRAYS || d->n_pool + ps->n_usages > VL_HID_MAX_POOL) {
        d->dropped++;
        return VL_OK;
    }
    vl_hid_array *a = &d->arrays[d->n_arrays++];
    a->application = app;
    a->bit_offset = (uint32_t)start;
    a->bit_size = (uint8_t)size;
    a->count = (uint8_t)(count > 255 ? 255 : count);
    a->report_id = (uint8_t)id;
    a->logical_min = clamp32(lmin);
    a->logical_max = clamp32(lmax);
    a->usage_first = d->n_pool;
    a->n_usages = ps->n_usages;
    memcpy(&d->pool[d->n_pool], ps->usages, ps->n_usages * sizeof ps->usages[0]);
    d->n_pool += ps->n_usages;
    return VL_OK;
}

static int do_main(vl_hid_desc *d, hid_parser *ps, int tag, uint32_t v)
{
    int rc = VL_OK;
    switch (tag) {
    case 0x8: /* Input */
        rc = main_input(d, ps, v);
        break;
    case 0xa: /* Collection */
        add_range(ps);
        if (ps->depth >= VL_HID_MAX_COLLECTIONS)
            return VL_ERR_FORMAT;
        ps->coll_usage[ps->depth] = ps->n_usages ? ps->usages[0] : 0;
        ps->coll_type[ps->depth] = (uint8_t)v;
        if (ps->depth == 0 && d->n_applications < VL_HID_MAX_COLLECTIONS)
            d->applications[d->n_applications++] = ps->coll_usage[0];
        ps->depth++;
        break;
    case 0xc: /* End Collection */
        if (ps->depth == 0)
            return VL_ERR_FORMAT;
        ps->depth--;
        break;
    default: /* Output, Feature: they lay out other reports */
        break;
    }
    clear_locals(ps);
    return rc;
}

static int do_global(vl_hid_desc *d, hid_parser *ps, int tag, const uint8_t *p, int n)
{
    uint32_t u = item_unsigned(p, n);
    hid_globals *g = &ps->g;
    switch (tag) {
    case 0x0:
        g->usage_page = u & 0xffffu;
        break;
    case 0x1:
        g->logical_min = item_signed(p, n);
        break;
    case 0x2:
        g->logical_max = item_signed(p, n);
        g->logical_max_raw = u;
        g->logical_max_raw_size = n;
        break;
    case 0x7:
        g->report_size = u;
        break;
    case 0x8:
        if (u == 0 || u > 255)
            return VL_ERR_FORMAT;
        g->report_id = u;
        d->uses_report_ids = 1;
        break;
    case 0x9:
        g->report_count = u;
        break;
    case 0xa:
        if (ps->n_stack >= PUSH_MAX)
            return VL_ERR_FORMAT;
        ps->stack[ps->n_stack++] = *g;
        break;
    case 0xb:
        if (ps->n_stack == 0)
            return VL_ERR_FORMAT;
        *g = ps->stack[--ps->n_stack];
        break;
    default:
        break; /* physical range, units: not needed for knobs */
    }
    return VL_OK;
}

static void do_local(hid_parser *ps, int tag, const uint8_t *p, int n)
{
    uint32_t u = item_unsigned(p, n);
    switch (tag) {
    case 0x0:
        add_usage(ps, full_usage(ps, u, n));
        break;
    case 0x1:
        ps->usage_min = full_usage(ps, u, n);
        ps->has_min = 1;
        add_range(ps);
        break;
    case 0x2:
        ps->usage_max = full_usage(ps, u, n);
        ps->has_max = 1;
        add_range(ps);
        break;
    default:
        break;
    }
}

int vl_hid_desc_parse(vl_hid_desc *d, const uint8_t *bytes, size_t len)
{
    hid_parser parser; /* ~5 KiB of stack */
    hid_parser *ps = &parser;
    memset(d, 0, sizeof *d);
    memset(ps, 0, sizeof *ps);
    size_t i = 0;
    while (i < len) {
        uint8_t prefix = bytes[i++];
        if (prefix == 0xfe) { /* long item: skipped, as no device we know uses one */
            if (i + 2 > len || i + 2 + bytes[i] > len)
                return VL_ERR_FORMAT;
            i += 2 + bytes[i];
            continue;
        }
        int n = prefix & 3;
        if (n == 3)
            n = 4;
        if (i + (size_t)n > len)
            return VL_ERR_FORMAT;
        const uint8_t *p = bytes + i;
        i += (size_t)n;
        int type = (prefix >> 2) & 3, tag = prefix >> 4, rc = VL_OK;
        if (type == 0)
            rc = do_main(d, ps, tag, item_unsigned(p, n));
        else if (type == 1)
            rc = do_global(d, ps, tag, p, n);
        else if (type == 2)
            do_local(ps, tag, p, n);
        if (rc)
            return rc;
    }
    return ps->depth == 0 ? VL_OK : VL_ERR_FORMAT;
}

uint32_t vl_hid_desc_report_bytes(const vl_hid_desc *d, uint8_t id)
{
    return (d->input_bits[id] + 7) / 8 + (d->uses_report_ids ? 1u : 0u);
}

int32_t vl_hid_extract(const uint8_t *rep, size_t len, uint32_t bit_offset, uint32_t bit_size,
                       int is_signed)
{
    if (bit_size == 0 || bit_size > 32 || (uint64_t)bit_offset + bit_size > (uint64_t)len * 8)
        return 0;
    uint64_t v = 0;
    uint32_t first = bit_offset / 8, last = (bit_offset + bit_size - 1) / 8;
    for (uint32_t b = first; b <= last; b++)
        v |= (uint64_t)rep[b] << (8 * (b - first));
    v >>= bit_offset % 8;
    v &= bit_size == 32 ? 0xffffffffu : ((1ull << bit_size) - 1);
    if (is_signed && bit_size < 32 && (v >> (bit_size - 1)) & 1)
        v |= ~((1ull << bit_size) - 1);
    return (int32_t)(uint32_t)v;
}

int vl_hid_desc_has_usage(const vl_hid_desc *d, uint32_t usage)
{
    for (uint32_t i = 0; i < d->n_applications; i++)
        if (d->applications[i] == usage)
            return 1;
    for (uint32_t i = 0; i < d->n_controls; i++)
        if (d->controls[i].usage == usage || d->controls[i].application == usage)
            return 1;
    for (uint32_t i = 0; i < d->n_pool; i++)
        if (d->pool[i] == usage)
            return 1;
    return 0;
}

/* ---- device layouts --------------------------------------------------------------- */

const char *vl_hid_layout_name(vl_hid_layout_kind k)
{
    switch (k) {
    case VL_HID_LAYOUT_GENERIC:
        return "descriptor";
    case VL_HID_LAYOUT_POWERMATE:
        return "powermate";
    case VL_HID_LAYOUT_SHUTTLE:
        return "shuttle";
    }
    return "?";
}

const char *vl_hid_usage_name(uint32_t usage)
{
    switch (usage) {
    case VL_HID_GD_DIAL:
        return "Dial";
    case VL_HID_GD_WHEEL:
        return "Wheel";
    case VL_HID_CC_VOLUME:
        return "Volume";
    case VL_HID_CC_VOL_UP:
        return "Volume Increment";
    case VL_HID_CC_VOL_DOWN:
        return "Volume Decrement";
    case VL_HID_CC_AC_PAN:
        return "AC Pan";
    case VL_HID_USAGE(0x01, 0x02):
        return "Mouse";
    case VL_HID_USAGE(0x01, 0x06):
        return "Keyboard";
    case VL_HID_USAGE(0x01, 0x0e):
        return "System Multi-Axis Controller";
    case VL_HID_USAGE(0x0c, 0x01):
        return "Consumer Control";
    case VL_HID_USAGE(0x0d, 0x02):
        return "Pen";
    }
    return NULL;
}

typedef struct {
    uint16_t vid, pid;
    uint8_t keys[4];
    uint8_t n_keys;
    int8_t delta;
    uint8_t button;
} chord_rule;

/* Keys as the devices send them (sample_input_reports.txt); 0xe0 LeftCtrl, 0xe2 LeftAlt. */
static const chord_rule chord_rules[] = {
    /* XP-Pen ACK05: its wheel arrives as LeftCtrl + Keypad Plus / Minus. */
    {0x28bd, 0x0202, {0xe0, 0x57}, 2, +1, 0},
    {0x28bd, 0x0202, {0xe0, 0x56}, 2, -1, 0},
    {0x28bd, 0x0202, {0xe0, 0x12}, 2, 0, 1}, /* button 1: LeftCtrl + o */
    {0x28bd, 0x0202, {0x3e}, 1, 0, 3},       /* button 3: F5 */
    /* Huion Inspiroy Dial 2: the pad buttons arrive as keys on report 3. */
    {0x256c, 0x0060, {0x05}, 1, 0, 1},
    {0x256c, 0x0060, {0x08}, 1, 0, 2},
    {0x256c, 0x0060, {0x0c}, 1, 0, 3},
    {0x256c, 0x0060, {0xe0, 0x16}, 2, 0, 4},
    {0x256c, 0x0060, {0x2c}, 1, 0, 5},
    {0x256c, 0x0060, {0xe0, 0xe2, 0x1d}, 3, 0, 6},
};

/* Relative data declared 0..2^n-1 is a two's complement delta in every device seen. */
static int relative_signed(const vl_hid_control *c)
{
    if (c->logical_min < 0)
        return 1;
    return c->bit_size > 1 && c->bit_size < 32 && c->logical_min == 0 &&
           (uint32_t)c->logical_max == (1u << c->bit_size) - 1;
}

static void add_rotary(vl_hid_dev *dv, uint8_t kind, uint32_t control)
{
    if (dv->n_rotaries >= VL_HID_MAX_ROTARIES)
        return;
    vl_hid_rotary *r = &dv->rot[dv->n_rotaries];
    memset(r, 0, sizeof *r);
    r->kind = kind;
    r->knob = dv->n_rotaries;
    r->control = control;
    if (kind == VL_HID_ROT_RELATIVE)
        r->is_signed = (uint8_t)relative_signed(&dv->desc.controls[control]);
    else if (kind == VL_HID_ROT_ABSOLUTE)
        r->is_signed = dv->desc.controls[control].logical_min < 0;
    dv->n_rotaries++;
}

/* Dials first, then wheels, volume, pan: knob 0 is the device's main dial. */
static void find_rotaries(vl_hid_dev *dv)
{
    static const uint32_t order[] = {VL_HID_GD_DIAL, VL_HID_GD_WHEEL, VL_HID_CC_VOLUME,
                                     VL_HID_CC_AC_PAN};
    const vl_hid_desc *d = &dv->desc;
    for (size_t k = 0; k < sizeof order / sizeof order[0]; k++)
        for (uint32_t i = 0; i < d->n_controls; i++) {
            const vl_hid_control *c = &d->controls[i];
            if (c->usage != order[k] || !(c->flags & VL_HID_IN_VARIABLE))
                continue;
            if (c->flags & VL_HID_IN_RELATIVE)
                add_rotary(dv, VL_HID_ROT_RELATIVE, i);
            else if (c->usage == VL_HID_GD_DIAL || c->usage == VL_HID_GD_WHEEL)
                add_rotary(dv, VL_HID_ROT_ABSOLUTE, i);
        }
    if (vl_hid_desc_has_usage(d, VL_HID_CC_VOL_UP) || vl_hid_desc_has_usage(d, VL_HID_CC_VOL_DOWN))
        add_rotary(dv, VL_HID_ROT_UPDOWN, 0);
}

static uint32_t count_buttons(const vl_hid_desc *d)
{
    uint32_t n = 0;
    for (uint32_t i = 0; i < d->n_controls; i++)
        n += VL_HID_PAGE(d->controls[i].usage) == VL_HID_PAGE_BUTTON;
    for (uint32_t i = 0; i < d->n_arrays; i++)
        for (uint32_t j = 0; j < d->arrays[i].n_usages; j++)
            n += VL_HID_PAGE(d->pool[d->arrays[i].usage_first + j]) == VL_HID_PAGE_BUTTON;
    return n;
}

static int has_keyboard(const vl_hid_desc *d)
{
    for (uint32_t i = 0; i < d->n_controls; i++)
        if (VL_HID_PAGE(d->controls[i].usage) == VL_HID_PAGE_KEYBOARD)
            return 1;
    for (uint32_t i = 0; i < d->n_arrays; i++)
        if (d->arrays[i].n_usages &&
            VL_HID_PAGE(d->pool[d->arrays[i].usage_first]) == VL_HID_PAGE_KEYBOARD)
            return 1;
    return 0;
}

int vl_hid_dev_init(vl_hid_dev *dv, uint16_t vid, uint16_t pid, const uint8_t *desc, size_t len)
{
    memset(dv, 0, offsetof(vl_hid_dev, desc));
    dv->vid = vid;
    dv->pid = pid;
    dv->layout_last = -1;
    if (vid == 0x077d && (pid == 0x0410 || pid == 0x04aa)) {
        memset(&dv->desc, 0, sizeof dv->desc);
        dv->kind = VL_HID_LAYOUT_POWERMATE;
        dv->n_knobs = 1;
        dv->n_buttons = 1;
        return 1;
    }
    if (vid == 0x0b33 && (pid == 0x0010 || pid == 0x0020 || pid == 0x0030)) {
        memset(&dv->desc, 0, sizeof dv->desc);
        dv->kind = VL_HID_LAYOUT_SHUTTLE;
        dv->n_knobs = 1;
        dv->n_buttons = pid == 0x0020 ? 5 : 15;
        return 1;
    }
    dv->kind = VL_HID_LAYOUT_GENERIC;
    if (vl_hid_desc_parse(&dv->desc, desc, len) != VL_OK) {
        memset(&dv->desc, 0, sizeof dv->desc);
        return 0;
    }
    find_rotaries(dv);
    dv->n_knobs = dv->n_rotaries;
    dv->n_buttons = count_buttons(&dv->desc);
    if (has_keyboard(&dv->desc))
        for (size_t i = 0; i < sizeof chord_rules / sizeof chord_rules[0]; i++) {
            const chord_rule *r = &chord_rules[i];
            if (r->vid != vid || r->pid != pid || dv->n_chords >= VL_HID_MAX_CHORDS)
                continue;
            vl_hid_chord *c = &dv->chords[dv->n_chords++];
            memcpy(c->keys, r->keys, sizeof c->keys);
            c->n_keys = r->n_keys;
            c->delta = r->delta;
            c->knob = 0;
            c->button = r->button;
            if (r->delta && dv->n_knobs == 0)
                dv->n_knobs = 1;
            if (!r->delta)
                dv->n_buttons++;
        }
    return dv->n_knobs;
}

/* ---- decoding ---------------------------------------------------------------------- */

static int push_event(vl_knob_event *ev, int n, int max, uint64_t t, uint16_t knob,
                      vl_knob_kind kind, int32_t delta, uint32_t button)
{
    if (n >= max)
        return n;
    ev[n].time_us = t;
    ev[n].knob = knob;
    ev[n].kind = (uint8_t)kind;
    ev[n].delta = delta;
    ev[n].button = (uint8_t)(button > 255 ? 255 : button);
    return n + 1;
}

static int usage_tracked(uint32_t u)
{
    uint16_t page = VL_HID_PAGE(u), id = VL_HID_ID(u);
    if (page == VL_HID_PAGE_BUTTON)
        return id != 0 && id <= VL_HID_BUTTON_IDS; /* each its own button number */
    if (page == VL_HID_PAGE_KEYBOARD)
        return id > 3; /* 0 none, 1-3 error codes (roll-over) */
    return u == VL_HID_CC_VOL_UP || u == VL_HID_CC_VOL_DOWN;
}

static int fits(uint32_t bit_offset, uint32_t bits, size_t len)
{
    return (uint64_t)bit_offset + bits <= (uint64_t)len * 8;
}

/* The button-like usages a report says are held. */
static uint32_t report_active(const vl_hid_desc *d, uint8_t id, const uint8_t *rep, size_t len,
                              uint32_t *out, uint32_t max)
{
    uint32_t n = 0;
    for (uint32_t i = 0; i < d->n_controls && n < max; i++) {
        const vl_hid_control *c = &d->controls[i];
        if (c->report_id != id || (c->flags & VL_HID_IN_RELATIVE) || !usage_tracked(c->usage) ||
            !fits(c->bit_offset, c->bit_size, len))
            continue;
        if (vl_hid_extract(rep, len, c->bit_offset, c->bit_size, c->logical_min < 0) != 0)
            out[n++] = c->usage;
    }
    for (uint32_t i = 0; i < d->n_arrays; i++) {
        const vl_hid_array *a = &d->arrays[i];
        if (a->report_id != id)
            continue;
        for (uint32_t s = 0; s < a->count && n < max; s++) {
            uint32_t off = a->bit_offset + s * a->bit_size;
            if (!fits(off, a->bit_size, len))
                break;
            int64_t v = vl_hid_extract(rep, len, off, a->bit_size, a->logical_min < 0);
            int64_t idx = v - a->logical_min;
            if (v < a->logical_min || v > a->logical_max || idx >= a->n_usages)
                continue;
            uint32_t u = d->pool[a->usage_first + (uint32_t)idx];
            int dup = 0;
            for (uint32_t k = 0; k < n; k++)
                dup |= out[k] == u;
            if (usage_tracked(u) && !dup)
                out[n++] = u;
        }
    }
    return n;
}

static int contains(const uint32_t *set, uint32_t n, uint32_t u)
{
    for (uint32_t i = 0; i < n; i++)
        if (set[i] == u)
            return 1;
    return 0;
}

static int usage_edge(vl_hid_dev *dv, uint32_t u, int pressed, vl_knob_event *ev, int n, int max,
                      uint64_t t, uint16_t base)
{
    if (VL_HID_PAGE(u) == VL_HID_PAGE_BUTTON)
        return push_event(ev, n, max, t, base, pressed ? VL_KNOB_PRESS : VL_KNOB_RELEASE, 0,
                          VL_HID_ID(u) - 1u);
    if (pressed && (u == VL_HID_CC_VOL_UP || u == VL_HID_CC_VOL_DOWN))
        for (uint32_t r = 0; r < dv->n_rotaries; r++)
            if (dv->rot[r].kind == VL_HID_ROT_UPDOWN)
                return push_event(ev, n, max, t, (uint16_t)(base + dv->rot[r].knob), VL_KNOB_TURN,
                                  u == VL_HID_CC_VOL_UP ? 1 : -1, 0);
    return n;
}

static int decode_chords(vl_hid_dev *dv, vl_knob_event *ev, int n, int max, uint64_t t,
                         uint16_t base)
{
    for (uint32_t i = 0; i < dv->n_chords; i++) {
        const vl_hid_chord *c = &dv->chords[i];
        int held = 1;
        for (uint32_t k = 0; k < c->n_keys; k++)
            held &= contains(dv->active, dv->n_active,
                             VL_HID_USAGE(VL_HID_PAGE_KEYBOARD, c->keys[k]));
        int was = (dv->chord_held >> i) & 1;
        if (held == was)
            continue;
        dv->chord_held ^= 1u << i;
        if (c->delta && held)
            n = push_event(ev, n, max, t, (uint16_t)(base + c->knob), VL_KNOB_TURN, c->delta, 0);
        else if (!c->delta)
            n = push_event(ev, n, max, t, (uint16_t)(base + c->knob),
                           held ? VL_KNOB_PRESS : VL_KNOB_RELEASE, 0, c->button);
    }
    return n;
}

static int decode_rotaries(vl_hid_dev *dv, uint8_t id, const uint8_t *rep, size_t len,
                           vl_knob_event *ev, int n, int max, uint64_t t, uint16_t base)
{
    for (uint32_t r = 0; r < dv->n_rotaries; r++) {
        vl_hid_rotary *ro = &dv->rot[r];
        if (ro->kind == VL_HID_ROT_UPDOWN)
            continue;
        const vl_hid_control *c = &dv->desc.controls[ro->control];
        if (c->report_id != id || !fits(c->bit_offset, c->bit_size, len))
            continue;
        int32_t v = vl_hid_extract(rep, len, c->bit_offset, c->bit_size, ro->is_signed);
        int64_t delta = v;
        if (ro->kind == VL_HID_ROT_ABSOLUTE) {
            int64_t range = (int64_t)c->logical_max - c->logical_min + 1;
            delta = ro->valid ? (int64_t)v - ro->last : 0;
            if (range > 1) {
                if (delta > range / 2)
                    delta -= range;
                if (delta < -range / 2)
                    delta += range;
            }
            ro->last = v;
            ro->valid = 1;
        }
        if (delta)
            n = push_event(ev, n, max, t, (uint16_t)(base + ro->knob), VL_KNOB_TURN, (int32_t)delta,
                           0);
    }
    return n;
}

static int decode_generic(vl_hid_dev *dv, const uint8_t *rep, size_t len, uint64_t t, uint16_t base,
                          vl_knob_event *ev, int max)
{
    const vl_hid_desc *d = &dv->desc;
    if (len == 0 || (d->uses_report_ids && d->input_bits[rep[0]] == 0))
        return 0; /* a report the descriptor does not declare */
    uint8_t id = d->uses_report_ids ? rep[0] : 0;
    int n = decode_rotaries(dv, id, rep, len, ev, 0, max, t, base);

    uint32_t now[VL_HID_MAX_ACTIVE];
    uint32_t n_now = report_active(d, id, rep, len, now, VL_HID_MAX_ACTIVE);
    /* Releases: usages this report carried before and no longer does. */
    uint32_t kept = 0;
    for (uint32_t i = 0; i < dv->n_active; i++) {
        if (dv->active_report[i] == id && !contains(now, n_now, dv->active[i])) {
            n = usage_edge(dv, dv->active[i], 0, ev, n, max, t, base);
            continue;
        }
        dv->active[kept] = dv->active[i];
        dv->active_report[kept++] = dv->active_report[i];
    }
    dv->n_active = kept;
    for (uint32_t i = 0; i < n_now; i++) {
        /* a press that cannot be remembered is not reported: its release could not be */
        if (contains(dv->active, dv->n_active, now[i]) || dv->n_active >= VL_HID_MAX_ACTIVE)
            continue;
        n = usage_edge(dv, now[i], 1, ev, n, max, t, base);
        dv->active[dv->n_active] = now[i];
        dv->active_report[dv->n_active++] = id;
    }
    if (dv->n_chords)
        n = decode_chords(dv, ev, n, max, t, base);
    return n;
}

static int button_bits(vl_hid_dev *dv, uint32_t bits, const uint8_t *map, uint32_t n_map,
                       vl_knob_event *ev, int n, int max, uint64_t t, uint16_t base)
{
    uint32_t changed = bits ^ dv->layout_buttons;
    for (uint32_t b = 0; b < n_map; b++)
        if (changed & (1u << map[b]))
            n = push_event(ev, n, max, t, base,
                           (bits >> map[b]) & 1 ? VL_KNOB_PRESS : VL_KNOB_RELEASE, 0, b);
    dv->layout_buttons = bits;
    return n;
}

int vl_hid_dev_decode(vl_hid_dev *dv, const uint8_t *rep, size_t len, uint64_t t_us,
                      uint16_t knob_base, vl_knob_event *ev, int max)
{
    static const uint8_t one[] = {0};
    static const uint8_t xpress[] = {4, 5, 6, 7, 8};
    static const uint8_t pro[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14};
    int n = 0;
    switch (dv->kind) {
    case VL_HID_LAYOUT_POWERMATE:
        if (len < 2)
            return 0;
        if ((int8_t)rep[1])
            n = push_event(ev, n, max, t_us, knob_base, VL_KNOB_TURN, (int8_t)rep[1], 0);
        return button_bits(dv, rep[0] & 1u, one, 1, ev, n, max, t_us, knob_base);
    case VL_HID_LAYOUT_SHUTTLE: {
        if (len < 5)
            return 0;
        /* The jog byte is a position; the step between reports wraps at 256. */
        if (dv->layout_last >= 0 && (int8_t)(rep[1] - dv->layout_last))
            n = push_event(ev, n, max, t_us, knob_base, VL_KNOB_TURN,
                           (int8_t)(rep[1] - dv->layout_last), 0);
        dv->layout_last = rep[1];
        uint32_t bits = rep[3] | (uint32_t)rep[4] << 8;
        if (dv->pid == 0x0020)
            return button_bits(dv, bits, xpress, sizeof xpress, ev, n, max, t_us, knob_base);
        return button_bits(dv, bits, pro, sizeof pro, ev, n, max, t_us, knob_base);
    }
    default:
        return decode_generic(dv, rep, len, t_us, knob_base, ev, max);
    }
}

const char *vl_knob_kind_name(vl_knob_kind k)
{
    switch (k) {
    case VL_KNOB_TURN:
        return "turn";
    case VL_KNOB_PRESS:
        return "press";
    case VL_KNOB_RELEASE:
        return "release";
    }
    return "?";
}
