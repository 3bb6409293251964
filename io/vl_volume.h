/* Volume-reader helpers beyond vl_io.h: shared by the readers, the fuzzer, tests and `voxlum info`. */
#ifndef VL_VOLUME_IO_H
#define VL_VOLUME_IO_H

#include <stdint.h>
#include <stddef.h>
#include <stdio.h>
#include "vl_io.h"

/* Reads a NRRD with attached data from memory; never touches the file system, so a
 * `data file:` field is an error. `name` is used in messages only. */
int vl_nrrd_parse_buffer(const void *buf, size_t len, const char *name, vl_raw_volume *out,
                         vl_err *err);

/* 1 when the file starts with "NRRD", 0 when it does not, negative when it cannot be read. */
int vl_volume_file_is_nrrd(const char *path, vl_err *err);

/* Checks dims against VL_MAX_DIM and VL_MAX_VOXELS without overflowing; on success
 * *bytes is the size of the samples. `name` prefixes the message. */
int vl_volume_check_dims(const char *name, const uint32_t dims[3], vl_sample_type type,
                         uint64_t *bytes, vl_err *err);

/* Spacings in VL_SPACING_MIN..VL_SPACING_MAX, within VL_SPACING_RATIO_MAX of each other. */
int vl_volume_check_spacing(const char *name, const double spacing[3], vl_err *err);

/* Whether sample_bytes plus the renderer's copy of padded_voxels fit under the memory
 * limit and the machine's memory; the message names both sizes. vl_volume_check_dims
 * calls it. */
int vl_volume_check_memory(const char *name, uint64_t sample_bytes, uint64_t padded_voxels,
                           vl_err *err);

/* Turns samples read in `file_endian` into host order and fills data_min/data_max;
 * NaN or infinite float samples are an error naming the first such voxel. */
int vl_volume_finish(const char *name, vl_raw_volume *v, vl_endian file_endian, vl_err *err);

/* ---- NIfTI, MetaImage and DICOM series next to NRRD (docs/formats.md) ---- */

typedef enum {
    VL_FILE_RAW,
    VL_FILE_NRRD,
    VL_FILE_NIFTI,
    VL_FILE_METAIMAGE,
    VL_FILE_DICOM
} vl_file_format;

/* Which reader a path is for: a folder is a DICOM series; otherwise the first bytes
 * ("NRRD", NIfTI's magic, "DICM", MetaImage keys) and then the name's ending decide;
 * anything else is raw. Negative when the path cannot be read. */
int vl_volume_file_format(const char *path, vl_file_format *out, vl_err *err);
const char *vl_file_format_name(vl_file_format f);

/* NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img) through nifti_clib (io/nifti.c). */
int vl_nifti_load(const char *path, vl_raw_volume *out, vl_err *err);

/* MetaImage: .mha (data inline) or .mhd with its data file (io/metaimage.c). */
int vl_metaimage_load(const char *path, vl_raw_volume *out, vl_err *err);
/* The same from memory; never touches the file system, so the data must be inline
 * (ElementDataFile = LOCAL). `name` is used in messages only. */
int vl_metaimage_parse_buffer(const void *buf, size_t len, const char *name, vl_raw_volume *out,
                              vl_err *err);

/* A DICOM series: every slice file in a folder, or the folder of the file given, with
 * the series of that file (io/dicom.h; VL_ERR_UNSUPPORTED when built without DICOM). */
int vl_dicom_load(const char *path, vl_raw_volume *out, vl_err *err);

/* Opens a reader's input: a regular file, else a one-line error (io/formats_open.c). */
FILE *vl_formats_open(const char *path, vl_err *err, int *rc);

/* The file's voxel-to-patient frame: axis[a] is the step from voxel to voxel along the
 * file's axis a, in millimetres in LPS (+x left, +y posterior, +z superior), origin the
 * centre of voxel (0,0,0) or NULL. Sets the spacing from the steps' lengths and, when
 * every axis is within VL_ORIENT_TILT_MAX of a patient axis, reorders and flips the
 * samples so that +x points left, +y superior and +z anterior (the renderer's front view,
 * docs/scene-format.md); an oblique volume is refused. `source` must be a static string. */
#define VL_ORIENT_TILT_MAX 1e-4
int vl_volume_orient(const char *name, vl_raw_volume *v, const double axis[3][3],
                     const double *origin, const char *source, vl_err *err);

/* Replaces stored values by slope * stored + intercept (a file's rescale), in the
 * narrowest integer type that holds every result exactly, else float32 (float64 for
 * 32-bit and float64 sources); refreshes data_min and data_max. */
int vl_volume_rescale(const char *name, vl_raw_volume *v, double slope, double intercept,
                      vl_err *err);

/* Writes v as a NRRD file with attached raw data: spacing, orientation (space LPS,
 * space directions and origin) and values as read (host/cmd_convert.c). */
int vl_nrrd_save(const char *path, const vl_raw_volume *v, vl_err *err);

#endif
