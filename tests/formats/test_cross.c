/* The same volume through another implementation: nifti_clib writes it in each layout,
 * ITK (plastimatch convert) rewrites it as MetaImage (.mha, .mhd + .raw) and NRRD, and
 * voxlum must read every one to the same LSA volume, spacing and origin.
 * Usage: test_cross PLASTIMATCH WORKDIR (an empty PLASTIMATCH fails the test, by design). */
#include <sys/stat.h>
#include "formats_nifti.h"

static int ft_run(const char *cmd)
{
    int rc = system(cmd);
    if (rc != 0) {
        fprintf(stderr, "command failed (%d): %s\n", rc, cmd);
        io_failures++;
    }
    return rc;
}

static void ft_check_file(const char *path, const char *layout, vl_file_format want_format,
                          double tol)
{
    vl_scene_volume sv;
    vl_raw_volume v;
    vl_err err = {{0}};
    vl_file_format format;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    if (vl_volume_file_format(path, &format, &err) < 0 || format != want_format) {
        fprintf(stderr, "%s: taken for %s\n", path, vl_file_format_name(format));
        io_failures++;
    }
    if (vl_volume_file_load(&sv, NULL, &v, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        return;
    }
    CHECK(v.type == VL_S16);
    ft_check_lsa(path, &v, layout, tol);
    vl_raw_volume_free(&v);
}

int main(int argc, char **argv)
{
    if (argc != 3 || !argv[1][0]) {
        fprintf(stderr, "test_cross: plastimatch not found (install plastimatch)\n");
        return 1;
    }
    const char *plastimatch = argv[1];
    work = argv[2];
    mkdir(work, 0755);
    static const struct {
        const char *ext;
        vl_file_format format;
    } outs[] = {{"mha", VL_FILE_METAIMAGE}, {"mhd", VL_FILE_METAIMAGE}, {"nrrd", VL_FILE_NRRD}};
    for (size_t l = 0; l < sizeof ft_layouts / sizeof ft_layouts[0]; l++) {
        static ft_stored s;
        ft_store(ft_layouts[l], &s);
        char name[64], in[1024], out[1024], cmd[4096];
        snprintf(name, sizeof name, "%s.nii", ft_layouts[l]);
        nifti_image *nim = ft_nifti(&s, DT_INT16, 1, 1);
        ft_fill_s16(nim, &s);
        ft_write(nim, name, NIFTI_FTYPE_NIFTI1_1);
        nifti_image_free(nim);
        snprintf(in, sizeof in, "%s/%s", work, name);
        ft_check_file(in, ft_layouts[l], VL_FILE_NIFTI, 1e-6);
        for (size_t o = 0; o < sizeof outs / sizeof outs[0]; o++) {
            snprintf(out, sizeof out, "%s/%s-itk.%s", work, ft_layouts[l], outs[o].ext);
            snprintf(cmd, sizeof cmd, "'%s' convert --input '%s' --output-img '%s' >/dev/null 2>&1",
                     plastimatch, in, out);
            if (ft_run(cmd) == 0)
                /* ITK writes the float32 NIfTI frame out in decimal: float precision. */
                ft_check_file(out, ft_layouts[l], outs[o].format, 1e-6);
        }
    }
    if (io_failures) {
        fprintf(stderr, "test_cross: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_cross: all checks passed\n");
    return 0;
}
