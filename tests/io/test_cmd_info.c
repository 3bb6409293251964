/* `voxlum info`: output lines, --help, raw options, and errors on stderr with exit 1.
 * Usage: test_cmd_info TESTS_DATA_DIR HEADSQ_DIR WORKDIR */
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include "io_test.h"
#include "cli.h"

static const char *work;

/* Runs `voxlum info args...`, capturing stdout and stderr into out/errs. */
static int run_info(char **args, int n, char *out, char *errs, size_t cap)
{
    char opath[1024], epath[1024];
    snprintf(opath, sizeof opath, "%s/info.out", work);
    snprintf(epath, sizeof epath, "%s/info.err", work);
    fflush(stdout);
    fflush(stderr);
    int saved_out = dup(1), saved_err = dup(2);
    int fo = open(opath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int fe = open(epath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, 1);
    dup2(fe, 2);
    int rc = vl_cmd_info(n, args);
    fflush(stdout);
    fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(fo), close(fe), close(saved_out), close(saved_err);
    char *paths[2] = {opath, epath}, *bufs[2] = {out, errs};
    for (int i = 0; i < 2; i++) {
        size_t len = 0;
        char *text = io_read_file(paths[i], &len);
        len = len < cap - 1 ? len : cap - 1;
        if (text)
            memcpy(bufs[i], text, len);
        bufs[i][len] = '\0';
        free(text);
    }
    return rc;
}

static void expect(const char *text, const char *want, const char *what)
{
    if (!strstr(text, want)) {
        fprintf(stderr, "%s: expected '%s' in:\n%s\n", what, want, text);
        io_failures++;
    }
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: test_cmd_info TESTS_DATA_DIR HEADSQ_DIR WORKDIR\n");
        return 1;
    }
    work = argv[3];
    mkdir(work, 0755);
    static char out[8192], errs[8192];
    char headsq[1024], ramp[1024], den[1024];
    snprintf(headsq, sizeof headsq, "%s/quarter.nhdr", argv[2]);
    snprintf(ramp, sizeof ramp, "%s/ramp_u16be.raw", argv[1]);
    snprintf(den, sizeof den, "%s/skip62.den", argv[1]);

    char *a1[] = {"info", headsq};
    CHECK(run_info(a1, 2, out, errs, sizeof out) == 0);
    expect(out, "format: nrrd\n", "headsq");
    expect(out, "dims: 64 64 93\n", "headsq");
    expect(out, "type: int16\n", "headsq");
    expect(out, "range: 0 3926\n", "headsq");
    expect(out, "spacing: 3.2 3.2 1.5\n", "headsq");
    expect(out, "box: 204.8 204.8 139.5\n", "headsq");
    expect(out, "transfer-function values are in data units", "headsq");
    expect(out, "opacities are per unit distance, in voxels", "headsq");
    CHECK(errs[0] == '\0');

    char *a2[] = {"info", "--help"};
    CHECK(run_info(a2, 2, out, errs, sizeof out) == 0);
    expect(out, "usage: voxlum info FILE", "help");

    char *a3[] = {"info",     ramp,  "--dims",    "3,2,2",    "--type=uint16",
                  "--endian", "big", "--spacing", "0.5,0.5,2"};
    CHECK(run_info(a3, 9, out, errs, sizeof out) == 0);
    expect(out, "format: raw\n", "raw");
    expect(out, "range: 1 11001\n", "raw");
    expect(out, "box: 1.5 1 4\n", "raw");

    char *a4[] = {"info", den, "--dims", "4,3,2", "--type", "uchar", "--skip", "62"};
    CHECK(run_info(a4, 8, out, errs, sizeof out) == 0);
    expect(out, "range: 0 253\n", "skip");

    char *a5[] = {"info", ramp};
    CHECK(run_info(a5, 2, out, errs, sizeof out) == 1);
    expect(errs, "voxlum info: ", "raw without dims");
    expect(errs, "ramp_u16be.raw: not a NRRD file, and the raw volume key 'dims' is missing",
           "raw without dims");
    CHECK(out[0] == '\0');

    char *a6[] = {"info"};
    CHECK(run_info(a6, 1, out, errs, sizeof out) == 1);
    expect(errs, "voxlum info: no volume file given", "no args");

    char *a7[] = {"info", ramp, "--dims", "3,2"};
    CHECK(run_info(a7, 4, out, errs, sizeof out) == 1);
    expect(errs, "voxlum info: --dims: '3,2' is not valid", "bad dims");

    char *a8[] = {"info",   ramp,       "--dims", "3,2,2",  "--type",
                  "uint16", "--endian", "big",    "--skip", "2"};
    CHECK(run_info(a8, 10, out, errs, sizeof out) == 1);
    expect(errs, "truncated: expected 24 bytes of data, found 22", "skip too far");
    return io_report("test_cmd_info");
}
