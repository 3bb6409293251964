/* Mutated scene text never crashes the parser; what it accepts, it writes and reads back. */
#include <stdlib.h>
#include "scene_check.h"

static const char seed_scene[] =
    "# robustness seed\n"
    "[volume]\nfile = head.raw\ndims = 64 64 32\ntype = uint16\nendian = big\n"
    "spacing = 1 1 2.5\nbyte_skip = 0\n"
    "[transfer]\nunit = 1\npoint = 0 0 0 0 0\npoint = 500 1 0.5 0 0.25\n"
    "point = 500 1 1 1 0.5   # step\npoint = 4095 1 1 1 1\n"
    "[camera]\nprojection = perspective\nazimuth = 30\nelevation = -15\ndistance = fit\n"
    "fov = 40\npixel_size = fit\n"
    "[render]\nwidth = 128\nheight = 96\nstep = 0.5\ninterpolation = trilinear\n"
    "order = front-to-back\ntermination = 0.002\ntile = 32\nthreads = 0\nformat = rgb565\n"
    "dither = on\nbackground = 0 0 0.25\n";

/* Pieces a mutation may splice in: the grammar's own characters and words. */
static const char *const pieces[] = {
    "[",        "]",          "=",
    "#",        " ",          "\t",
    "\n",       "\r\n",       ";",
    ".",        "-",          "+",
    "e",        "e+999",      "0",
    "1",        "nan",        "inf",
    "fit",      "0x1p3",      "[render]",
    "[volume]", "[transfer]", "[camera]",
    "point = ", "step = ",    "width = ",
    "file = ",  "dims = ",    "99999999999999999999",
    "1e-400",   "-0",         "\xEF\xBB\xBF",
    "\0",       "\xff",       "=====",
    "[[]]",
};

static uint64_t state = 12345;

static uint32_t rnd(uint32_t n)
{
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)((state >> 33) % n);
}

/* One random edit of buf[0..*len) in place; cap is its size. */
static void mutate(char *buf, size_t *len, size_t cap)
{
    size_t n = *len;
    size_t at = n ? rnd((uint32_t)n + 1) : 0;
    switch (rnd(6)) {
    case 0: /* flip a byte */
        if (n)
            buf[at % n] = (char)rnd(256);
        break;
    case 1: /* delete a run */
        if (n) {
            size_t k = 1 + rnd(16);
            at %= n;
            if (at + k > n)
                k = n - at;
            memmove(buf + at, buf + at + k, n - at - k);
            n -= k;
        }
        break;
    case 2: { /* insert a piece of the grammar */
        const char *p = pieces[rnd(sizeof pieces / sizeof pieces[0])];
        size_t k = *p ? strlen(p) : 1;
        if (n + k <= cap) {
            memmove(buf + at + k, buf + at, n - at);
            memcpy(buf + at, p, k);
            n += k;
        }
        break;
    }
    case 3: { /* duplicate a run elsewhere */
        size_t k = 1 + rnd(64);
        if (n && n + k <= cap) {
            size_t from = rnd((uint32_t)n);
            if (from + k > n)
                k = n - from;
            memmove(buf + at + k, buf + at, n - at);
            memmove(buf + at, buf + (from < at ? from : from + k), k);
            n += k;
        }
        break;
    }
    case 4: /* truncate */
        n = at;
        break;
    default: /* a digit for a digit: keeps syntax, moves values */
        for (size_t i = 0; i < n; i++)
            if (buf[i] >= '0' && buf[i] <= '9' && rnd(8) == 0)
                buf[i] = (char)('0' + rnd(10));
        break;
    }
    *len = n;
}

int main(void)
{
    enum { CAP = 8192, ROUNDS = 4000 };
    static char buf[CAP], text[1 << 17];
    int accepted = 0, rejected = 0;

    for (int round = 0; round < ROUNDS; round++) {
        size_t len = sizeof seed_scene - 1;
        memcpy(buf, seed_scene, len);
        for (int k = 1 + (int)rnd(8); k > 0; k--)
            mutate(buf, &len, CAP);
        /* Parse from an exact-size heap copy so ASan catches any read past the end. */
        char *copy = malloc(len ? len : 1);
        memcpy(copy, buf, len);
        vl_scene s;
        vl_err err;
        err.msg[0] = '\0';
        int rc = vl_scene_parse(copy, len, "m.scene", &s, &err);
        free(copy);
        if (rc < 0) {
            rejected++;
            /* Every rejection names the file and is one line. */
            if (strncmp(err.msg, "m.scene:", 8) != 0 || strchr(err.msg, '\n')) {
                fprintf(stderr, "round %d: bad message '%s'\n", round, err.msg);
                check_failures++;
            }
            continue;
        }
        CHECK(rc == 0);
        accepted++;
        vl_scene back;
        int n = vl_scene_format(&s, text, sizeof text);
        if (n == VL_ERR_UNSUPPORTED)
            continue; /* a path the writer cannot express */
        if (n < 0 || vl_scene_parse(text, (size_t)n, "back", &back, &err) != 0 ||
            memcmp(&s, &back, sizeof s) != 0) {
            fprintf(stderr, "round %d: accepted scene does not round-trip (%d, %s)\n", round, n,
                    err.msg);
            check_failures++;
        }
    }
    printf("scene_robust: %d accepted, %d rejected\n", accepted, rejected);
    /* Both outcomes must occur, or the mutations are not testing anything. */
    CHECK(accepted > ROUNDS / 20 && rejected > ROUNDS / 20);
    return check_done("scene_robust");
}
