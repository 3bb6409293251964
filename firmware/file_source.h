/* The file source: slices from a volume file or a numbered series of slice files. */
#ifndef VL_FILE_SOURCE_H
#define VL_FILE_SOURCE_H

#include <stdint.h>
#include "vl_io.h"
#include "slice_ring.h"

/*
 * Three ways to feed a volume from files, all through the slice inbox:
 *   - replay: a volume file (anything vl_volume_file_load reads) sent slice by slice at
 *     rate_hz slices per second, once or looping; a headerless raw file of integers (16
 *     bits at most) is read a slice at a time when it is due, not held whole;
 *   - series: one file per slice, named by a printf pattern with one integer conversion
 *     ("quarter.%d", first index 1), each a headerless raw slice read when it is due,
 *     so a missing or short file shows up as a dropped slice, not as a stop;
 *   - whole: rate_hz = 0 sends every slice at once, on the first pump.
 * Sequence numbers run on across loops, so each loop is z = 0..depth-1 again with
 * seq = loop * depth + z.
 */
typedef struct {
    double rate_hz; /* slices per second; 0 = all slices at once (default 0) */
    int loop;       /* 1: start again after the last slice (default 0: once) */
} vl_file_source_config;

typedef struct {
    uint32_t dims[3];
    double spacing[3];
    vl_sample_type type;
    double data_min, data_max; /* replay: of the file; series: of the type */
} vl_file_source_info;

typedef struct vl_file_source vl_file_source;

void vl_file_source_config_defaults(vl_file_source_config *c);

/* A volume file; sv as in a scene's [volume] section (only sv->file is needed for NRRD). */
int vl_file_source_open_volume(vl_file_source **out, const vl_scene_volume *sv,
                               const vl_file_source_config *cfg, vl_err *err);
/* A series: pattern with one %d (or %0Nd), files first .. first+count-1 in z order, each
 * dims[0] x dims[1] samples of type in byte order endian. */
int vl_file_source_open_series(vl_file_source **out, const char *pattern, int first, uint32_t count,
                               const uint32_t dims_xy[2], vl_sample_type type, vl_endian endian,
                               const double spacing[3], const vl_file_source_config *cfg,
                               vl_err *err);
void vl_file_source_close(vl_file_source *fs);

vl_file_source_info vl_file_source_get_info(const vl_file_source *fs);

/* Offers the inbox every slice due by now_us that it has room for (the rest wait for the
 * next call; the first call starts the clock).
 * Returns the number offered (dropped ones included), 0 if none is due yet, or
 * VL_ERR_NO_DATA once a non-looping source has sent its last slice. A series file that
 * cannot be read is offered as a zero-byte slice, which the inbox counts as dropped;
 * its message is kept for vl_file_source_last_error. */
int vl_file_source_pump(vl_file_source *fs, vl_slice_inbox *ib, uint64_t now_us);
/* Microseconds from now_us until the next slice is due (0 if due now, UINT64_MAX if done). */
uint64_t vl_file_source_wait_us(const vl_file_source *fs, uint64_t now_us);
const char *vl_file_source_last_error(const vl_file_source *fs);

#endif
