/* libFuzzer target: a board file (firmware/board.c over io/ini.c), then a --source option
 * list over the board it gave. The input is the file's text up to the first NUL, then the
 * spec. Whatever they hold: an error is one line, a failed option list leaves the board
 * as it was, and every text field the parser filled stays NUL-terminated; otherwise abort. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "board.h"
#include "vl_error.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static vl_board board, before;
static vl_knob_config knobs;

static void check_terminated(const vl_board *b)
{
    if (!memchr(b->name, 0, sizeof b->name) || !memchr(b->cpu, 0, sizeof b->cpu) ||
        !memchr(b->display_device, 0, sizeof b->display_device) ||
        !memchr(b->connector, 0, sizeof b->connector) ||
        !memchr(b->source_device, 0, sizeof b->source_device) ||
        !memchr(b->input, 0, sizeof b->input) || b->n_ctrls > VL_BOARD_MAX_CTRLS)
        abort();
    for (uint32_t i = 0; i < b->n_ctrls; i++)
        if (!memchr(b->ctrls[i], 0, sizeof b->ctrls[i]) || !strchr(b->ctrls[i], '='))
            abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512], spec[1024], dev[VL_PATH_MAX];
    const uint8_t *nul = memchr(data, 0, size);
    size_t text_len = nul ? (size_t)(nul - data) : size;
    vl_board_defaults(&board);
    vl_knob_config_defaults(&knobs);
    if (vl_board_parse(&board, &knobs, (const char *)data, text_len, "fuzz", err, sizeof err)) {
        if (!memchr(err, '\0', sizeof err) || strchr(err, '\n'))
            abort();
        return 0;
    }
    check_terminated(&board);
    if (!nul)
        return 0;
    size_t n = size - text_len - 1;
    if (n >= sizeof spec)
        n = sizeof spec - 1;
    memcpy(spec, nul + 1, n);
    spec[n] = '\0';
    memcpy(&before, &board, sizeof board);
    vl_err e = {{0}};
    if (vl_board_source_options(&board, spec, dev, sizeof dev, &e)) {
        if (strchr(e.msg, '\n') || memcmp(&before, &board, sizeof board))
            abort();
        return 0;
    }
    if (!memchr(dev, 0, sizeof dev))
        abort();
    check_terminated(&board);
    return 0;
}
