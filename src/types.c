/* Sample types and error strings: the vocabulary every other file uses. */
#include <string.h>
#include "vl_types.h"
#include "vl_error.h"

static const struct {
    const char *name;
    size_t size;
} type_info[VL_TYPE_COUNT] = {
    [VL_U8] = {"uint8", 1},    [VL_S8] = {"int8", 1},     [VL_U16] = {"uint16", 2},
    [VL_S16] = {"int16", 2},   [VL_U32] = {"uint32", 4},  [VL_S32] = {"int32", 4},
    [VL_F32] = {"float32", 4}, [VL_F64] = {"float64", 8},
};

size_t vl_type_size(vl_sample_type t)
{
    return (unsigned)t < VL_TYPE_COUNT ? type_info[t].size : 0;
}

const char *vl_type_name(vl_sample_type t)
{
    return (unsigned)t < VL_TYPE_COUNT ? type_info[t].name : NULL;
}

/* Scene names first, then the spellings NRRD allows for the same types. */
static const struct {
    const char *name;
    vl_sample_type type;
} aliases[] = {
    {"uint8", VL_U8},
    {"int8", VL_S8},
    {"uint16", VL_U16},
    {"int16", VL_S16},
    {"uint32", VL_U32},
    {"int32", VL_S32},
    {"float32", VL_F32},
    {"float64", VL_F64},
    {"uchar", VL_U8},
    {"unsigned char", VL_U8},
    {"uint8_t", VL_U8},
    {"signed char", VL_S8},
    {"int8_t", VL_S8},
    {"char", VL_S8},
    {"ushort", VL_U16},
    {"unsigned short", VL_U16},
    {"unsigned short int", VL_U16},
    {"uint16_t", VL_U16},
    {"short", VL_S16},
    {"short int", VL_S16},
    {"signed short", VL_S16},
    {"signed short int", VL_S16},
    {"int16_t", VL_S16},
    {"uint", VL_U32},
    {"unsigned int", VL_U32},
    {"uint32_t", VL_U32},
    {"int", VL_S32},
    {"signed int", VL_S32},
    {"int32_t", VL_S32},
    {"float", VL_F32},
    {"double", VL_F64},
};

int vl_type_parse(const char *name, vl_sample_type *out)
{
    for (size_t i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
        if (strcmp(name, aliases[i].name) == 0) {
            *out = aliases[i].type;
            return 0;
        }
    return -1;
}

const char *vl_strerror(int code)
{
    switch (code) {
    case VL_OK:
        return "success";
    case VL_ERR_ARG:
        return "invalid argument";
    case VL_ERR_NOMEM:
        return "out of memory";
    case VL_ERR_IO:
        return "input/output error";
    case VL_ERR_FORMAT:
        return "malformed input";
    case VL_ERR_RANGE:
        return "value out of range";
    case VL_ERR_UNSUPPORTED:
        return "not supported";
    case VL_ERR_NO_DEVICE:
        return "no such device";
    case VL_ERR_NO_DATA:
        return "no data yet";
    default:
        return "unknown error";
    }
}
