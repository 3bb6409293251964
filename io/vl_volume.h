/* Volume-reader helpers beyond vl_io.h: shared by the readers, the fuzzer, tests and `voxlum info`. */
#ifndef VL_VOLUME_IO_H
#define VL_VOLUME_IO_H

#include <stdint.h>
#include <stddef.h>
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

#endif
