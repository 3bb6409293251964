/* HID descriptor parser and report decoder on the real descriptors in tests/data/hid, the
 * sample reports quoted with them, the built-in layouts and synthetic edge cases.
 * usage: test_knobs_hid DATA_DIR */
#include "knob_check.h"
#include "vl_error.h"

static const char *data_dir = ".";
static vl_hid_dev dev; /* large */

static size_t load(const char *name, uint8_t *buf, size_t cap)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.rdesc.bin", data_dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        check_failures++;
        return 0;
    }
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

static size_t hex(const char *s, uint8_t *out)
{
    size_t n = 0;
    unsigned v;
    int k;
    while (sscanf(s, " %2x%n", &v, &k) == 1) {
        out[n++] = (uint8_t)v;
        s += k;
    }
    return n;
}

/* Decodes one report and renders its events as text, e.g. "turn 0 +1; press 0.3". */
static const char *decode(const char *report_hex)
{
    static char text[512];
    uint8_t rep[128];
    vl_knob_event ev[16];
    size_t len = hex(report_hex, rep);
    int n = vl_hid_dev_decode(&dev, rep, len, 1000, 0, ev, 16);
    text[0] = 0;
    for (int i = 0; i < n; i++) {
        size_t at = strlen(text);
        if (ev[i].kind == VL_KNOB_TURN)
            snprintf(text + at, sizeof text - at, "%sturn %u %+d", i ? "; " : "", ev[i].knob,
                     (int)ev[i].delta);
        else
            snprintf(text + at, sizeof text - at, "%s%s %u.%u", i ? "; " : "",
                     vl_knob_kind_name(ev[i].kind), ev[i].knob, ev[i].button);
    }
    return text;
}

#define CHECK_DECODE(hexstr, expect)                                                               \
    do {                                                                                           \
        const char *got_ = decode(hexstr);                                                         \
        if (strcmp(got_, expect)) {                                                                \
            fprintf(stderr, "%s:%d: report %s gave '%s', expected '%s'\n", __FILE__, __LINE__,     \
                    hexstr, got_, expect);                                                         \
            check_failures++;                                                                      \
        }                                                                                          \
    } while (0)

static const vl_hid_control *find_control(const vl_hid_desc *d, uint32_t usage, uint8_t id)
{
    for (uint32_t i = 0; i < d->n_controls; i++)
        if (d->controls[i].usage == usage && d->controls[i].report_id == id)
            return &d->controls[i];
    return NULL;
}

static int init_file(const char *name, uint16_t vid, uint16_t pid)
{
    static uint8_t buf[4096];
    size_t n = load(name, buf, sizeof buf);
    return vl_hid_dev_init(&dev, vid, pid, buf, n);
}

