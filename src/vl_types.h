/* Small enumerations shared by the core, the io library and the tools. */
#ifndef VL_TYPES_H
#define VL_TYPES_H

#include <stddef.h>
#include <stdint.h>

typedef enum {
    VL_U8,
    VL_S8,
    VL_U16,
    VL_S16,
    VL_U32,
    VL_S32,
    VL_F32,
    VL_F64,
    VL_TYPE_COUNT
} vl_sample_type;

typedef enum { VL_ENDIAN_LITTLE, VL_ENDIAN_BIG } vl_endian;

/* Bytes per voxel of a sample type. */
size_t vl_type_size(vl_sample_type t);
/* Name as the scene file spells it ("uint8", "int16", ..., "float32"); NULL if invalid. */
const char *vl_type_name(vl_sample_type t);
/* Parse a type name: scene names and NRRD's ("uchar", "unsigned short", ...). 0 or -1. */
int vl_type_parse(const char *name, vl_sample_type *out);

#endif
