/* `voxlum info`: what a volume file holds, in the units the scene file uses. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "info_plan.h"

/* --plan lives in info_plan.c, which needs the whole renderer: weak, so that a program
 * linking this file alone (test_io_cmd_info) still links. */
#pragma weak vl_info_plan
#include "vl_error.h"
#include "vl_volume.h"

static void vl_info_usage(FILE *f)
{
    fprintf(f, "usage: voxlum info FILE [--dims X,Y,Z --type T --endian little|big --skip N "
               "--spacing A,B,C] [--data-files beside|anywhere]\n"
               "       voxlum info --plan SCENE [--set section.key=value ...]\n"
               "\n"
               "--plan lists the stages a scene's frames run (gradient pass, light pass, sample\n"
               "loop and backend) and what each costs per frame and per sample, measured.\n"
               "Prints dims, sample type, value range, spacing and box size of a volume file.\n"
               "NRRD (.nrrd, .nhdr), NIfTI (.nii, .nii.gz, .hdr/.img), MetaImage (.mha, .mhd)\n"
               "and DICOM series (a folder, or one of its files) describe themselves, with\n"
               "their orientation; a headerless raw file needs\n"
               "--dims and --type (uint8 int8 uint16 int16 uint32 int32 float32 float64, or\n"
               "the NRRD spellings), optionally --endian (default little), --skip (bytes\n"
               "before the data, default 0) and --spacing (default 1,1,1).\n"
               "A detached NRRD header's data files must lie in its folder or below it;\n"
               "--data-files anywhere allows absolute paths and paths that leave it.\n");
}

/* "--key value" or "--key=value"; returns the value and advances *i, or NULL. */
static const char *vl_info_opt(int argc, char **argv, int *i, const char *key)
{
    size_t n = strlen(key);
    if (strncmp(argv[*i], key, n) != 0)
        return NULL;
    if (argv[*i][n] == '=')
        return argv[*i] + n + 1;
    if (argv[*i][n] != '\0' || *i + 1 >= argc)
        return NULL;
    return argv[++*i];
}

static int vl_info_dims(const char *s, uint32_t dims[3])
{
    unsigned long v[3];
    char *end;
    for (int a = 0; a < 3; a++) {
        errno = 0;
        v[a] = strtoul(s, &end, 10);
        if (end == s || errno || *s == '-' || v[a] == 0 || v[a] > VL_MAX_DIM)
            return -1;
        if (*end != (a < 2 ? ',' : '\0'))
            return -1;
        dims[a] = (uint32_t)v[a];
        s = end + 1;
    }
    return 0;
}

static int vl_info_spacing(const char *s, double sp[3])
{
    char *end;
    for (int a = 0; a < 3; a++) {
        sp[a] = strtod(s, &end);
        if (end == s || !(sp[a] > 0) || sp[a] > 1e300 || *end != (a < 2 ? ',' : '\0'))
            return -1;
        s = end + 1;
    }
    return 0;
}

static int vl_info_skip(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (end == s || *end || errno || *s == '-')
        return -1;
    *out = v;
    return 0;
}

static int vl_info_bad(const char *cmd, const char *what, const char *value)
{
    fprintf(stderr, "voxlum %s: %s: '%s' is not valid (voxlum %s --help)\n", cmd, what, value, cmd);
    return 1;
}

int vl_cli_volume_opt(const char *cmd, int argc, char **argv, int *i, vl_scene_volume *sv)
{
    const char *v;
    if ((v = vl_info_opt(argc, argv, i, "--dims"))) {
        sv->has_dims = 1;
        return vl_info_dims(v, sv->dims) ? vl_info_bad(cmd, "--dims", v) : 0;
    }
    if ((v = vl_info_opt(argc, argv, i, "--type"))) {
        sv->has_type = 1;
        return vl_type_parse(v, &sv->type) ? vl_info_bad(cmd, "--type", v) : 0;
    }
    if ((v = vl_info_opt(argc, argv, i, "--endian"))) {
        sv->endian = !strcmp(v, "big") ? VL_ENDIAN_BIG : VL_ENDIAN_LITTLE;
        return strcmp(v, "big") && strcmp(v, "little") ? vl_info_bad(cmd, "--endian", v) : 0;
    }
    if ((v = vl_info_opt(argc, argv, i, "--skip")))
        return vl_info_skip(v, &sv->byte_skip) ? vl_info_bad(cmd, "--skip", v) : 0;
    if ((v = vl_info_opt(argc, argv, i, "--data-files"))) {
        if (strcmp(v, "beside") && strcmp(v, "anywhere"))
            return vl_info_bad(cmd, "--data-files", v);
        sv->data_anywhere = !strcmp(v, "anywhere");
        return 0;
    }
    if ((v = vl_info_opt(argc, argv, i, "--spacing"))) {
        sv->has_spacing = 1;
        return vl_info_spacing(v, sv->spacing) ? vl_info_bad(cmd, "--spacing", v) : 0;
    }
    return -1;
}