static void test_dial2_pad(void)
{
    CHECK_EQ(init_file("huion_dial2_pad_256c_0060", 0x256c, 0x0060), 1);
    const vl_hid_desc *d = &dev.desc;
    CHECK(d->uses_report_ids);
    CHECK_EQ(d->n_applications, 2);
    CHECK_EQ(d->applications[0], VL_HID_USAGE(0x01, 0x0e));
    CHECK_EQ(d->applications[1], VL_HID_USAGE(0x01, 0x06));
    CHECK_EQ(vl_hid_desc_report_bytes(d, 17), 9);
    CHECK_EQ(vl_hid_desc_report_bytes(d, 3), 8);
    const vl_hid_control *dial = find_control(d, VL_HID_GD_DIAL, 17);
    CHECK(dial != NULL);
    if (dial) {
        CHECK_EQ(dial->bit_offset, 16); /* bytes 2-3 */
        CHECK_EQ(dial->bit_size, 16);
        CHECK_EQ(dial->flags, VL_HID_IN_VARIABLE | VL_HID_IN_RELATIVE);
        CHECK_EQ(dial->logical_min, -32768);
        CHECK_EQ(dial->logical_max, 32767);
        CHECK_EQ(dial->application, VL_HID_USAGE(0x01, 0x0e));
    }
    const vl_hid_control *b1 = find_control(d, VL_HID_USAGE(0x09, 1), 17);
    CHECK(b1 && b1->bit_offset == 8 && b1->bit_size == 1);
    const vl_hid_control *touch = find_control(d, VL_HID_USAGE(0x0d, 0x33), 17);
    CHECK(touch && touch->bit_offset == 9);
    const vl_hid_control *lctrl = find_control(d, VL_HID_USAGE(0x07, 0xe0), 3);
    CHECK(lctrl && lctrl->bit_offset == 8);
    CHECK_EQ(d->n_arrays, 1);
    CHECK_EQ(d->arrays[0].report_id, 3);
    CHECK_EQ(d->arrays[0].bit_offset, 16);
    CHECK_EQ(d->arrays[0].count, 6);
    CHECK_EQ(d->arrays[0].n_usages, 256);
    CHECK_EQ(dev.n_rotaries, 1);
    CHECK_EQ(dev.n_buttons, 7); /* the dial's button and six pad buttons as key chords */

    CHECK_DECODE("11 00 01 00 00 00 00 00 00", "turn 0 +1");
    CHECK_DECODE("11 00 ff ff 00 00 00 00 00", "turn 0 -1");
    CHECK_DECODE("11 00 00 00 00 00 00 00 00", "");
    CHECK_DECODE("11 00 2c 01 00 00 00 00 00", "turn 0 +300");
    CHECK_DECODE("11 01 00 00 00 00 00 00 00", "press 0.0");
    CHECK_DECODE("11 03 ff ff 00 00 00 00 00", "turn 0 -1"); /* held, touched */
    CHECK_DECODE("11 00 00 00 00 00 00 00 00", "release 0.0");
    CHECK_DECODE("11 02 00 00 00 00 00 00 00", ""); /* touch alone is no button */
    CHECK_DECODE("03 00 00 00 00 00 00 00", "");
    CHECK_DECODE("03 00 05 00 00 00 00 00", "press 0.1");
    CHECK_DECODE("03 00 00 00 00 00 00 00", "release 0.1");
    CHECK_DECODE("03 00 08 00 00 00 00 00", "press 0.2");
    CHECK_DECODE("03 00 0c 00 00 00 00 00", "release 0.2; press 0.3");
    CHECK_DECODE("03 00 e0 16 00 00 00 00", "release 0.3; press 0.4");
    CHECK_DECODE("03 00 2c 00 00 00 00 00", "release 0.4; press 0.5");
    CHECK_DECODE("03 00 e0 e2 1d 00 00 00", "release 0.5; press 0.6");
    CHECK_DECODE("03 00 00 00 00 00 00 00", "release 0.6");
    CHECK_DECODE("05 00 01 00 00 00 00 00", ""); /* undeclared report ID */
    CHECK_DECODE("11 00 01", "");                /* too short for the dial */
}

static void test_dial2_pen_and_vendor(void)
{
    CHECK_EQ(init_file("huion_dial2_pen_256c_0060", 0x256c, 0x0060), 0);
    const vl_hid_desc *d = &dev.desc;
    CHECK_EQ(d->applications[0], VL_HID_USAGE(0x0d, 0x02));
    const vl_hid_control *x = find_control(d, VL_HID_USAGE(0x01, 0x30), 10);
    CHECK(x && x->bit_offset == 16 && x->bit_size == 16 && x->logical_max == 32767);
    const vl_hid_control *p = find_control(d, VL_HID_USAGE(0x0d, 0x30), 10);
    CHECK(p && p->bit_offset == 48 && p->logical_max == 8191);
    const vl_hid_control *tilt = find_control(d, VL_HID_USAGE(0x0d, 0x3e), 10);
    CHECK(tilt && tilt->bit_offset == 72 && tilt->logical_min == -127);
    CHECK_EQ(vl_hid_desc_report_bytes(d, 10), 10);
    CHECK_DECODE("0a c1 00 10 00 10 00 01 00 00", "");

    CHECK_EQ(init_file("huion_vendor_256c", 0x256c, 0x0069), 0);
    CHECK_EQ(dev.desc.n_controls, 0); /* one 88-bit blob: nothing to decode */
    CHECK_EQ(vl_hid_desc_report_bytes(&dev.desc, 8), 12);
    CHECK(vl_hid_desc_has_usage(&dev.desc, VL_HID_USAGE(0xff00, 0x01)));
}

