/* libFuzzer target: scene text and --set assignments on any bytes, checked by round trip. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char text[1 << 17];

/* One line, NUL-terminated, naming its source. */
static void check_message(const vl_err *err, const char *prefix)
{
    if (!memchr(err->msg, '\0', sizeof err->msg) || strchr(err->msg, '\n') ||
        strncmp(err->msg, prefix, strlen(prefix)) != 0)
        abort();
}

/* What the parser accepts, the writer writes and the parser reads back unchanged. */
static void check_round_trip(const vl_scene *s)
{
    static vl_scene back;
    vl_err err;
    int n = vl_scene_format(s, text, sizeof text);
    if (n == VL_ERR_UNSUPPORTED)
        return; /* a volume path no scene file can spell */
    if (n < 0 || vl_scene_parse(text, (size_t)n, "back", &back, &err) != 0 ||
        memcmp(s, &back, sizeof back) != 0)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static vl_scene s;
    vl_err err;

    int rc = vl_scene_parse((const char *)data, size, "fuzz", &s, &err);
    if (rc > 0)
        abort();
    if (rc < 0)
        check_message(&err, "fuzz:");
    else
        check_round_trip(&s);

    /* The same bytes as overrides, one per line, on the defaults. */
    char *copy = malloc(size + 1);
    if (!copy)
        return 0;
    memcpy(copy, data, size);
    copy[size] = '\0';
    vl_scene_defaults(&s);
    for (char *line = copy, *next; line; line = next) {
        next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        rc = vl_scene_override(&s, line, &err);
        if (rc > 0)
            abort();
        if (rc < 0)
            check_message(&err, "--set: ");
    }
    check_round_trip(&s);
    free(copy);
    return 0;
}
