/* The events file parser: every field checked, every range said in the error. */
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "kiosk_events.h"
#include "vl_error.h"

#define MAX_FIELDS 4
#define LINE_MAX_BYTES 1024
#define T_MAX_MS 1e9

static int fail(char *err, size_t len, const char *name, int line, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static int fail(char *err, size_t len, const char *name, int line, const char *fmt, ...)
{
    char msg[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (err && len)
        snprintf(err, len, "%s:%d: %s", name, line, msg);
    return VL_ERR_FORMAT;
}

/* Splits on blanks; returns the field count, or MAX_FIELDS + 1 when there are more. */
static int split(char *s, char *f[MAX_FIELDS])
{
    int n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r')
            s++;
        if (!*s)
            return n;
        if (n == MAX_FIELDS)
            return MAX_FIELDS + 1;
        f[n++] = s;
        while (*s && *s != ' ' && *s != '\t' && *s != '\r')
            s++;
        if (*s)
            *s++ = 0;
    }
}

static int parse_time(const char *s, double *ms)
{
    char *end;
    errno = 0;
    if (!(*s >= '0' && *s <= '9'))
        return -1;
    double v = strtod(s, &end);
    if (*end || errno || !(v >= 0 && v <= T_MAX_MS))
        return -1;
    *ms = v;
    return 0;
}

static int parse_ulong(const char *s, unsigned long max, unsigned long *out)
{
    char *end;
    errno = 0;
    if (!(*s >= '0' && *s <= '9'))
        return -1;
    unsigned long v = strtoul(s, &end, 10);
    if (*end || errno || v > max)
        return -1;
    *out = v;
    return 0;
}

static int parse_line(char *line, vl_knob_event *e, char *why, size_t why_len)
{
    char *f[MAX_FIELDS];
    int n = split(line, f);
    double t_ms;
    memset(e, 0, sizeof *e);
    if (n < 3 || n > 4) {
        snprintf(why, why_len,
                 "expected 'T_MS KNOB DELTA' or 'T_MS button KNOB[.B] press|release'");
        return -1;
    }
    if (parse_time(f[0], &t_ms)) {
        snprintf(why, why_len, "time '%.40s' is not a number of milliseconds in 0..1e9", f[0]);
        return -1;
    }
    e->time_us = (uint64_t)(t_ms * 1000 + 0.5);
    if (n == 4) {
        if (strcmp(f[1], "button") || (strcmp(f[3], "press") && strcmp(f[3], "release"))) {
            snprintf(why, why_len, "expected 'T_MS button KNOB[.B] press|release'");
            return -1;
        }
        unsigned long knob, button = 0;
        char *dot = strchr(f[2], '.');
        if (dot)
            *dot = 0;
        if (parse_ulong(f[2], 65535, &knob) || (dot && parse_ulong(dot + 1, 255, &button))) {
            snprintf(why, why_len, "button: expected KNOB (0..65535) or KNOB.B (B 0..255)");
            return -1;
        }
        e->knob = (uint16_t)knob;
        e->button = (uint8_t)button;
        e->kind = !strcmp(f[3], "press") ? VL_KNOB_PRESS : VL_KNOB_RELEASE;
        return 0;
    }
    unsigned long knob;
    if (parse_ulong(f[1], 65535, &knob)) {
        snprintf(why, why_len, "knob '%.40s' is not an integer in 0..65535", f[1]);
        return -1;
    }
    const char *d = f[2];
    char *end;
    errno = 0;
    long delta = strtol(d, &end, 10);
    if (!((*d >= '0' && *d <= '9') || ((*d == '-' || *d == '+') && d[1] >= '0' && d[1] <= '9')) ||
        *end) {
        snprintf(why, why_len, "delta '%.40s' is not an integer", d);
        return -1;
    }
    if (errno == ERANGE || delta < INT_MIN || delta > INT_MAX) {
        snprintf(why, why_len, "delta '%.40s' is outside the int range %d..%d", d, INT_MIN,
                 INT_MAX);
        return -1;
    }
    e->knob = (uint16_t)knob;
    e->delta = (int32_t)delta;
    e->kind = VL_KNOB_TURN;
    return 0;
}

int vl_event_script_parse(vl_event_script *script, const char *text, size_t len, const char *name,
                          char *err, size_t err_len)
{
    script->ev = NULL;
    script->n = 0;
    size_t cap = 0;
    int lineno = 0, rc = VL_OK;
    char line[LINE_MAX_BYTES + 1], why[200];
    for (size_t i = 0; i < len;) {
        size_t j = i;
        while (j < len && text[j] != '\n')
            j++;
        lineno++;
        size_t n = j - i;
        i = j + 1;
        if (n > LINE_MAX_BYTES) {
            rc = fail(err, err_len, name, lineno, "line longer than %d bytes", LINE_MAX_BYTES);
            break;
        }
        memcpy(line, text + j - n, n);
        line[n] = 0;
        if (memchr(line, 0, n)) {
            rc = fail(err, err_len, name, lineno, "NUL byte");
            break;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        if (strspn(line, " \t\r") == strlen(line))
            continue;
        vl_knob_event e;
        if (parse_line(line, &e, why, sizeof why)) {
            rc = fail(err, err_len, name, lineno, "%s", why);
            break;
        }
        if (script->n && e.time_us < script->ev[script->n - 1].time_us) {
            rc = fail(err, err_len, name, lineno, "times must not go backwards");
            break;
        }
        if (script->n == cap) {
            size_t ncap = cap ? 2 * cap : 64;
            vl_knob_event *ne = realloc(script->ev, ncap * sizeof *ne);
            if (!ne) {
                rc = fail(err, err_len, name, lineno, "out of memory");
                rc = VL_ERR_NOMEM;
                break;
            }
            script->ev = ne;
            cap = ncap;
        }
        script->ev[script->n++] = e;
    }
    if (rc)
        vl_event_script_free(script);
    return rc;
}

void vl_event_script_free(vl_event_script *script)
{
    free(script->ev);
    script->ev = NULL;
    script->n = 0;
}
