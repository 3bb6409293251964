/* Internal: empty-space skipping, the bricks' visibility under the frame's table and each
 * brick's distance to the nearest visible one. */
#ifndef VL_SKIP_H
#define VL_SKIP_H

#include <stddef.h>
#include <stdint.h>
#include "raycast.h"
#include "tf.h"
#include "volume.h"

typedef struct {
    uint8_t *empty;      /* 1 where the brick is invisible under the current table */
    uint8_t *empty_prev; /* the marks skip was computed from */
    uint8_t *skip;       /* 0: visible; d > 0: every brick within d - 1 is invisible */
    uint8_t *scratch;
    uint32_t *visible_prefix; /* running count of visible table entries */
    int valid;                /* skip holds the distances for empty_prev */
} vl_skip;

/* The memory for `bricks` bricks: 0, or -1 without memory (then vl_skip_free it). */
int vl_skip_init(vl_skip *k, size_t bricks);
void vl_skip_free(vl_skip *k);
/* The bytes vl_skip_init allocates for `bricks` bricks. */
size_t vl_skip_bytes(size_t bricks);
/* The marks and distances (k->skip) for bricks b under table tf as compositor m reads it
 * (every brick visible unless enabled); returns the value below which every sample is
 * invisible (0 when not skipping). */
uint32_t vl_skip_update(vl_skip *k, vl_bricks b, const vl_tf_table *tf, vl_compositor m,
                        int enabled);

#endif
