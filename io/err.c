/* One-line error messages for the io library, safe to print to a terminal. */
#include <ctype.h>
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

/* Optimal string alignment distance, ignoring ASCII case; words longer than 31 bytes are
 * no one's misspelling here. */
static unsigned hint_distance(const char *a, const char *b)
{
    size_t m = strlen(a), n = strlen(b);
    unsigned d[32][32];
    if (m > 31 || n > 31)
        return 99;
    for (size_t i = 0; i <= m; i++)
        d[i][0] = (unsigned)i;
    for (size_t j = 0; j <= n; j++)
        d[0][j] = (unsigned)j;
    for (size_t i = 1; i <= m; i++)
        for (size_t j = 1; j <= n; j++) {
            unsigned cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
            unsigned best = d[i - 1][j - 1] + cost;
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 &&
                tolower((unsigned char)a[i - 1]) == tolower((unsigned char)b[j - 2]) &&
                tolower((unsigned char)a[i - 2]) == tolower((unsigned char)b[j - 1]) &&
                d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    return d[m][n];
}

const char *vl_hint_nearest(const char *word, const char *const *names, size_t n)
{
    const char *best = NULL;
    unsigned best_d = 3;
    size_t len = strlen(word);
    for (size_t i = 0; i < n; i++) {
        unsigned d = hint_distance(word, names[i]);
        if (d < best_d && d * 3 <= (len > 3 ? len : 3)) {
            best = names[i];
            best_d = d;
        }
    }
    return best;
}

/* Most likely first: a wrong type (the file is a whole number of samples of another
 * width per voxel), then a header before the data, then a wrong slice count. */
void vl_hint_data_size(char *out, size_t cap, uint64_t found, const uint32_t dims[3],
                       size_t type_bytes, const vl_hint_words *w)
{
    uint64_t voxels = (uint64_t)dims[0] * dims[1] * dims[2], want = voxels * type_bytes;
    uint64_t slice = (uint64_t)dims[0] * dims[1] * type_bytes;
    uint64_t per_voxel = found / voxels;
    int width = per_voxel == 1   ? 0
                : per_voxel == 2 ? 1
                : per_voxel == 4 ? 2
                : per_voxel == 8 ? 3
                                 : -1;
    if (found % voxels == 0 && per_voxel != type_bytes && width >= 0) {
        snprintf(out, cap, " (the file holds %llu byte%s per voxel, the header says %zu: %s %s?)",
                 (unsigned long long)per_voxel, per_voxel > 1 ? "s" : "", type_bytes, w->type_key,
                 w->types[width]);
    } else if (found % voxels == 0 && per_voxel > 1 && per_voxel != type_bytes) {
        snprintf(out, cap,
                 " (the file holds %llu bytes per voxel, the header says %zu: several channels? "
                 "voxlum renders one)",
                 (unsigned long long)per_voxel, type_bytes);
    } else if (found > want && found - want < want && w->skip_key) {
        int slices = dims[2] > 1 && found % slice == 0;
        char also[80] = "";
        if (slices)
            snprintf(also, sizeof also, " or %s %u %u %llu?", w->sizes_key, dims[0], dims[1],
                     (unsigned long long)(found / slice));
        snprintf(out, cap,
                 " (%llu bytes more than %s and %s need: bytes before the data that %s "
                 "should count?%s)",
                 (unsigned long long)(found - want), w->sizes_key, w->type_key, w->skip_key, also);
    } else if (dims[2] > 1 && found % slice == 0 && found > 0) {
        snprintf(out, cap,
                 " (the file holds %llu whole slices of %u x %u, the header says %u: "
                 "%s %u %u %llu?)",
                 (unsigned long long)(found / slice), dims[0], dims[1], dims[2], w->sizes_key,
                 dims[0], dims[1], (unsigned long long)(found / slice));
    } else {
        snprintf(out, cap, " (check %s, %s%s%s)", w->sizes_key, w->type_key,
                 w->skip_key ? " and " : "", w->skip_key ? w->skip_key : "");
    }
}
