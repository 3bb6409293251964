/* Error messages are safe to print: bytes from input files come out escaped, on one line,
 * cut to the message's size, and valid UTF-8 (a file name in French) stays readable. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_io.h"
#include "vl_volume.h"

static int failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

/* No C0 control, no DEL, no C1 control (as UTF-8 U+0080..U+009F or a lone byte). */
static int printable(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    for (; *p; p++) {
        if (*p < 0x20 || *p == 0x7f)
            return 0;
        if (*p == 0xc2 && p[1] >= 0x80 && p[1] <= 0x9f)
            return 0;
        if (*p >= 0x80 && *p < 0xc2 && (p == (const unsigned char *)s || p[-1] < 0xc2))
            return 0; /* a continuation byte with no lead byte before it */
    }
    return 1;
}

static void test_escape(void)
{
    char out[64];
    vl_escape("a\x1b[31mb\x07\x7f", out, sizeof out);
    CHECK(!strcmp(out, "a\\x1b[31mb\\x07\\x7f"));
    vl_escape("donn\xc3\xa9"
              "es \xe2\x82\xac",
              out, sizeof out); /* é and € */
    CHECK(!strcmp(out, "donn\xc3\xa9"
                       "es \xe2\x82\xac"));
    vl_escape("\xc2\x9b"
              "2J \xc3 \xed\xa0\x80 \xc0\xaf",
              out, sizeof out); /* C1 CSI, cut, surrogate, overlong */
    CHECK(!strcmp(out, "\\xc2\\x9b2J \\xc3 \\xed\\xa0\\x80 \\xc0\\xaf"));
    char big[300];
    memset(big, '\x1b', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    size_t n = vl_escape(big, out, sizeof out);
    CHECK(n < sizeof out && n == strlen(out));
    CHECK(n >= 3 && !strcmp(out + n - 3, "..."));
    CHECK(printable(out));
    /* every byte value, in every position, through a small buffer: never an overrun, never
     * a raw control byte */
    for (int b = 1; b < 256; b++)
        for (size_t cap = 1; cap < 12; cap++) {
            char in[8] = {'x', 'y', (char)b, (char)b, 'z', (char)b, 0, 0};
            char small[12];
            memset(small, 'Q', sizeof small);
            size_t m = vl_escape(in, small, cap);
            CHECK(m < cap && small[m] == '\0' && printable(small));
            for (size_t k = cap; k < sizeof small; k++)
                CHECK(small[k] == 'Q');
        }
}

static void test_readers(void)
{
    vl_err err;
    vl_raw_volume v;
    const char nrrd[] = "NRRD0004\ntype: \x1b]0;title\x07uchar\ndimension: 3\n";
    int rc = vl_nrrd_parse_buffer(nrrd, sizeof nrrd - 1, "t.nrrd", &v, &err);
    CHECK(rc < 0 && printable(err.msg) && strstr(err.msg, "\\x1b]0;title\\x07"));
    /* a 60 kB field value is cut in the message, which stays one short line */
    size_t len = 60000;
    char *longline = malloc(len + 64);
    int k = sprintf(longline, "NRRD0004\ntype: ");
    memset(longline + k, 'A', len);
    strcpy(longline + k + len, "\n");
    rc = vl_nrrd_parse_buffer(longline, strlen(longline), "t.nrrd", &v, &err);
    CHECK(rc < 0 && strlen(err.msg) < 160 && !strchr(err.msg, '\n'));
    free(longline);
    vl_scene s;
    const char scene[] = "[camera]\nazimuth = \x1b[2J\n";
    rc = vl_scene_parse(scene, sizeof scene - 1, "t.scene", &s, &err);
    CHECK(rc < 0 && printable(err.msg) && strstr(err.msg, "\\x1b[2J"));
    const char section[] = "[\x9b"
                           "31m]\n";
    rc = vl_scene_parse(section, sizeof section - 1, "t.scene", &s, &err);
    CHECK(rc < 0 && printable(err.msg));
}

int main(void)
{
    test_escape();
    test_readers();
    if (failures)
        fprintf(stderr, "test_messages: %d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
