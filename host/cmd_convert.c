/* `voxlum convert`: any volume voxlum reads, written as NRRD with its spacing, orientation
 * and values. */
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include "cli.h"
#include "vl_error.h"
#include "vl_volume.h"

static void vl_convert_usage(FILE *f)
{
    fprintf(f, "usage: voxlum convert IN OUT.nrrd [--dims X,Y,Z --type T --endian little|big "
               "--skip N --spacing A,B,C]\n"
               "\n"
               "Writes IN (NRRD, NIfTI, MetaImage, a DICOM series, or raw with the options of\n"
               "voxlum info) as a NRRD file with attached raw data, as voxlum renders it: the\n"
               "samples in data units (the file's rescale applied), the spacing, and for files\n"
               "that give a patient frame the axes reordered to +x left, +y superior,\n"
               "+z anterior, written as space left-posterior-superior with space directions and\n"
               "space origin.\n");
}

static int vl_ends_with_nrrd(const char *s)
{
    size_t n = strlen(s);
    return n > 5 && !strcasecmp(s + n - 5, ".nrrd");
}

static int vl_convert_args(int argc, char **argv, vl_scene_volume *sv, const char **out, int *help)
{
    const char *files[2] = {NULL, NULL};
    int n = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            *help = 1;
            return 0;
        }
        int rc = vl_cli_volume_opt("convert", argc, argv, &i, sv);
        if (rc > 0)
            return 1;
        if (rc == 0)
            continue;
        if (argv[i][0] == '-' || n == 2) {
            fprintf(stderr, "voxlum convert: unexpected argument '%s' (voxlum convert --help)\n",
                    argv[i]);
            return 1;
        }
        files[n++] = argv[i];
    }
    if (n < 2) {
        fprintf(stderr, "voxlum convert: expected IN and OUT.nrrd (voxlum convert --help)\n");
        return 1;
    }
    if (!vl_ends_with_nrrd(files[1])) {
        fprintf(stderr, "voxlum convert: %s: the output must be a .nrrd file\n", files[1]);
        return 1;
    }
    if (strlen(files[0]) >= sizeof sv->file) {
        fprintf(stderr, "voxlum convert: %s: path too long\n", files[0]);
        return 1;
    }
    strcpy(sv->file, files[0]);
    *out = files[1];
    return 0;
}

int vl_cmd_convert(int argc, char **argv)
{
    vl_scene_volume sv;
    vl_raw_volume v;
    vl_err err = {{0}};
    const char *out = NULL;
    int help = 0;
    memset(&sv, 0, sizeof sv);
    sv.endian = VL_ENDIAN_LITTLE;
    if (vl_convert_args(argc, argv, &sv, &out, &help))
        return 1;
    if (help) {
        vl_convert_usage(stdout);
        return 0;
    }
    if (vl_volume_file_load(&sv, NULL, &v, &err) < 0) {
        fprintf(stderr, "voxlum convert: %s\n", err.msg);
        return 1;
    }
    int rc = vl_nrrd_save(out, &v, &err);
    vl_raw_volume_free(&v);
    if (rc < 0) {
        fprintf(stderr, "voxlum convert: %s\n", err.msg);
        return 1;
    }
    return 0;
}
