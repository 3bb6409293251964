/* Loading scene files from disk: the path names errors, relative paths stay as written. */
#include <stdlib.h>
#include "scene_check.h"

static char dir[1024];

static void write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    CHECK(fwrite(text, 1, len, f) == len);
    fclose(f);
}

int main(int argc, char **argv)
{
    char path[1200];
    vl_scene s;
    vl_err err;
    snprintf(dir, sizeof dir, "%s", argc > 1 ? argv[1] : ".");

    snprintf(path, sizeof path, "%s/scene_load_ok.scene", dir);
    const char *ok = "[volume]\nfile = ../data/head.nhdr\n[render]\nwidth = 77\n";
    write_file(path, ok, strlen(ok));
    CHECK(vl_scene_load(path, &s, &err) == 0);
    CHECK(strcmp(s.volume.file, "../data/head.nhdr") == 0);
    CHECK(s.render.width == 77);

    snprintf(path, sizeof path, "%s/scene_load_bad.scene", dir);
    const char *bad = "[render]\n\n\nstep = 0\n";
    write_file(path, bad, strlen(bad));
    CHECK(vl_scene_load(path, &s, &err) == VL_ERR_RANGE);
    char expect[1300];
    snprintf(expect, sizeof expect, "%s:4: [render] step: '0' is not in 1/1024..1024 voxels", path);
    CHECK(strcmp(err.msg, expect) == 0);

    snprintf(path, sizeof path, "%s/scene_load_missing.scene", dir);
    remove(path);
    CHECK(vl_scene_load(path, &s, &err) == VL_ERR_IO);
    CHECK(strncmp(err.msg, path, strlen(path)) == 0);

    /* Larger than any scene file: refused before parsing. */
    snprintf(path, sizeof path, "%s/scene_load_huge.scene", dir);
    size_t big = (1u << 20) + 1;
    char *text = malloc(big);
    memset(text, '#', big);
    write_file(path, text, big);
    free(text);
    CHECK(vl_scene_load(path, &s, &err) == VL_ERR_RANGE);
    CHECK(strstr(err.msg, "not a scene file") != NULL);
    remove(path);

    CHECK(vl_scene_load(NULL, &s, &err) == VL_ERR_ARG);
    return check_done("scene_load");
}