static void test_k20(void)
{
    CHECK_EQ(init_file("huion_keydial_k20_puck_256c_0069", 0x256c, 0x0069), 1);
    CHECK_EQ(dev.desc.n_applications, 1);
    CHECK_EQ(vl_hid_desc_report_bytes(&dev.desc, 17), 9);
    CHECK_DECODE("11 00 01 00 00 00 00 00 00", "turn 0 +1");
    CHECK_DECODE("11 01 fe ff 00 00 00 00 00", "turn 0 -2; press 0.0");
    CHECK_DECODE("11 00 00 00 00 00 00 00 00", "release 0.0");

    /* The pad: keyboard, consumer array, and a mouse whose Wheel is the knob. */
    CHECK_EQ(init_file("huion_keydial_k20_pad_256c_0069", 0x256c, 0x0069), 2);
    const vl_hid_desc *d = &dev.desc;
    CHECK_EQ(d->n_applications, 3);
    CHECK_EQ(d->applications[2], VL_HID_USAGE(0x01, 0x02));
    CHECK_EQ(vl_hid_desc_report_bytes(d, 3), 8);
    CHECK_EQ(vl_hid_desc_report_bytes(d, 4), 3);
    CHECK_EQ(vl_hid_desc_report_bytes(d, 5), 7);
    const vl_hid_control *w = find_control(d, VL_HID_GD_WHEEL, 5);
    CHECK(w && w->bit_offset == 48 && w->bit_size == 8 && w->logical_min == -127 &&
          (w->flags & VL_HID_IN_RELATIVE));
    const vl_hid_control *y = find_control(d, VL_HID_USAGE(0x01, 0x31), 5);
    CHECK(y && y->bit_offset == 32 && y->bit_size == 16 && y->logical_min == -32768);
    const vl_hid_control *b5 = find_control(d, VL_HID_USAGE(0x09, 5), 5);
    CHECK(b5 && b5->bit_offset == 12);
    CHECK_EQ(d->n_arrays, 2);
    CHECK_EQ(d->arrays[1].report_id, 4);
    CHECK_EQ(d->arrays[1].bit_size, 16);
    CHECK_EQ(d->arrays[1].n_usages, 0x381);
    CHECK_EQ(dev.rot[0].kind, VL_HID_ROT_RELATIVE);
    CHECK_EQ(dev.rot[1].kind, VL_HID_ROT_UPDOWN);
    CHECK_DECODE("05 00 00 00 00 00 01", "turn 0 +1");
    CHECK_DECODE("05 00 00 00 00 00 ff", "turn 0 -1");
    CHECK_DECODE("05 00 05 00 07 00 00", ""); /* motion is not a knob */
    CHECK_DECODE("05 01 00 00 00 00 00", "press 0.0");
    CHECK_DECODE("05 10 00 00 00 00 02", "turn 0 +2; release 0.0; press 0.4");
    CHECK_DECODE("05 00 00 00 00 00 00", "release 0.4");
    CHECK_DECODE("04 e9 00", "turn 1 +1");
    CHECK_DECODE("04 e9 00", ""); /* still held: one detent */
    CHECK_DECODE("04 00 00", "");
    CHECK_DECODE("04 ea 00", "turn 1 -1");
    CHECK_DECODE("04 00 00", "");
}

static void test_ack05(void)
{
    CHECK_EQ(init_file("xppen_ack05_pad_wired_28bd_0202", 0x28bd, 0x0202), 1);
    const vl_hid_desc *d = &dev.desc;
    CHECK_EQ(vl_hid_desc_report_bytes(d, 9), 8);
    CHECK_EQ(vl_hid_desc_report_bytes(d, 6), 8);
    const vl_hid_control *pr = find_control(d, VL_HID_USAGE(0x0d, 0x30), 9);
    CHECK(pr && pr->bit_offset == 48 && pr->logical_max == 2047);
    CHECK_EQ(dev.n_rotaries, 0);
    CHECK_EQ(dev.n_chords, 4);
    CHECK_DECODE("06 00 00 00 00 00 00 00", "");
    CHECK_DECODE("06 01 57 00 00 00 00 00", "turn 0 +1");
    CHECK_DECODE("06 00 00 00 00 00 00 00", "");
    CHECK_DECODE("06 01 57 00 00 00 00 00", "turn 0 +1");
    CHECK_DECODE("06 01 57 00 00 00 00 00", ""); /* the same chord, held */
    CHECK_DECODE("06 01 56 00 00 00 00 00", "turn 0 -1");
    CHECK_DECODE("06 00 00 00 00 00 00 00", "");
    CHECK_DECODE("06 01 12 00 00 00 00 00", "press 0.1");
    CHECK_DECODE("06 00 3e 00 00 00 00 00", "release 0.1; press 0.3");
    CHECK_DECODE("06 01 12 3e 00 00 00 00", "press 0.1");
    CHECK_DECODE("06 00 00 00 00 00 00 00", "release 0.1; release 0.3");
    CHECK_DECODE("09 01 00 10 00 10 00 00", "press 0.0"); /* pen-style mouse button 1 */
    CHECK_DECODE("09 00 00 10 00 10 00 00", "release 0.0");
    /* Without the built-in rule the same descriptor is just a keyboard and a mouse. */
    static uint8_t buf[4096];
    size_t n = load("xppen_ack05_pad_wired_28bd_0202", buf, sizeof buf);
    CHECK_EQ(vl_hid_dev_init(&dev, 0x1234, 0x5678, buf, n), 0);
    CHECK_DECODE("06 01 57 00 00 00 00 00", "");
}

