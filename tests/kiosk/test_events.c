/* The events file parser: the lines it takes and what they give, and every bad line an
 * error naming that line (deltas outside int among them). */
#include <stdio.h>
#include <string.h>
#include "kiosk_events.h"
#include "vl_error.h"

static int fails;
#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fails++;                                                                               \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                            \
            printf(__VA_ARGS__);                                                                   \
            printf("\n");                                                                          \
        }                                                                                          \
    } while (0)

static void refuses(const char *text, const char *want)
{
    vl_event_script s;
    char err[400] = "";
    int rc = vl_event_script_parse(&s, text, strlen(text), "ev", err, sizeof err);
    CHECK(rc == VL_ERR_FORMAT && strstr(err, want), "'%s': rc %d, '%s' lacks '%s'", text, rc, err,
          want);
    CHECK(s.ev == NULL && s.n == 0, "nothing left after an error");
}

int main(void)
{
    const char text[] = "# comment\n\n100 0 -1\n150.5 button 3 press  # push\n"
                        "180 button 3.2 release\r\n200 7 +2147483647\n200 7 -2147483648\n";
    vl_event_script s;
    char err[400];
    int rc = vl_event_script_parse(&s, text, sizeof text - 1, "ev", err, sizeof err);
    CHECK(rc == 0 && s.n == 5, "parsed: rc %d n %zu %s", rc, s.n, err);
    if (rc == 0 && s.n == 5) {
        CHECK(s.ev[0].time_us == 100000 && s.ev[0].knob == 0 && s.ev[0].delta == -1 &&
                  s.ev[0].kind == VL_KNOB_TURN,
              "turn");
        CHECK(s.ev[1].time_us == 150500 && s.ev[1].knob == 3 && s.ev[1].button == 0 &&
                  s.ev[1].kind == VL_KNOB_PRESS,
              "press");
        CHECK(s.ev[2].knob == 3 && s.ev[2].button == 2 && s.ev[2].kind == VL_KNOB_RELEASE,
              "release");
        CHECK(s.ev[3].delta == 2147483647 && s.ev[4].delta == -2147483647 - 1, "int limits");
    }
    vl_event_script_free(&s);
    refuses("0 0 1\n10 0 2147483648\n", "ev:2: delta '2147483648' is outside the int range");
    refuses("10 0 -2147483649\n", "ev:1: delta");
    refuses("10 0 99999999999999999999999\n", "ev:1: delta");
    refuses("10 0 1.5\n", "ev:1: delta '1.5' is not an integer");
    refuses("10 65536 1\n", "ev:1: knob");
    refuses("-1 0 1\n", "ev:1: time");
    refuses("nan 0 1\n", "ev:1: time");
    refuses("1e10 0 1\n", "ev:1: time");
    refuses("20 0 1\n10 0 1\n", "ev:2: times must not go backwards");
    refuses("10 knob zero\n", "ev:1:");
    refuses("10 button 1.256 press\n", "ev:1: button");
    refuses("10 button 1 push\n", "ev:1:");
    refuses("10 0 1 2 3\n", "ev:1:");
    refuses("10 0\n", "ev:1:");
    char nul[] = "10 0 1\n2\0 0 1\n";
    rc = vl_event_script_parse(&s, nul, sizeof nul - 1, "ev", err, sizeof err);
    CHECK(rc == VL_ERR_FORMAT && strstr(err, "ev:2: NUL"), "NUL byte: %s", err);
    printf("%d failure(s)\n", fails);
    return fails != 0;
}
