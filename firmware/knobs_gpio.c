/* GPIO rotary encoders through libgpiod v1: A, B and a push button requested for both-edge
 * events; the decoder is fed the line levels read after each batch of edges. */
#define _DEFAULT_SOURCE
#include <gpiod.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "knobs_dev.h"
#include "vl_error.h"

#define EVENTS_PER_READ 16 /* the kernel's per-line event fifo holds 16 */

typedef struct {
    vl_knob_encoder cfg;
    struct gpiod_chip *chip;
    struct gpiod_line *a, *b, *button;
    struct gpiod_line_bulk bulk;
    vl_quad quad;
    vl_debounce debounce;
    uint8_t released_level;  /* the button's level when not pressed */
    uint64_t button_edge_us; /* kernel time of the button's last edge */
} encoder;

struct vl_knobs_gpio {
    encoder enc[VL_KNOB_MAX_ENCODERS];
    int n_enc;
    vl_knobs_gpio_trace_fn trace;
    void *trace_ctx;
};

static void release(encoder *e)
{
    if (e->chip) {
        if (e->a)
            gpiod_line_release_bulk(&e->bulk);
        gpiod_chip_close(e->chip);
    }
    memset(e, 0, sizeof *e);
}

static int open_encoder(encoder *e, const vl_knob_encoder *cfg, char *err, size_t err_len)
{
    memset(e, 0, sizeof *e);
    e->cfg = *cfg;
    e->chip = gpiod_chip_open_lookup(cfg->chip);
    if (!e->chip)
        e->chip = gpiod_chip_open_by_label(cfg->chip);
    if (!e->chip) {
        snprintf(err, err_len, "gpio chip '%s' not found", cfg->chip);
        return VL_ERR_NO_DEVICE;
    }
    unsigned offsets[3] = {(unsigned)cfg->line_a, (unsigned)cfg->line_b,
                           (unsigned)cfg->line_button};
    unsigned n = cfg->line_button >= 0 ? 3 : 2;
    if (gpiod_chip_get_lines(e->chip, offsets, n, &e->bulk)) {
        snprintf(err, err_len, "%s: lines %d,%d%s%d: no such line", cfg->chip, cfg->line_a,
                 cfg->line_b, n == 3 ? "," : "", n == 3 ? cfg->line_button : 0);
        goto fail_chip;
    }
    if (gpiod_line_request_bulk_both_edges_events(&e->bulk, "voxlum")) {
        snprintf(err, err_len, "%s: lines %d,%d: cannot request edge events (in use?)", cfg->chip,
                 cfg->line_a, cfg->line_b);
        goto fail_chip;
    }
    e->a = gpiod_line_bulk_get_line(&e->bulk, 0);
    e->b = gpiod_line_bulk_get_line(&e->bulk, 1);
    e->button = n == 3 ? gpiod_line_bulk_get_line(&e->bulk, 2) : NULL;
    int la = gpiod_line_get_value(e->a), lb = gpiod_line_get_value(e->b);
    if (la < 0 || lb < 0 || vl_quad_init(&e->quad, cfg->steps, (unsigned)la, (unsigned)lb)) {
        snprintf(err, err_len, "%s: cannot read lines %d,%d", cfg->chip, cfg->line_a, cfg->line_b);
        goto fail_lines;
    }
    if (e->button) {
        int lv = gpiod_line_get_value(e->button);
        vl_debounce_init(&e->debounce, lv > 0, cfg->debounce_us);
        /* Buttons are released when a program starts: auto takes that level as released. */
        e->released_level = cfg->button_active_low == VL_BUTTON_AUTO ? lv > 0
                            : cfg->button_active_low                 ? 1
                                                                     : 0;
    }
    return VL_OK;
fail_lines:
    gpiod_line_release_bulk(&e->bulk);
fail_chip:
    gpiod_chip_close(e->chip);
    e->chip = NULL;
    e->a = NULL;
    return VL_ERR_IO;
}

int vl_knobs_gpio_create(vl_knobs_gpio **out, const vl_knob_encoder *enc, int n_enc, char *err,
                         size_t err_len)
{
    *out = NULL;
    if (n_enc < 0 || n_enc > VL_KNOB_MAX_ENCODERS)
        return VL_ERR_ARG;
    vl_knobs_gpio *g = calloc(1, sizeof *g);
    if (!g)
        return VL_ERR_NOMEM;
    for (int i = 0; i < n_enc; i++) {
        int rc = open_encoder(&g->enc[i], &enc[i], err, err_len);
        if (rc) {
            vl_knobs_gpio_destroy(g);
            return rc;
        }
        g->n_enc++;
    }
    *out = g;
    return VL_OK;
}

void vl_knobs_gpio_destroy(vl_knobs_gpio *g)
{
    if (!g)
        return;
    for (int i = 0; i < g->n_enc; i++)
        release(&g->enc[i]);
    free(g);
}

