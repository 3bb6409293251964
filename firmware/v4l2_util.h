/* V4L2 helpers shared by the capture source, `voxlum capture --list` and the producer. */
#ifndef VL_V4L2_UTIL_H
#define VL_V4L2_UTIL_H

#include <stddef.h>
#include <stdint.h>

/* ioctl, retried on EINTR. */
int vl_v4l2_ioctl(int fd, unsigned long req, void *arg);

/* "GREY", "Y16 " as "Y16", big-endian variants with a trailing "-BE". */
const char *vl_fourcc_str(uint32_t fourcc, char buf[16]);
/* "GREY", "Y10", "Y12", "Y16" (case-insensitive; a 4-char code is taken as it is). 0 if bad. */
uint32_t vl_fourcc_parse(const char *name);

/* The formats voxlum can turn into slices: 1 byte per pixel (GREY) or 2 (Y10, Y12, Y16,
 * little-endian samples in the low bits). Returns bytes per pixel, 0 if unusable. */
unsigned vl_v4l2_usable_bpp(uint32_t fourcc);

/* Selects the input (capture) or output whose name starts with `name`, or whose index
 * is `name` when it is a number. 0, or -1 with a message in err. */
int vl_v4l2_select_io(int fd, int output, const char *name, char *err, size_t errlen);
/* Sets the control called `name` (as VIDIOC_QUERYCTRL names it, or in v4l2-ctl's
 * lower_case_with_underscores spelling) to value. 0, or -1 with a message. */
int vl_v4l2_set_ctrl(int fd, const char *name, int32_t value, char *err, size_t errlen);
/* "NAME=VALUE" form of the above. */
int vl_v4l2_set_ctrl_str(int fd, const char *assignment, char *err, size_t errlen);

/* Describes what the device at path offers for buffer type `buf_type` (0: the device's
 * capture type): one line per format with its frame sizes. Appends to buf (NUL-ended). */
void vl_v4l2_describe_formats(int fd, uint32_t buf_type, char *buf, size_t len);
/* The same, short: formats with the same sizes share a line ("GREY Y16: sizes ..."). */
void vl_v4l2_summarise_formats(int fd, uint32_t buf_type, char *buf, size_t len);
/* Everything `voxlum capture --list` says about one device. 0, or -1 if it cannot open. */
int vl_v4l2_describe_device(const char *path, char *buf, size_t len);

#endif
