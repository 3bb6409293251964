/* The bundled headsq CT head, read through its quarter.%d pattern header, must be the 93
 * slices in order; also as one concatenated file with a detached header.
 * Usage: test_nrrd_headsq HEADSQ_DIR WORKDIR */
#include <math.h>
#include <stdint.h>
#include <sys/stat.h>
#include "io_test.h"

#define NX 64
#define NY 64
#define NZ 93
#define SLICE_BYTES (NX * NY * 2)

/* quarter.1 .. quarter.93, concatenated: the reference the header must reproduce. */
static uint8_t *read_slices(const char *dir)
{
    uint8_t *all = malloc((size_t)SLICE_BYTES * NZ);
    char path[1024];
    for (int z = 0; all && z < NZ; z++) {
        size_t len = 0;
        snprintf(path, sizeof path, "%s/quarter.%d", dir, z + 1);
        uint8_t *slice = io_read_file(path, &len);
        CHECK(slice && len == SLICE_BYTES);
        if (slice && len == SLICE_BYTES)
            memcpy(all + (size_t)z * SLICE_BYTES, slice, SLICE_BYTES);
        free(slice);
    }
    return all;
}

static void check_headsq(const char *path, const uint8_t *ref)
{
    vl_raw_volume v;
    vl_err err = {{0}};
    int rc = vl_nrrd_load(path, &v, &err);
    if (rc < 0) {
        fprintf(stderr, "%s: %s\n", path, err.msg);
        io_failures++;
        return;
    }
    CHECK(v.dims[0] == NX && v.dims[1] == NY && v.dims[2] == NZ);
    CHECK(fabs(v.spacing[0] - 3.2) < 1e-12 && fabs(v.spacing[1] - 3.2) < 1e-12);
    CHECK(fabs(v.spacing[2] - 1.5) < 1e-12);
    CHECK(v.data_min == 0 && v.data_max == 3926);
    CHECK(vl_type_size(v.type) == 2);
    /* The data are little-endian on disk; compare values, which is right on any host. */
    int same = 1;
    for (size_t i = 0; i < (size_t)NX * NY * NZ; i++)
        same &= vl_raw_volume_value(&v, i) == (double)(ref[2 * i] | ref[2 * i + 1] << 8);
    CHECK(same);
    vl_raw_volume_free(&v);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_nrrd_headsq HEADSQ_DIR WORKDIR\n");
        return 1;
    }
    char path[1024];
    uint8_t *ref = read_slices(argv[1]);
    if (!ref)
        return 1;
    snprintf(path, sizeof path, "%s/quarter.nhdr", argv[1]);
    check_headsq(path, ref);

    mkdir(argv[2], 0755);
    snprintf(path, sizeof path, "%s/headsq.raw", argv[2]);
    io_write_file(path, ref, (size_t)SLICE_BYTES * NZ);
    static const char header[] = "NRRD0004\ntype: unsigned short\ndimension: 3\n"
                                 "sizes: 64 64 93\nspacings: 3.2 3.2 1.5\nendian: little\n"
                                 "encoding: raw\ndata file: headsq.raw\n";
    snprintf(path, sizeof path, "%s/headsq.nhdr", argv[2]);
    io_write_file(path, header, sizeof header - 1);
    check_headsq(path, ref);
    free(ref);
    return io_report("test_nrrd_headsq");
}
