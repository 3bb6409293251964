/* `voxlum convert`: a NIfTI file (a sagittal layout, CT rescale) and a raw file written
 * as NRRD; voxlum and Teem (teem-unu, re-saving it as text) read back the same values,
 * spacing and frame. Usage: test_convert TEEM_UNU WORKDIR */
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"
#include "formats_nifti.h"

static vl_raw_volume ft_load_path(const char *path)
{
    vl_scene_volume sv;
    vl_raw_volume v;
    vl_err err = {{0}};
    memset(&sv, 0, sizeof sv);
    snprintf(sv.file, sizeof sv.file, "%s", path);
    if (vl_volume_file_load(&sv, NULL, &v, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        io_failures++;
        memset(&v, 0, sizeof v);
    }
    return v;
}

static int ft_convert(char **args, int n)
{
    /* usage and errors go to stderr; the test only looks at the exit and the files */
    return vl_cmd_convert(n, args);
}

/* Teem re-saves OUT with ascii encoding; its samples must be v's, in order. */
static void ft_check_with_unu(const char *unu, const char *nrrd, const vl_raw_volume *v)
{
    char ascii[1024], cmd[4096];
    snprintf(ascii, sizeof ascii, "%s.ascii.nrrd", nrrd);
    snprintf(cmd, sizeof cmd, "'%s' save -f nrrd -e ascii -i '%s' -o '%s'", unu, nrrd, ascii);
    if (system(cmd) != 0) {
        fprintf(stderr, "teem-unu cannot read %s\n", nrrd);
        io_failures++;
        return;
    }
    size_t len;
    char *text = io_read_file(ascii, &len);
    if (!text)
        return;
    text = realloc(text, len + 1);
    text[len] = '\0';
    CHECK(strstr(text, "space: left-posterior-superior") != NULL || !v->orient.known);
    char *p = strstr(text, "\n\n");
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2], i = 0;
    for (p = p ? p + 2 : text + len; i < n; i++) {
        char *end;
        double x = strtod(p, &end);
        if (end == p || x != vl_raw_volume_value(v, i)) {
            fprintf(stderr, "%s: teem-unu sample %zu is %s, voxlum %g\n", nrrd, i,
                    end == p ? "missing" : "different", vl_raw_volume_value(v, i));
            io_failures++;
            break;
        }
        p = end;
    }
    free(text);
}

static void test_nifti_to_nrrd(const char *unu)
{
    static ft_stored s;
    ft_store("PIR", &s);
    nifti_image *nim = ft_nifti(&s, DT_INT16, 1, 1);
    ft_fill_s16(nim, &s);
    nim->scl_slope = 1;
    nim->scl_inter = -1024;
    ft_write(nim, "ct.nii.gz", NIFTI_FTYPE_NIFTI1_1);
    nifti_image_free(nim);
    char in[1024], out[1024];
    snprintf(in, sizeof in, "%s/ct.nii.gz", work);
    snprintf(out, sizeof out, "%s/ct.nrrd", work);
    char *args[] = {"convert", in, out};
    CHECK(ft_convert(args, 3) == 0);
    vl_raw_volume a = ft_load_path(in), b = ft_load_path(out);
    if (!a.data || !b.data)
        goto done;
    /* The rescale is in the values: int16 from -1023 on. */
    CHECK(a.type == VL_S16 && b.type == VL_S16 && a.data_min == 1 - 1024);
    CHECK(!memcmp(a.dims, b.dims, sizeof a.dims));
    CHECK(!memcmp(a.data, b.data, (size_t)a.dims[0] * a.dims[1] * a.dims[2] * 2));
    /* %.17g in the NRRD header: the same doubles back. */
    CHECK(!memcmp(a.spacing, b.spacing, sizeof a.spacing));
    CHECK(b.orient.known && !strcmp(b.orient.stored, "LSA") && b.orient.has_origin);
    CHECK(!memcmp(a.orient.origin_lps_mm, b.orient.origin_lps_mm, sizeof a.orient.origin_lps_mm));
    ft_check_with_unu(unu, out, &b);
done:
    vl_raw_volume_free(&a);
    vl_raw_volume_free(&b);
}

static void test_raw_to_nrrd(const char *unu)
{
    float samples[24];
    for (int i = 0; i < 24; i++)
        samples[i] = (float)(i * 0.25 - 2);
    char in[1024], out[1024];
    snprintf(in, sizeof in, "%s/f.raw", work);
    snprintf(out, sizeof out, "%s/f.nrrd", work);
    io_write_file(in, samples, sizeof samples);
    char *args[] = {"convert", in,        out,         "--dims", "4,3,2",
                    "--type",  "float32", "--spacing", "0.5,1,2"};
    CHECK(ft_convert(args, 9) == 0);
    vl_raw_volume b = ft_load_path(out);
    if (b.data) {
        CHECK(b.type == VL_F32 && !b.orient.known && b.spacing[0] == 0.5 && b.spacing[2] == 2);
        CHECK(!memcmp(b.data, samples, sizeof samples));
        ft_check_with_unu(unu, out, &b);
    }
    vl_raw_volume_free(&b);
    char *bad_out[] = {"convert", in, "f.png", "--dims", "4,3,2", "--type", "float32"};
    CHECK(ft_convert(bad_out, 7) == 1);
    char *no_dims[] = {"convert", in, out};
    CHECK(ft_convert(no_dims, 3) == 1);
}

int main(int argc, char **argv)
{
    if (argc != 3 || !argv[1][0]) {
        fprintf(stderr, "test_convert: teem-unu not found (install teem-apps)\n");
        return 1;
    }
    work = argv[2];
    mkdir(work, 0755);
    test_nifti_to_nrrd(argv[1]);
    test_raw_to_nrrd(argv[1]);
    if (io_failures) {
        fprintf(stderr, "test_convert: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_convert: all checks passed\n");
    return 0;
}
