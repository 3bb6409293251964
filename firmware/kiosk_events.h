/* The events file of the desktop simulation: timed knob events, one a line. */
#ifndef VL_KIOSK_EVENTS_H
#define VL_KIOSK_EVENTS_H

#include <stddef.h>
#include "knob.h"

/*
 * Lines (docs/kiosk.md), '#' to the end of a line is a comment, blank lines are skipped:
 *   T_MS KNOB DELTA                      a turn of DELTA detents (an int, sign optional)
 *   T_MS button KNOB[.B] press|release   a button
 * T_MS is milliseconds from the start (0 .. 1e9, decimals allowed, never going back),
 * KNOB 0..65535, B 0..255. Anything else is an error naming the line.
 */
typedef struct {
    vl_knob_event *ev;
    size_t n;
} vl_event_script;

/* Parses text (len bytes, any bytes); name is for messages. On error err gets
 * "NAME:LINE: problem" and the result is VL_ERR_FORMAT (or VL_ERR_NOMEM); nothing is
 * left allocated. On success free script->ev with vl_event_script_free. */
int vl_event_script_parse(vl_event_script *script, const char *text, size_t len, const char *name,
                          char *err, size_t err_len);
void vl_event_script_free(vl_event_script *script);

#endif