static void test_layouts(void)
{
    CHECK_EQ(vl_hid_dev_init(&dev, 0x077d, 0x0410, NULL, 0), 1);
    CHECK_EQ(dev.kind, VL_HID_LAYOUT_POWERMATE);
    CHECK_DECODE("00 01 00 00 00 00", "turn 0 +1");
    CHECK_DECODE("00 ff 00 00 00 00", "turn 0 -1");
    CHECK_DECODE("00 f9 00", "turn 0 -7");
    CHECK_DECODE("01 00 00", "press 0.0");
    CHECK_DECODE("01 03 00", "turn 0 +3");
    CHECK_DECODE("00 00 00", "release 0.0");
    CHECK_DECODE("01", "");

    CHECK_EQ(vl_hid_dev_init(&dev, 0x0b33, 0x0020, NULL, 0), 1);
    CHECK_EQ(dev.kind, VL_HID_LAYOUT_SHUTTLE);
    CHECK_EQ(dev.n_buttons, 5);
    CHECK_DECODE("00 fe 00 00 00", ""); /* first report: the jog's start position */
    CHECK_DECODE("00 ff 00 00 00", "turn 0 +1");
    CHECK_DECODE("00 00 00 00 00", "turn 0 +1"); /* 255 -> 0 wraps forwards */
    CHECK_DECODE("00 ff 00 00 00", "turn 0 -1"); /* 0 -> 255 wraps backwards */
    CHECK_DECODE("00 02 00 00 00", "turn 0 +3");
    CHECK_DECODE("03 02 00 00 00", ""); /* the shuttle ring alone */
    CHECK_DECODE("00 02 00 10 00", "press 0.0");
    CHECK_DECODE("00 02 00 00 01", "release 0.0; press 0.4");
    CHECK_DECODE("00 02 00 00 00", "release 0.4");
    CHECK_EQ(vl_hid_dev_init(&dev, 0x0b33, 0x0030, NULL, 0), 1);
    CHECK_DECODE("00 10 00 01 40", "press 0.0; press 0.14");
}

