/* What the voxlum subcommands share: loading a scene with overrides, its volume, a frame. */
#ifndef VL_CLI_H
#define VL_CLI_H

#include <stdio.h>
#include "vl_io.h"
#include "render.h"
#include "volume.h"

/* A loaded scene, ready to render: the scene, its raw volume and the core volume. */
typedef struct {
    char path[VL_PATH_MAX];
    char dir[VL_PATH_MAX]; /* directory of the scene file */
    vl_scene scene;
    vl_raw_volume raw;
    vl_volume *volume;
} vl_cli_scene;

/* Loads the scene file, applies the --set overrides (sets[0..n_sets)), loads its
 * volume. Prints one line to stderr and returns non-zero on failure. */
int vl_cli_scene_open(vl_cli_scene *cs, const char *path, char **sets, int n_sets);
void vl_cli_scene_close(vl_cli_scene *cs);

/* Collects "--set section.key=value" and "--set=..." arguments; returns the count. */
int vl_cli_collect_sets(int argc, char **argv, char **sets, int max_sets);

/* Creates a renderer for the scene's image and prepares its frame; on failure prints one
 * line, prefixed "voxlum CMD: ", saying which limit or key is the reason, and returns 1. */
int vl_cli_renderer_open(vl_renderer **r, const vl_cli_scene *cs, const char *cmd);

/* A frame in which every pixel is the background is almost always a mistake (a transfer
 * function that misses the data, a camera that misses the volume): says so on stderr in one
 * line, with the data range and the transfer function's span. rgb: n pixels, 3 floats each. */
void vl_cli_warn_if_empty(const char *cmd, const vl_cli_scene *cs, const float *rgb, size_t n);

/* Renders a prepared frame on `threads` threads (0 = one per core). Returns samples. */
uint64_t vl_cli_render_frame(vl_renderer *r, uint32_t threads);
uint32_t vl_cli_cpu_count(void);

double vl_cli_now_ms(void);

/* The whole file, NUL-terminated (len excludes the NUL); free() it. 0 or -1. */
int vl_cli_read_file(const char *path, char **out, size_t *len);
/* The same with the reason in err (a FIFO, a device, too large, unreadable): `what` names
 * the file's role in the message. */
int vl_cli_load_text(const char *path, const char *what, char **out, size_t *len, vl_err *err);

/* Every subcommand: argv[0] is the subcommand's name. */
typedef int (*vl_cmd_fn)(int argc, char **argv);
int vl_cmd_render(int argc, char **argv);
int vl_cmd_reference(int argc, char **argv);
int vl_cmd_info(int argc, char **argv);
int vl_cmd_bench(int argc, char **argv);
int vl_cmd_compare(int argc, char **argv);
int vl_cmd_accuracy(int argc, char **argv);
int vl_cmd_capture(int argc, char **argv);
int vl_cmd_knobs(int argc, char **argv);
int vl_cmd_kiosk(int argc, char **argv);
int vl_cmd_convert(int argc, char **argv);
/* One raw-volume option (--dims, --type, --endian, --skip, --spacing; host/cmd_info.c) of
 * `voxlum cmd` into sv: 0, 1 when it was bad (reported), -1 when argv[*i] is none of them. */
int vl_cli_volume_opt(const char *cmd, int argc, char **argv, int *i, vl_scene_volume *sv);

#endif
