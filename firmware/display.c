/* Display specs: "fbdev:/dev/fbN" or "file:PATTERN" to the driver that takes them. */
#include <stdio.h>
#include <string.h>
#include "display.h"
#include "vl_error.h"

int vl_display_open(vl_display **out, const char *spec, uint32_t frame_w, uint32_t frame_h,
                    vl_format scene_format, char *err, size_t err_len)
{
    *out = NULL;
    if (!strncmp(spec, "fbdev:", 6) && spec[6])
        return vl_display_fbdev_open(out, spec + 6, err, err_len);
    if (!strncmp(spec, "file:", 5) && spec[5])
        return vl_display_file_open(out, spec + 5, frame_w, frame_h, scene_format, err, err_len);
    snprintf(err, err_len, "display '%s': expected fbdev:/dev/fbN or file:PATTERN", spec);
    return VL_ERR_ARG;
}

void vl_display_close(vl_display *d)
{
    if (d)
        d->ops->destroy(d);
}
