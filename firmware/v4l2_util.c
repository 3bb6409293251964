/* V4L2 helpers: fourcc names, inputs, controls and format listings. */
#define _DEFAULT_SOURCE
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include "v4l2_util.h"

int vl_v4l2_ioctl(int fd, unsigned long req, void *arg)
{
    int r;
    do
        r = ioctl(fd, req, arg);
    while (r < 0 && errno == EINTR);
    return r;
}

const char *vl_fourcc_str(uint32_t f, char buf[16])
{
    int n = 0;
    for (int i = 0; i < 4; i++) {
        unsigned char c = (f >> (8 * i)) & 0x7f;
        if (c == ' ' && i > 0)
            break;
        buf[n++] = (c >= 0x21 && c < 0x7f) ? (char)c : '?';
    }
    buf[n] = 0;
    if (f & (1u << 31))
        strcat(buf, "-BE");
    return buf;
}

uint32_t vl_fourcc_parse(const char *name)
{
    size_t n = strlen(name);
    if (n < 3 || n > 4)
        return 0;
    char c[4] = {' ', ' ', ' ', ' '};
    for (size_t i = 0; i < n; i++)
        c[i] = (char)toupper((unsigned char)name[i]);
    return v4l2_fourcc(c[0], c[1], c[2], c[3]);
}

unsigned vl_v4l2_usable_bpp(uint32_t fourcc)
{
    switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
        return 1;
    case V4L2_PIX_FMT_Y10:
    case V4L2_PIX_FMT_Y12:
    case V4L2_PIX_FMT_Y16:
        return 2;
    default:
        return 0;
    }
}

static void msg(char *err, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void msg(char *err, size_t len, const char *fmt, ...)
{
    if (!err || !len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
}

int vl_v4l2_select_io(int fd, int output, const char *name, char *err, size_t errlen)
{
    char *end;
    long want = strtol(name, &end, 10);
    int by_index = *name && !*end;
    char names[256] = "";
    for (uint32_t i = 0;; i++) {
        char nm[33];
        if (output) {
            struct v4l2_output o = {.index = i};
            if (vl_v4l2_ioctl(fd, VIDIOC_ENUMOUTPUT, &o))
                break;
            snprintf(nm, sizeof nm, "%s", (const char *)o.name);
        } else {
            struct v4l2_input in = {.index = i};
            if (vl_v4l2_ioctl(fd, VIDIOC_ENUMINPUT, &in))
                break;
            snprintf(nm, sizeof nm, "%s", (const char *)in.name);
        }
        size_t l = strlen(names);
        snprintf(names + l, sizeof names - l, "%s%u '%s'", i ? ", " : "", i, nm);
        if (by_index ? (long)i == want : !strncasecmp(nm, name, strlen(name))) {
            int idx = (int)i;
            if (vl_v4l2_ioctl(fd, output ? VIDIOC_S_OUTPUT : VIDIOC_S_INPUT, &idx)) {
                msg(err, errlen, "cannot select %s %u '%s': %s", output ? "output" : "input", i, nm,
                    strerror(errno));
                return -1;
            }
            return 0;
        }
    }
    msg(err, errlen, "no %s '%s' (it has: %s)", output ? "output" : "input", name,
        names[0] ? names : "none");
    return -1;
}

/* "Loop Video" -> "loop_video", as v4l2-ctl spells control names. */
static void ctrl_key(const char *in, char *out, size_t len)
{
    size_t n = 0;
    int sep = 0;
    for (; *in && n + 1 < len; in++) {
        if (isalnum((unsigned char)*in)) {
            if (sep && n)
                out[n++] = '_';
            if (n + 1 < len)
                out[n++] = (char)tolower((unsigned char)*in);
            sep = 0;
        } else {
            sep = 1;
        }
    }
    out[n] = 0;
}

int vl_v4l2_set_ctrl(int fd, const char *name, int32_t value, char *err, size_t errlen)
{
    char want[64], have[64];
    ctrl_key(name, want, sizeof want);
    struct v4l2_queryctrl q = {.id = V4L2_CTRL_FLAG_NEXT_CTRL};
    while (!vl_v4l2_ioctl(fd, VIDIOC_QUERYCTRL, &q)) {
        ctrl_key((const char *)q.name, have, sizeof have);
        if (!strcmp(want, have) && q.type != V4L2_CTRL_TYPE_CTRL_CLASS) {
            struct v4l2_control c = {.id = q.id, .value = value};
            if (vl_v4l2_ioctl(fd, VIDIOC_S_CTRL, &c)) {
                msg(err, errlen, "control '%s' = %d: %s", (const char *)q.name, (int)value,
                    strerror(errno));
                return -1;
            }
            return 0;
        }
        q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
    }
    msg(err, errlen, "no control '%s'", name);
    return -1;
}

int vl_v4l2_set_ctrl_str(int fd, const char *assignment, char *err, size_t errlen)
{
    const char *eq = strchr(assignment, '=');
    char name[64];
    if (!eq || eq == assignment || (size_t)(eq - assignment) >= sizeof name) {
        msg(err, errlen, "control '%s': expected NAME=VALUE", assignment);
        return -1;
    }
    memcpy(name, assignment, (size_t)(eq - assignment));
    name[eq - assignment] = 0;
    char *end;
    long v = strtol(eq + 1, &end, 0);
    if (!eq[1] || *end) {
        msg(err, errlen, "control '%s': value is not a number", assignment);
        return -1;
    }
    return vl_v4l2_set_ctrl(fd, name, (int32_t)v, err, errlen);
}

static void append(char *buf, size_t len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void append(char *buf, size_t len, const char *fmt, ...)
{
    size_t l = strlen(buf);
    if (l + 1 >= len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + l, len - l, fmt, ap);
    va_end(ap);
}

static uint32_t capture_type(int fd)
{
    struct v4l2_capability cap;
    memset(&cap, 0, sizeof cap);
    if (vl_v4l2_ioctl(fd, VIDIOC_QUERYCAP, &cap))
        return V4L2_BUF_TYPE_VIDEO_CAPTURE;
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (caps & V4L2_CAP_VIDEO_CAPTURE)
        return V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)
        return V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
    if (caps & V4L2_CAP_VIDEO_OUTPUT)
        return V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (caps & V4L2_CAP_META_CAPTURE)
        return V4L2_BUF_TYPE_META_CAPTURE;
    return V4L2_BUF_TYPE_VIDEO_CAPTURE;
}

static void describe_sizes(int fd, uint32_t fourcc, char *buf, size_t len)
{
    buf[0] = 0;
    struct v4l2_frmsizeenum fs = {.index = 0, .pixel_format = fourcc};
    if (vl_v4l2_ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs)) {
        append(buf, len, " (sizes: not enumerated)");
        return;
    }
    if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        append(buf, len, " sizes");
        do
            append(buf, len, " %ux%u", fs.discrete.width, fs.discrete.height);
        while (++fs.index < 64 && !vl_v4l2_ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs));
    } else {
        append(buf, len, " sizes %ux%u..%ux%u step %u,%u", fs.stepwise.min_width,
               fs.stepwise.min_height, fs.stepwise.max_width, fs.stepwise.max_height,
               fs.stepwise.step_width, fs.stepwise.step_height);
    }
}