void vl_knobs_gpio_set_trace(vl_knobs_gpio *g, vl_knobs_gpio_trace_fn fn, void *ctx)
{
    g->trace = fn;
    g->trace_ctx = ctx;
}

int vl_knobs_gpio_fds(const vl_knobs_gpio *g, int *fds, int max)
{
    int n = 0;
    for (int i = 0; i < g->n_enc; i++) {
        const encoder *e = &g->enc[i];
        struct gpiod_line *lines[3] = {e->a, e->b, e->button};
        for (int k = 0; k < 3 && n < max; k++)
            if (lines[k])
                fds[n++] = gpiod_line_event_get_fd(lines[k]);
    }
    return n;
}

/* Drains a line's events; returns the kernel time of the last (0 if none or on error). */
static uint64_t drain(struct gpiod_line *line)
{
    struct gpiod_line_event evs[EVENTS_PER_READ];
    uint64_t last = 0;
    for (;;) {
        struct pollfd p = {gpiod_line_event_get_fd(line), POLLIN, 0};
        if (poll(&p, 1, 0) != 1 || !(p.revents & POLLIN))
            return last;
        int k = gpiod_line_event_read_multiple(line, evs, EVENTS_PER_READ);
        if (k <= 0)
            return last;
        last = (uint64_t)evs[k - 1].ts.tv_sec * 1000000u + (uint64_t)evs[k - 1].ts.tv_nsec / 1000u;
        if (k < EVENTS_PER_READ)
            return last;
    }
}

static int push(vl_knob_event *ev, int n, int max, uint64_t t, uint16_t knob, vl_knob_kind kind,
                int32_t delta)
{
    if (n >= max)
        return n;
    ev[n].time_us = t;
    ev[n].knob = knob;
    ev[n].kind = (uint8_t)kind;
    ev[n].delta = delta;
    ev[n].button = 0;
    return n + 1;
}

static int poll_encoder(vl_knobs_gpio *g, int idx, uint64_t now_us, vl_knob_event *ev, int n,
                        int max, uint64_t *wait_us)
{
    encoder *e = &g->enc[idx];
    /* A and B: whatever edges came, the levels now are a true state of the encoder. */
    uint64_t ta = drain(e->a), tb = drain(e->b);
    if (ta || tb) {
        int la = gpiod_line_get_value(e->a), lb = gpiod_line_get_value(e->b);
        if (la >= 0 && lb >= 0) {
            if (g->trace)
                g->trace(g->trace_ctx, idx, (unsigned)la, (unsigned)lb);
            int d = vl_quad_feed(&e->quad, (unsigned)la, (unsigned)lb);
            if (d)
                n = push(ev, n, max, ta > tb ? ta : tb, e->cfg.knob, VL_KNOB_TURN,
                         e->cfg.invert ? -d : d);
        }
    }
    if (!e->button)
        return n;
    uint64_t tbtn = drain(e->button);
    if (tbtn) {
        e->button_edge_us = tbtn;
        vl_debounce_edge(&e->debounce, now_us);
    }
    uint64_t w;
    if (vl_debounce_due(&e->debounce, now_us, &w)) {
        int lv = gpiod_line_get_value(e->button);
        if (lv >= 0) {
            int s = vl_debounce_settle(&e->debounce, (unsigned)lv);
            int pressed = (s > 0 ? 1 : 0) != e->released_level;
            if (s)
                n = push(ev, n, max, e->button_edge_us, e->cfg.knob,
                         pressed ? VL_KNOB_PRESS : VL_KNOB_RELEASE, 0);
        }
    } else if (w && w < *wait_us) {
        *wait_us = w;
    }
    return n;
}

int vl_knobs_gpio_poll(vl_knobs_gpio *g, uint64_t now_us, vl_knob_event *ev, int max,
                       uint64_t *wait_us)
{
    uint64_t wait = UINT64_MAX;
    int n = 0;
    for (int i = 0; i < g->n_enc; i++)
        n = poll_encoder(g, i, now_us, ev, n, max, &wait);
    if (wait_us)
        *wait_us = wait;
    return n;
}

int vl_knobs_gpio_list(vl_knobs_gpio_chip *out, int max)
{
    struct gpiod_chip_iter *it = gpiod_chip_iter_new();
    struct gpiod_chip *chip;
    int n = 0;
    if (!it)
        return 0;
    gpiod_foreach_chip(it, chip)
    {
        if (n >= max)
            break;
        snprintf(out[n].name, sizeof out[n].name, "%s", gpiod_chip_name(chip));
        snprintf(out[n].label, sizeof out[n].label, "%s", gpiod_chip_label(chip));
        out[n].n_lines = gpiod_chip_num_lines(chip);
        n++;
    }
    gpiod_chip_iter_free(it);
    return n;
}
