/* Error codes shared by the core and the io library: 0 is success, negatives are errors. */
#ifndef VL_ERROR_H
#define VL_ERROR_H

enum {
    VL_OK = 0,
    VL_ERR_ARG = -1,    /* an argument is out of range or inconsistent */
    VL_ERR_NOMEM = -2,  /* an allocation failed */
    VL_ERR_IO = -3,     /* a read or write failed */
    VL_ERR_FORMAT = -4, /* input is malformed */
    VL_ERR_RANGE = -5,  /* a size or value is absurd or would overflow */
    VL_ERR_UNSUPPORTED = -6,
    VL_ERR_NO_DEVICE = -7,
    VL_ERR_NO_DATA = -8, /* nothing available yet; try again */
};

const char *vl_strerror(int code);

#endif
