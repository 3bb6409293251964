/* The orientation convention end to end: a faint cube with a bright block at the patient's
 * superior left, stored in several layouts and formats (NIfTI, MetaImage), rendered by
 * `voxlum render` at azimuth 0, elevation 0. Every layout gives
 * the same picture, bit for bit, and the superior-left block is at the top right (the
 * patient seen from the front: their left on the picture's right).
 * Usage: test_orientation_render VOXLUM WORKDIR */
#include <sys/stat.h>
#include "formats_nifti.h"

#define OR_N 24
/* LSA voxel (x, y, z): 1 inside the volume, 200 in the superior-left block. */
static uint8_t or_value(int x, int y, int z)
{
    (void)z;
    return x >= OR_N * 3 / 4 && y >= OR_N * 3 / 4 ? 200 : 1;
}

/* Writes the block volume stored towards letters, as NIfTI (sform) or MetaImage. */
static void or_write(const char *letters, int metaimage, const char *path)
{
    ft_axis ax[3];
    uint32_t d[3] = {OR_N, OR_N, OR_N};
    static uint8_t data[OR_N * OR_N * OR_N];
    double m[3][3];
    for (int a = 0; a < 3; a++) {
        ft_axis_of(letters[a], &ax[a]);
        memcpy(m[a], ax[a].lps, sizeof m[a]);
    }
    size_t n = 0;
    for (uint32_t k = 0; k < d[2]; k++)
        for (uint32_t j = 0; j < d[1]; j++)
            for (uint32_t i = 0; i < d[0]; i++) {
                uint32_t idx[3] = {i, j, k}, c[3];
                for (int a = 0; a < 3; a++)
                    c[ax[a].to] = ax[a].flip ? OR_N - 1 - idx[a] : idx[a];
                data[n++] = or_value((int)c[0], (int)c[1], (int)c[2]);
            }
    if (metaimage) {
        char head[1024];
        snprintf(head, sizeof head,
                 "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\n"
                 "TransformMatrix = %g %g %g %g %g %g %g %g %g\nElementType = MET_UCHAR\n"
                 "ElementDataFile = LOCAL\n",
                 OR_N, OR_N, OR_N, m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0],
                 m[2][1], m[2][2]);
        FILE *f = fopen(path, "wb");
        if (!f || fwrite(head, 1, strlen(head), f) != strlen(head) ||
            fwrite(data, 1, sizeof data, f) != sizeof data)
            io_failures++;
        if (f)
            fclose(f);
        return;
    }
    int64_t dims[8] = {3, OR_N, OR_N, OR_N, 1, 1, 1, 1};
    nifti_image *nim = nifti_make_new_nim(dims, DT_UINT8, 1);
    memcpy(nim->data, data, sizeof data);
    nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
    memset(&nim->sto_xyz, 0, sizeof nim->sto_xyz);
    static const double lps_to_ras[3] = {-1, -1, 1};
    for (int r = 0; r < 3; r++)
        for (int a = 0; a < 3; a++)
            nim->sto_xyz.m[r][a] = lps_to_ras[r] * m[a][r];
    nim->sto_xyz.m[3][3] = 1;
    nim->nifti_type = NIFTI_FTYPE_NIFTI1_1;
    nifti_set_filenames(nim, path, 0, 1);
    nifti_image_write(nim);
    nifti_image_free(nim);
}

static int or_render(const char *voxlum, const char *volume, const char *png)
{
    char scene[1100], cmd[4096];
    snprintf(scene, sizeof scene, "%s.scene", volume);
    FILE *f = fopen(scene, "w");
    if (!f)
        return -1;
    /* Faint everywhere, the block white and opaque: it dominates its part of the picture. */
    fprintf(f,
            "[volume]\nfile = %s\n[transfer]\npoint = 0 0 0 0 0\npoint = 1 0.2 0.2 0.2 0.01\n"
            "point = 200 1 1 1 1\n[camera]\nazimuth = 0\nelevation = 0\n[render]\n"
            "width = 64\nheight = 64\nformat = grey8\n",
            strrchr(volume, '/') + 1);
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' -o '%s'", voxlum, scene, png);
    return system(cmd);
}

/* Mean brightness of each quadrant: [0] top left, [1] top right, [2] bottom left, [3] bottom right. */
static void or_quadrants(const vl_image *img, double q[4])
{
    memset(q, 0, 4 * sizeof q[0]);
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++) {
            int k = (y >= img->height / 2) * 2 + (x >= img->width / 2);
            q[k] += img->pixels[(size_t)(y * img->width + x) * img->channels];
        }
    for (int k = 0; k < 4; k++)
        q[k] /= img->width * img->height / 4.0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_orientation_render VOXLUM WORKDIR\n");
        return 2;
    }
    work = argv[2];
    mkdir(work, 0755);
    static const struct {
        const char *letters;
        int metaimage;
    } cases[] = {{"LSA", 0}, {"RAS", 0}, {"LPS", 1}, {"PIR", 0}, {"ILA", 1}};
    vl_image first = {0};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char vol[1024], png[1024];
        snprintf(vol, sizeof vol, "%s/%s.%s", work, cases[c].letters,
                 cases[c].metaimage ? "mha" : "nii");
        snprintf(png, sizeof png, "%s/%s.png", work, cases[c].letters);
        or_write(cases[c].letters, cases[c].metaimage, vol);
        if (or_render(argv[1], vol, png) != 0) {
            fprintf(stderr, "%s: voxlum render failed\n", vol);
            io_failures++;
            continue;
        }
        vl_image img;
        vl_err err = {{0}};
        if (vl_image_load(png, &img, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            io_failures++;
            continue;
        }
        double q[4];
        or_quadrants(&img, q);
        /* The block covers the top right quadrant's half nearest the corner: it must be
         * several times brighter there than in any other quadrant. */
        if (!(q[1] > 3 * q[0] && q[1] > 3 * q[2] && q[1] > 3 * q[3])) {
            fprintf(stderr,
                    "%s: quadrant brightness %.3f %.3f / %.3f %.3f: the superior left "
                    "block is not at the top right\n",
                    png, q[0], q[1], q[2], q[3]);
            io_failures++;
        }
        if (!first.pixels) {
            first = img;
            continue;
        }
        size_t n = (size_t)img.width * img.height * img.channels;
        if (img.width != first.width || memcmp(img.pixels, first.pixels, n * sizeof(float))) {
            fprintf(stderr, "%s: not the same picture as the LSA layout's\n", png);
            io_failures++;
        }
        vl_image_free(&img);
    }
    vl_image_free(&first);
    if (io_failures) {
        fprintf(stderr, "test_orientation_render: %d failure(s)\n", io_failures);
        return 1;
    }
    printf("test_orientation_render: all checks passed\n");
    return 0;
}