/* Descriptors written for the edge cases real devices have. */
static void test_synthetic(void)
{
    /* A vendor knob box (the devsim recipe's): relative bytes on a vendor page, no knob. */
    static const uint8_t vendor[] = {0x06, 0x00, 0xff, 0x09, 0x01, 0xa1, 0x01, 0x85, 0x01, 0x09,
                                     0x02, 0x15, 0x81, 0x25, 0x7f, 0x75, 0x08, 0x95, 0x04, 0x81,
                                     0x06, 0x09, 0x03, 0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95,
                                     0x08, 0x81, 0x02, 0x85, 0x02, 0x09, 0x04, 0x15, 0x00, 0x26,
                                     0xff, 0x00, 0x75, 0x08, 0x95, 0x02, 0x91, 0x02, 0xc0};
    CHECK_EQ(vl_hid_dev_init(&dev, 0x1209, 0xd5d5, vendor, sizeof vendor), 0);
    CHECK_EQ(dev.desc.n_controls, 12);
    CHECK_EQ(vl_hid_desc_report_bytes(&dev.desc, 1), 6);
    CHECK_EQ(vl_hid_desc_report_bytes(&dev.desc, 2), 1); /* output items lay out no input */

    /* No report IDs; a relative Dial declared 0..255 (two's complement in practice), an
     * absolute Wheel 0..99 that wraps, three buttons, Consumer Volume Up/Down bits. */
    static const uint8_t dial[] = {0x05, 0x01, 0x09, 0x0e, 0xa1, 0x01, 0x05, 0x01, 0x09, 0x37, 0x15,
                                   0x00, 0x26, 0xff, 0x00, 0x75, 0x08, 0x95, 0x01, 0x81, 0x06, 0x09,
                                   0x38, 0x15, 0x00, 0x25, 0x63, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
                                   0x05, 0x09, 0x19, 0x01, 0x29, 0x03, 0x15, 0x00, 0x25, 0x01, 0x75,
                                   0x01, 0x95, 0x03, 0x81, 0x02, 0x05, 0x0c, 0x09, 0xe9, 0x09, 0xea,
                                   0x95, 0x02, 0x81, 0x02, 0x95, 0x03, 0x81, 0x03, 0xc0};
    CHECK_EQ(vl_hid_dev_init(&dev, 0x1111, 0x2222, dial, sizeof dial), 3);
    CHECK(!dev.desc.uses_report_ids);
    CHECK_EQ(vl_hid_desc_report_bytes(&dev.desc, 0), 3);
    CHECK_EQ(dev.rot[0].kind, VL_HID_ROT_RELATIVE);
    CHECK_EQ(dev.rot[1].kind, VL_HID_ROT_ABSOLUTE);
    CHECK_EQ(dev.rot[2].kind, VL_HID_ROT_UPDOWN);
    CHECK_DECODE("fd 10 00", "turn 0 -3"); /* first Wheel value: no delta */
    CHECK_DECODE("02 12 00", "turn 0 +2; turn 1 +2");
    CHECK_DECODE("00 01 00", "turn 1 -17");
    CHECK_DECODE("00 62 00", "turn 1 -3"); /* 1 -> 98 wraps backwards */
    CHECK_DECODE("00 01 00", "turn 1 +3");
    CHECK_DECODE("00 01 05", "press 0.0; press 0.2");
    CHECK_DECODE("00 01 08", "release 0.0; release 0.2; turn 2 +1");
    CHECK_DECODE("00 01 00", "");
    CHECK_DECODE("00 01 10", "turn 2 -1");

    /* A consumer array with an explicit usage list (cheap volume knobs do this). */
    static const uint8_t vol[] = {0x05, 0x0c, 0x09, 0x01, 0xa1, 0x01, 0x85, 0x02, 0x15,
                                  0x01, 0x25, 0x03, 0x09, 0xe9, 0x09, 0xea, 0x09, 0xe2,
                                  0x75, 0x08, 0x95, 0x01, 0x81, 0x00, 0xc0};
    CHECK_EQ(vl_hid_dev_init(&dev, 0x1111, 0x3333, vol, sizeof vol), 1);
    CHECK_DECODE("02 01", "turn 0 +1");
    CHECK_DECODE("02 00", "");
    CHECK_DECODE("02 02", "turn 0 -1");
    CHECK_DECODE("02 03", ""); /* mute is neither */

    /* Push/Pop, a 4-byte usage, Usage Min/Max across pages, and a 12-bit field. */
    static const uint8_t misc[] = {0x05, 0x01, 0x09, 0x0e, 0xa1, 0x01, 0xa4, 0x0b, 0x37, 0x00, 0x01,
                                   0x00, 0x16, 0x00, 0xf8, 0x26, 0xff, 0x07, 0x75, 0x0c, 0x95, 0x01,
                                   0x81, 0x06, 0xb4, 0x75, 0x04, 0x95, 0x01, 0x81, 0x03, 0xc0};
    CHECK_EQ(vl_hid_dev_init(&dev, 1, 2, misc, sizeof misc), 1);
    CHECK_EQ(dev.desc.controls[0].bit_size, 12);
    CHECK_DECODE("ff 0f", "turn 0 -1");
    CHECK_DECODE("05 00", "turn 0 +5");

    /* Malformed descriptors are refused, never read past their end. */
    static const uint8_t truncated[] = {0x05, 0x01, 0x09, 0x37, 0x16, 0x00};
    static const uint8_t unbalanced[] = {0x05, 0x01, 0xa1, 0x01, 0x09, 0x37};
    static const uint8_t extra_end[] = {0xa1, 0x01, 0xc0, 0xc0};
    static const uint8_t pop_empty[] = {0xb4};
    static const uint8_t id_zero[] = {0x85, 0x00};
    static const uint8_t huge[] = {0x75, 0x20, 0x96, 0xff, 0xff, 0x81, 0x02};
    static vl_hid_desc d;
    CHECK_EQ(vl_hid_desc_parse(&d, truncated, sizeof truncated), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_desc_parse(&d, unbalanced, sizeof unbalanced), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_desc_parse(&d, extra_end, sizeof extra_end), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_desc_parse(&d, pop_empty, sizeof pop_empty), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_desc_parse(&d, id_zero, sizeof id_zero), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_desc_parse(&d, huge, sizeof huge), VL_ERR_FORMAT);
    CHECK_EQ(vl_hid_dev_init(&dev, 1, 2, truncated, sizeof truncated), 0);
    CHECK_DECODE("00 01 02", "");

    /* Bit extraction across bytes, signed and unsigned. */
    static const uint8_t bits[] = {0xf0, 0xff, 0x0f, 0x80};
    CHECK_EQ(vl_hid_extract(bits, 4, 4, 16, 0), 0xffff);
    CHECK_EQ(vl_hid_extract(bits, 4, 4, 16, 1), -1);
    CHECK_EQ(vl_hid_extract(bits, 4, 20, 12, 1), -2048);
    CHECK_EQ(vl_hid_extract(bits, 4, 0, 32, 0), (int32_t)0x800ffff0u);
    CHECK_EQ(vl_hid_extract(bits, 4, 24, 16, 0), 0); /* past the end */
}