static int vl_info_args(int argc, char **argv, vl_scene_volume *sv, int *help)
{
    const char *file = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            *help = 1;
            return 0;
        }
        int rc = vl_cli_volume_opt("info", argc, argv, &i, sv);
        if (rc > 0)
            return 1;
        if (rc == 0)
            continue;
        if (argv[i][0] == '-' || file) {
            fprintf(stderr, "voxlum info: unexpected argument '%s' (voxlum info --help)\n",
                    argv[i]);
            return 1;
        }
        file = argv[i];
    }
    if (!file) {
        fprintf(stderr, "voxlum info: no volume file given (voxlum info --help)\n");
        return 1;
    }
    if (strlen(file) >= sizeof sv->file) {
        fprintf(stderr, "voxlum info: %s: path too long\n", file);
        return 1;
    }
    strcpy(sv->file, file);
    return 0;
}

/* What the file said about the patient frame, and what the renderer's axes now are. */
static void vl_info_print_orientation(const vl_orientation *o)
{
    if (!o->known) {
        printf("orientation: none in the file; axes as stored\n");
        return;
    }
    printf("orientation: stored %s (the file's +i +j +k towards %c %c %c, from the %s); "
           "reordered to LSA: +x left, +y superior, +z anterior, so azimuth 0, elevation 0 "
           "shows the front, head up\n",
           o->stored, o->stored[0], o->stored[1], o->stored[2], o->source);
    if (o->has_origin)
        printf("origin: %.10g %.10g %.10g (LPS mm, centre of voxel 0 0 0)\n", o->origin_lps_mm[0],
               o->origin_lps_mm[1], o->origin_lps_mm[2]);
}

/* The panel size the memory line speaks of: the kiosk's usual 800 x 480. */
#define VL_INFO_PANEL_W 800
#define VL_INFO_PANEL_H 480

/* What rendering the volume holds in memory: the renderer's own layout of it (made here
 * empty, so nothing is touched) and its working memory for a panel-sized image. */
static void vl_info_print_memory(const vl_raw_volume *v)
{
    vl_value_map map = vl_value_map_for_range(v->type, v->data_min, v->data_max);
    vl_volume *vol = NULL;
    vl_renderer *r = NULL;
    int rc = vl_volume_create(&vol, v->dims, v->spacing, map);
    if (!rc)
        rc = vl_renderer_create(&r, vol, VL_INFO_PANEL_W, VL_INFO_PANEL_H);
    if (rc) {
        printf("memory: cannot hold it here: %s\n", vl_strerror(rc));
    } else {
        vl_voxels x = vl_volume_voxels(vol);
        printf("memory: %.3f resident bytes per voxel (%.1f MB; %s%s); renderer working "
               "memory %.1f MB at %ux%u\n",
               vl_volume_bytes_per_voxel(vol), vl_volume_resident_bytes(vol) / 1e6,
               x.u8 ? "one byte a voxel" : "two bytes a voxel",
               x.zpair ? ", and z-pairs for this CPU's sampler" : "",
               vl_renderer_working_bytes(r) / 1e6, VL_INFO_PANEL_W, VL_INFO_PANEL_H);
    }
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
}

static void vl_info_print(const char *path, vl_file_format format, const vl_raw_volume *v)
{
    printf("file: %s\n", path);
    printf("format: %s\n", vl_file_format_name(format));
    printf("dims: %u %u %u\n", v->dims[0], v->dims[1], v->dims[2]);
    printf("voxels: %llu\n",
           (unsigned long long)v->dims[0] * v->dims[1] * (unsigned long long)v->dims[2]);
    printf("type: %s\n", vl_type_name(v->type));
    printf("range: %.10g %.10g\n", v->data_min, v->data_max);
    printf("spacing: %.10g %.10g %.10g\n", v->spacing[0], v->spacing[1], v->spacing[2]);
    printf("box: %.10g %.10g %.10g\n", v->dims[0] * v->spacing[0], v->dims[1] * v->spacing[1],
           v->dims[2] * v->spacing[2]);
    vl_info_print_orientation(&v->orient);
    vl_info_print_memory(v);
    printf("units: transfer-function values are in data units (the range above); opacities "
           "are per unit distance, in voxels (transfer unit_vox)\n");
}

int vl_cmd_info(int argc, char **argv)
{
    vl_scene_volume sv;
    vl_raw_volume v;
    vl_err err = {{0}};
    int help = 0;
    if (argc >= 2 && !strcmp(argv[1], "--plan")) {
        if (vl_info_plan)
            return vl_info_plan(argc - 2, argv + 2);
        fprintf(stderr, "voxlum info: --plan is not built into this program\n");
        return 1;
    }
    memset(&sv, 0, sizeof sv);
    sv.endian = VL_ENDIAN_LITTLE;
    if (vl_info_args(argc, argv, &sv, &help))
        return 1;
    if (help) {
        vl_info_usage(stdout);
        return 0;
    }
    vl_file_format format;
    if (vl_volume_file_format(sv.file, &format, &err) >= 0 &&
        vl_volume_file_load(&sv, NULL, &v, &err) >= 0) {
        vl_info_print(sv.file, format, &v);
        vl_raw_volume_free(&v);
        return 0;
    }
    fprintf(stderr, "voxlum info: %s\n", err.msg);
    return 1;
}