void vl_v4l2_describe_formats(int fd, uint32_t buf_type, char *buf, size_t len)
{
    if (!buf_type)
        buf_type = capture_type(fd);
    struct v4l2_fmtdesc d = {.type = buf_type};
    char s[16];
    for (d.index = 0; !vl_v4l2_ioctl(fd, VIDIOC_ENUM_FMT, &d); d.index++) {
        char sizes[1024];
        describe_sizes(fd, d.pixelformat, sizes, sizeof sizes);
        append(buf, len, "    [%u] %-6s '%s'%s%s\n", d.index, vl_fourcc_str(d.pixelformat, s),
               (const char *)d.description, vl_v4l2_usable_bpp(d.pixelformat) ? " (usable)" : "",
               sizes);
    }
    if (d.index == 0)
        append(buf, len, "    (no formats)\n");
}

void vl_v4l2_summarise_formats(int fd, uint32_t buf_type, char *buf, size_t len)
{
    if (!buf_type)
        buf_type = capture_type(fd);
    struct v4l2_fmtdesc d = {.type = buf_type};
    char s[16], prev[1024] = "", sizes[1024];
    int open_line = 0;
    for (d.index = 0; !vl_v4l2_ioctl(fd, VIDIOC_ENUM_FMT, &d); d.index++) {
        describe_sizes(fd, d.pixelformat, sizes, sizeof sizes);
        if (open_line && !strcmp(sizes, prev)) {
            append(buf, len, " %s", vl_fourcc_str(d.pixelformat, s));
            continue;
        }
        if (open_line)
            append(buf, len, ":%s\n", prev);
        append(buf, len, "    %s", vl_fourcc_str(d.pixelformat, s));
        snprintf(prev, sizeof prev, "%s", sizes);
        open_line = 1;
    }
    if (open_line)
        append(buf, len, ":%s\n", prev);
    else
        append(buf, len, "    (no formats)\n");
}

int vl_v4l2_describe_device(const char *path, char *buf, size_t len)
{
    int fd = open(path, O_RDWR | O_NONBLOCK);
    if (fd < 0) {
        append(buf, len, "%s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    struct v4l2_capability cap;
    memset(&cap, 0, sizeof cap);
    if (vl_v4l2_ioctl(fd, VIDIOC_QUERYCAP, &cap)) {
        append(buf, len, "%s: not a V4L2 device: %s\n", path, strerror(errno));
        close(fd);
        return -1;
    }
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    append(buf, len, "%s: %s (driver %s, bus %s), caps 0x%08x:%s%s%s%s%s\n", path,
           (const char *)cap.card, (const char *)cap.driver, (const char *)cap.bus_info, caps,
           caps & V4L2_CAP_VIDEO_CAPTURE ? " capture" : "",
           caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE ? " capture-mplane" : "",
           caps & V4L2_CAP_VIDEO_OUTPUT ? " output" : "", caps & V4L2_CAP_TOUCH ? " touch" : "",
           caps & V4L2_CAP_STREAMING ? " streaming" : "");
    if (caps & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_OUTPUT)) {
        struct v4l2_input in = {.index = 0};
        int cur = -1;
        vl_v4l2_ioctl(fd, VIDIOC_G_INPUT, &cur);
        for (; !vl_v4l2_ioctl(fd, VIDIOC_ENUMINPUT, &in); in.index++)
            append(buf, len, "  input %u: %s%s\n", in.index, (const char *)in.name,
                   (int)in.index == cur ? " (current)" : "");
        struct v4l2_output out = {.index = 0};
        for (; !vl_v4l2_ioctl(fd, VIDIOC_ENUMOUTPUT, &out); out.index++)
            append(buf, len, "  output %u: %s\n", out.index, (const char *)out.name);
    }
    append(buf, len, "  formats:\n");
    vl_v4l2_describe_formats(fd, 0, buf, len);
    close(fd);
    return 0;
}
