/* Writing test NIfTI files with nifti_clib's own writer (tests/formats). */
#ifndef VL_FORMATS_NIFTI_H
#define VL_FORMATS_NIFTI_H

#include <nifti2_io.h>
#include "formats_test.h"

static const char *work;

/* A NIfTI image of the stored layout; sform and/or qform set from its LPS frame. */
static inline nifti_image *ft_nifti(const ft_stored *s, int datatype, int sform, int qform)
{
    int64_t dims[8] = {3, s->dims[0], s->dims[1], s->dims[2], 1, 1, 1, 1};
    nifti_image *nim = nifti_make_new_nim(dims, datatype, 1);
    nifti_dmat44 m;
    memset(&m, 0, sizeof m);
    static const double lps_to_ras[3] = {-1, -1, 1};
    for (int r = 0; r < 3; r++) {
        for (int a = 0; a < 3; a++)
            m.m[r][a] = lps_to_ras[r] * s->step_lps[a][r];
        m.m[r][3] = lps_to_ras[r] * s->origin_lps[r];
    }
    m.m[3][3] = 1;
    for (int a = 0; a < 3; a++)
        nim->pixdim[a + 1] = s->spacing[a];
    nim->dx = s->spacing[0], nim->dy = s->spacing[1], nim->dz = s->spacing[2];
    if (sform) {
        nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
        nim->sto_xyz = m;
    }
    if (qform) {
        double dx, dy, dz;
        nim->qform_code = NIFTI_XFORM_SCANNER_ANAT;
        nifti_dmat44_to_quatern(m, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d,
                                &nim->qoffset_x, &nim->qoffset_y, &nim->qoffset_z, &dx, &dy, &dz,
                                &nim->qfac);
    }
    return nim;
}

static inline void ft_fill_s16(nifti_image *nim, const ft_stored *s)
{
    memcpy(nim->data, s->data, sizeof s->data);
}

static inline int ft_write(nifti_image *nim, const char *name, int nifti_type)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", work, name);
    nim->nifti_type = nifti_type;
    if (nifti_set_filenames(nim, path, 0, 1) != 0) {
        fprintf(stderr, "cannot name %s\n", path);
        io_failures++;
        return -1;
    }
    nifti_image_write(nim);
    return 0;
}

#endif
