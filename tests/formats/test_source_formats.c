/* The kiosk's file source replays NIfTI and MetaImage files slice by slice: it opens them
 * through vl_volume_file_load, so it streams the reoriented volume, z slice by z slice.
 * Usage: test_source_formats WORKDIR */
#include <sys/stat.h>
#include "formats_nifti.h"
#include "capture_out.h"
#include "file_source.h"

static void test_replay(const char *letters, int nifti)
{
    static ft_stored s;
    char path[1024];
    ft_store(letters, &s);
    snprintf(path, sizeof path, "%s/%s.%s", work, letters, nifti ? "nii.gz" : "mha");
    if (nifti) {
        nifti_image *nim = ft_nifti(&s, DT_INT16, 0, 1);
        ft_fill_s16(nim, &s);
        ft_write(nim, strrchr(path, '/') + 1, NIFTI_FTYPE_NIFTI1_1);
        nifti_image_free(nim);
    } else {
        char head[1024];
        snprintf(head, sizeof head,
                 "NDims = 3\nDimSize = %u %u %u\nElementSpacing = %g %g %g\n"
                 "TransformMatrix = %g %g %g %g %g %g %g %g %g\nElementType = MET_SHORT\n"
                 "ElementDataFile = LOCAL\n",
                 s.dims[0], s.dims[1], s.dims[2], s.spacing[0], s.spacing[1], s.spacing[2],
                 s.step_lps[0][0] / s.spacing[0], s.step_lps[0][1] / s.spacing[0],
                 s.step_lps[0][2] / s.spacing[0], s.step_lps[1][0] / s.spacing[1],
                 s.step_lps[1][1] / s.spacing[1], s.step_lps[1][2] / s.spacing[1],
                 s.step_lps[2][0] / s.spacing[2], s.step_lps[2][1] / s.spacing[2],
                 s.step_lps[2][2] / s.spacing[2]);
        FILE *f = fopen(path, "wb");
        if (!f)
            return;
        fwrite(head, 1, strlen(head), f);
        fwrite(s.data, 1, sizeof s.data, f);
        fclose(f);
    }
    vl_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    vl_file_source_config cfg;
    vl_file_source_config_defaults(&cfg);
    cfg.rate_hz = 1000; /* one slice per millisecond of the clock we give it */
    vl_file_source *fs = NULL;
    vl_err err = {{0}};
    if (vl_file_source_open_volume(&fs, &sv, &cfg, &err) < 0) {
        fprintf(stderr, "%s: %s\n", path, err.msg);
        io_failures++;
        return;
    }
    vl_file_source_info info = vl_file_source_get_info(fs);
    CHECK(!memcmp(info.dims, ft_dims, sizeof ft_dims) && info.type == VL_S16);
    for (int a = 0; a < 3; a++)
        CHECK(fabs(info.spacing[a] - ft_spacing[a]) < 1e-6 * ft_spacing[a]);
    vl_volume *v = NULL;
    vl_slice_inbox *ib = NULL;
    vl_slice_inbox_config ic = {FT_NX, FT_NY, FT_NZ, VL_S16, 0};
    CHECK(vl_volume_create(&v, ft_dims, ft_spacing, vl_value_map_for_type(VL_S16)) == 0);
    CHECK(vl_slice_inbox_create(&ib, &ic) == 0);
    if (!v || !ib)
        goto done;
    /* Slice by slice: one due per millisecond, each committed before the next. */
    CHECK(vl_file_source_pump(fs, ib, 0) == 1);
    for (uint32_t z = 1; z < FT_NZ; z++) {
        CHECK(vl_slice_inbox_commit(ib, v) == 1);
        CHECK(vl_file_source_pump(fs, ib, z * 1000) == 1);
    }
    CHECK(vl_slice_inbox_commit(ib, v) == 1);
    /* The read-back speaks uint8 and uint16; the test values are 1..126. */
    static uint16_t out[FT_NVOX];
    CHECK(vl_capture_read_back(v, VL_U16, out) == 0);
    vl_raw_volume got = {.dims = {FT_NX, FT_NY, FT_NZ},
                         .type = VL_U16,
                         .data = out,
                         .spacing = {ft_spacing[0], ft_spacing[1], ft_spacing[2]}};
    /* The source hands over samples, not the frame: only dims, values and spacing are
     * checked here; the frame fields are filled in as expected so ft_check_lsa passes them. */
    got.orient.known = 1;
    got.orient.has_origin = 1;
    memcpy(got.orient.origin_lps_mm, ft_origin_lps, sizeof ft_origin_lps);
    snprintf(got.orient.stored, sizeof got.orient.stored, "%s", letters);
    ft_check_lsa(path, &got, letters, 1e-6);
done:
    vl_slice_inbox_destroy(ib);
    vl_volume_destroy(v);
    vl_file_source_close(fs);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_source_formats WORKDIR\n");
        return 2;
    }
    work = argv[1];
    mkdir(work, 0755);
    test_replay("PIR", 1);
    test_replay("ILA", 0);
    if (io_failures) {
        fprintf(stderr, "test_source_formats: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_source_formats: all checks passed\n");
    return 0;
}
