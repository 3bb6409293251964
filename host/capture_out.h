/* What `voxlum capture` writes: the assembled volume read back from the core, as NRRD. */
#ifndef VL_CAPTURE_OUT_H
#define VL_CAPTURE_OUT_H

#include <stdint.h>
#include "vl_io.h"
#include "volume.h"

/* Reads the volume's samples back through its value map into `type` (U8 or U16), x
 * fastest. Exact when the map is the type's full range (vl_value_map_for_type). */
int vl_capture_read_back(const vl_volume *v, vl_sample_type type, void *out);

/* Writes a detached NRRD header at nhdr_path and the raw samples (host byte order) next
 * to it, named like the header with ".raw" for its extension. */
int vl_capture_write_nrrd(const char *nhdr_path, const uint32_t dims[3], const double spacing[3],
                          vl_sample_type type, const void *data, vl_err *err);

#endif
