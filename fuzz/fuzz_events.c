/* libFuzzer target for the kiosk's events file parser (firmware/kiosk_events.c). */
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "kiosk_events.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vl_event_script s;
    char err[400] = "";
    if (vl_event_script_parse(&s, (const char *)data, size, "fuzz", err, sizeof err) == 0) {
        /* what is accepted is in order, in range */
        for (size_t i = 1; i < s.n; i++)
            if (s.ev[i].time_us < s.ev[i - 1].time_us)
                __builtin_trap();
        for (size_t i = 0; i < s.n; i++)
            if (s.ev[i].kind > VL_KNOB_RELEASE || s.ev[i].time_us > 1000000000000ull)
                __builtin_trap();
        vl_event_script_free(&s);
    } else if (!strchr(err, ':')) {
        __builtin_trap(); /* every error names the file and line */
    }
    return 0;
}
