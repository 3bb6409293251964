/* One-line error messages for the io library, safe to print to a terminal. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "vl_io.h"

/* Length of the valid UTF-8 sequence at s (at most n bytes), 0 if it is not one or if it
 * encodes a C1 control (U+0080..U+009F, which terminals also obey). */
static size_t utf8_length(const unsigned char *s, size_t n)
{
    size_t len = s[0] >= 0xf0 && s[0] <= 0xf4 ? 4 : s[0] >= 0xe0 ? 3 : s[0] >= 0xc2 ? 2 : 0;
    if (!len || len > n || s[0] > 0xf4)
        return 0;
    for (size_t i = 1; i < len; i++)
        if ((s[i] & 0xc0) != 0x80)
            return 0;
    if ((s[0] == 0xe0 && s[1] < 0xa0) || (s[0] == 0xf0 && s[1] < 0x90) ||
        (s[0] == 0xf4 && s[1] > 0x8f) || (s[0] == 0xed && s[1] > 0x9f) ||
        (s[0] == 0xc2 && s[1] < 0xa0))
        return 0;
    return len;
}

size_t vl_escape(const char *in, char *out, size_t cap)
{
    static const char hex[] = "0123456789abcdef";
    const unsigned char *s = (const unsigned char *)in;
    size_t n = strlen(in), o = 0;
    if (!cap)
        return 0;
    for (size_t i = 0; i < n;) {
        size_t u = s[i] >= 0x80 ? utf8_length(s + i, n - i) : 0;
        size_t need = u ? u : (s[i] < 0x20 || s[i] == 0x7f || s[i] >= 0x80) ? 4 : 1;
        if (o + need + 4 > cap) { /* room for "..." and the NUL */
            if (o + 4 <= cap) {
                memcpy(out + o, "...", 3);
                o += 3;
            }
            break;
        }
        if (u) {
            memcpy(out + o, s + i, u);
        } else if (need == 4) {
            out[o] = '\\';
            out[o + 1] = 'x';
            out[o + 2] = hex[s[i] >> 4];
            out[o + 3] = hex[s[i] & 15];
        } else {
            out[o] = (char)s[i];
        }
        o += need;
        i += u ? u : 1;
    }
    out[o] = '\0';
    return o;
}

/* Messages quote bytes from input files: each is escaped as \xNN unless it is printable
 * ASCII or valid UTF-8, so a header cannot send escape sequences to the terminal or break
 * the message's one line. */
int vl_fail(vl_err *err, int code, const char *fmt, ...)
{
    if (err) {
        char raw[sizeof err->msg];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(raw, sizeof raw, fmt, ap);
        va_end(ap);
        vl_escape(raw, err->msg, sizeof err->msg);
    }
    return code;
}
