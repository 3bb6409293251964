/* The examples in docs/scene-format.md: every ini block parses, every --set applies. */
#include <stdlib.h>
#include "scene_check.h"

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = malloc(1 << 20);
    *len = buf ? fread(buf, 1, (1 << 20) - 1, f) : 0;
    fclose(f);
    if (buf)
        buf[*len] = '\0';
    return buf;
}

/* Applies every "--set X" in text, X bare or in single quotes. Returns how many. */
static int apply_sets(const char *text, vl_scene *s)
{
    int n = 0;
    for (const char *p = strstr(text, "--set "); p; p = strstr(p, "--set ")) {
        char set[1024];
        size_t k = 0;
        p += 6;
        while (*p == ' ')
            p++;
        for (int quoted = 0; *p && (quoted || (*p != '\n' && *p != '\\')) && k + 1 < sizeof set;
             p++) {
            if (*p == '\'') {
                quoted = !quoted;
                continue;
            }
            if (*p == ' ' && !quoted)
                break;
            set[k++] = *p;
        }
        set[k] = '\0';
        vl_err err;
        if (vl_scene_override(s, set, &err) != 0) {
            fprintf(stderr, "  docs: --set %s: %s\n", set, err.msg);
            check_failures++;
        }
        n++;
    }
    return n;
}

int main(int argc, char **argv)
{
    size_t len;
    char *doc = argc > 1 ? read_all(argv[1], &len) : NULL;
    CHECK(doc != NULL);
    if (!doc)
        return check_done("scene_docs");

    int blocks = 0, sets = 0;
    vl_scene s;
    vl_scene_defaults(&s);
    for (char *p = strstr(doc, "\n```"); p; p = strstr(p, "\n```")) {
        char *lang = p + 4, *body = strchr(lang, '\n');
        if (!body)
            break;
        char *end = strstr(body, "\n```");
        if (!end)
            break;
        if (strncmp(lang, "ini\n", 4) == 0) {
            vl_err err;
            if (vl_scene_parse(body + 1, (size_t)(end - body), "docs", &s, &err) != 0) {
                fprintf(stderr, "  docs ini block %d: %s\n", blocks + 1, err.msg);
                check_failures++;
            }
            blocks++;
        } else if (strncmp(lang, "sh\n", 3) == 0) {
            *end = '\0';
            sets += apply_sets(body + 1, &s);
            *end = '\n';
        }
        p = end + 4; /* past the closing fence */
    }
    /* The sh example replaces the five points by three, then appends one. */
    CHECK(blocks >= 1 && sets >= 5);
    CHECK(s.render.step_vox == 0.25 && s.camera.azimuth_deg == 90);
    CHECK(s.transfer.n_points == 4 && s.transfer.points[3].r == 1 && s.transfer.points[3].g == 0);
    free(doc);
    printf("scene_docs: %d ini block(s), %d --set(s)\n", blocks, sets);
    return check_done("scene_docs");
}
