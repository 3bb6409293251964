/* One-line error messages for the io library. */
#include <stdarg.h>
#include <stdio.h>
#include "vl_io.h"

int vl_fail(vl_err *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}