/* Every line of sample_input_reports.txt decodes, and the dial/wheel samples as stated. */
static void test_sample_file(void)
{
    char path[1024], line[512];
    snprintf(path, sizeof path, "%s/sample_input_reports.txt", data_dir);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (!f)
        return;
    int lines = 0, turns = 0;
    int32_t sum = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || !strchr(line, '|'))
            continue;
        char *rep = strchr(line, '|') + 1, *bar = strchr(rep, '|');
        if (!bar)
            continue;
        *bar = 0;
        if (!strncmp(line, "huion_dial2", 11))
            init_file("huion_dial2_pad_256c_0060", 0x256c, 0x0060);
        else
            init_file("xppen_ack05_pad_wired_28bd_0202", 0x28bd, 0x0202);
        uint8_t r[64];
        vl_knob_event ev[16];
        size_t len = hex(rep, r);
        int n = vl_hid_dev_decode(&dev, r, len, 0, 0, ev, 16);
        for (int i = 0; i < n; i++)
            if (ev[i].kind == VL_KNOB_TURN) {
                turns++;
                sum += ev[i].delta;
            }
        lines++;
    }
    fclose(f);
    CHECK_EQ(lines, 15);
    CHECK_EQ(turns, 4); /* dial +1, dial -1, ACK05 wheel clockwise, counter-clockwise */
    CHECK_EQ(sum, 0);
}

/* Random and mutated descriptors and reports: never a crash, never a read past the end
 * (run under -DVL_SANITIZE=ON to see the latter). */
static void test_garbage(void)
{
    static uint8_t buf[4096], rep[64];
    size_t n = load("huion_keydial_k20_pad_256c_0069", buf, sizeof buf);
    uint32_t s = 777;
    vl_knob_event ev[32];
    for (int it = 0; it < 20000; it++) {
        uint8_t d[256];
        size_t len = 1 + (s >> 8) % sizeof d;
        for (size_t i = 0; i < len; i++) {
            s = s * 1103515245u + 12345u;
            d[i] = it & 1 ? (uint8_t)(s >> 16) : (i < n ? buf[i] : 0);
        }
        if (!(it & 1)) /* a real descriptor with a few bytes changed */
            for (int k = 0; k < 3; k++) {
                s = s * 1103515245u + 12345u;
                d[(s >> 16) % len] = (uint8_t)(s >> 8);
            }
        vl_hid_dev_init(&dev, 0x256c, (uint16_t)(it % 3 ? 0x0069 : 0x0060), d, len);
        for (int r = 0; r < 4; r++) {
            size_t rl = (s >> 4) % sizeof rep;
            for (size_t i = 0; i < rl; i++) {
                s = s * 1103515245u + 12345u;
                rep[i] = (uint8_t)(s >> 16);
            }
            CHECK(vl_hid_dev_decode(&dev, rep, rl, 0, 0, ev, 32) <= 32);
        }
    }
}

int main(int argc, char **argv)
{
    if (argc > 1)
        data_dir = argv[1];
    test_dial2_pad();
    test_dial2_pen_and_vendor();
    test_k20();
    test_ack05();
    test_layouts();
    test_synthetic();
    test_sample_file();
    test_garbage();
    return check_done("test_knobs_hid");
}
