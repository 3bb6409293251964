/* Fault injection through the kiosk program: its start (options, board file, scene, events,
 * the volume through a file source, renderer, pool, display) and one frame, with allocation
 * k failed for k = 0, 1, 2, ... until a run no longer reaches allocation k. The test binary
 * alone links with --wrap=malloc,calloc,realloc,strdup,realpath, so every allocation made by
 * voxlum's own code (its static libraries, the core's allocator hook included) goes through
 * the counter below; the shared libraries' internal ones do not.
 *
 * Each run calls vl_kiosk_main in a forked child (so one run's state cannot reach the next,
 * and LeakSanitizer checks that run alone). A run with a failed allocation must exit 1 with
 * exactly one line on stderr and write no frame, or (for the few allocations the program
 * is built to do without) exit 0 silently with the same frame; the run past the last
 * allocation must exit 0, silently, with a frame byte-identical to that of a run without
 * the hook armed. A signal, a hang (alarm), a leak, another status or a success with
 * another frame fails the test. */
#define _GNU_SOURCE
#include <limits.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "kiosk_app.h"

#if defined(__SANITIZE_ADDRESS__)
#define VL_HAVE_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VL_HAVE_LSAN 1
#endif
#endif
#ifdef VL_HAVE_LSAN
#include <sanitizer/lsan_interface.h>
#endif

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
char *__real_realpath(const char *path, char *resolved);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t n);
char *__wrap_strdup(const char *s);
char *__wrap_realpath(const char *path, char *resolved);

static atomic_long calls;
static long fail_at = -1; /* -1: the hook counts but never fails */

static int fail_now(void)
{
    return atomic_fetch_add(&calls, 1) == fail_at;
}

void *__wrap_malloc(size_t n)
{
    return fail_now() ? NULL : __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t size)
{
    return fail_now() ? NULL : __real_calloc(n, size);
}

void *__wrap_realloc(void *p, size_t n)
{
    return fail_now() ? NULL : __real_realloc(p, n);
}

char *__wrap_strdup(const char *s)
{
    return fail_now() ? NULL : __real_strdup(s);
}

/* realpath(path, NULL) allocates its result; with a caller's buffer it does not. */
char *__wrap_realpath(const char *path, char *resolved)
{
    if (!resolved && fail_now())
        return NULL;
    return __real_realpath(path, resolved);
}

#define PATH_LEN 512
static char dir[256], err_path[PATH_LEN], count_path[PATH_LEN];
static char frames_dir[300], frame_pattern[PATH_LEN];

static int write_file(const char *name, const void *bytes, size_t len)
{
    char path[PATH_LEN];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t n = fwrite(bytes, 1, len, f);
    return fclose(f) == 0 && n == len ? 0 : -1;
}

/* A 12 x 10 x 8 ramp, a scene on it, a board file with two knobs, an events file: small,
 * so the few hundred runs stay well inside a minute under ASan. The overlay is off so the
 * frame does not show render times, which differ between runs. */
static int make_inputs(void)
{
    static const char header[] = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 12 10 8\n"
                                 "spacings: 1 1 1.5\nencoding: raw\n\n";
    uint8_t file[sizeof header - 1 + 12 * 10 * 8];
    memcpy(file, header, sizeof header - 1);
    for (int i = 0; i < 12 * 10 * 8; i++)
        file[sizeof header - 1 + i] = (uint8_t)(i * 7 % 256);
    static const char scene[] = "[volume]\nfile = ramp.nrrd\n[transfer]\n"
                                "point = 20 0 0 0 0\npoint = 200 1 0.9 0.7 0.8\n"
                                "[render]\nwidth = 40\nheight = 30\nstep = 0.5\n";
    static const char board[] = "[board]\nname = faults\n[render]\ntile = 16\n"
                                "[kiosk]\noverlay = off\n[knobs]\nknob.0 = azimuth_deg\n"
                                "knob.1 = opacity_scale\n";
    static const char events[] = "# t_ms knob delta\n0 0 3\n0 1 -1\n";
    return write_file("ramp.nrrd", file, sizeof file) ||
           write_file("k.scene", scene, sizeof scene - 1) ||
           write_file("board.conf", board, sizeof board - 1) ||
           write_file("events", events, sizeof events - 1);
}

/* Removes the frames of the last run; returns how many there were. */
static int clear_frames(void)
{
    char path[PATH_LEN + 16];
    int n = 0;
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/f-%04d.png", frames_dir, i);
        if (remove(path) == 0)
            n++;
    }
    return n;
}

/* Reads the frame the run wrote (exactly one expected); NULL if none. */
static uint8_t *read_frame(size_t *len)
{
    char path[PATH_LEN + 16];
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/f-%04d.png", frames_dir, i);
        FILE *f = fopen(path, "rb");
        if (!f)
            continue;
        uint8_t *buf = NULL;
        size_t cap = 0, n = 0, got;
        do {
            if (n == cap) {
                cap = cap ? cap * 2 : 65536;
                uint8_t *grown = realloc(buf, cap);
                if (!grown) {
                    free(buf);
                    fclose(f);
                    return NULL;
                }
                buf = grown;
            }
            got = fread(buf + n, 1, cap - n, f);
            n += got;
        } while (got > 0);
        fclose(f);
        *len = n;
        return buf;
    }
    return NULL;
}

/* One run with allocation k failed (-1: none); the child's wait status, or -1. */
static int run_child(long k)
{
    char scene[PATH_LEN], board[PATH_LEN], events[PATH_LEN], source[PATH_LEN + 8];
    char display[PATH_LEN + 8];
    snprintf(scene, sizeof scene, "%s/k.scene", dir);
    snprintf(board, sizeof board, "%s/board.conf", dir);
    snprintf(events, sizeof events, "%s/events", dir);
    snprintf(source, sizeof source, "file:%s/ramp.nrrd", dir);
    snprintf(display, sizeof display, "file:%s", frame_pattern);
    char *argv[] = {"voxlum-kiosk", scene,      "--board",   board,       "--source",
                    source,         "--events", events,      "--display", display,
                    "--frames",     "1",        "--threads", "2",         NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (!freopen(err_path, "w", stderr) || !freopen("/dev/null", "w", stdout))
            _exit(90);
        alarm(30); /* a hang ends as SIGALRM, which the parent reports */
        fail_at = k;
        atomic_store(&calls, 0);
        int status = vl_kiosk_main(argc, argv, "voxlum-kiosk");
        long made = atomic_load(&calls);
        fail_at = -1;
        FILE *f = fopen(count_path, "w");
        if (!f || fprintf(f, "%ld\n", made) < 0 || fclose(f) != 0)
            _exit(91);
#ifdef VL_HAVE_LSAN
        if (__lsan_do_recoverable_leak_check() != 0)
            _exit(92); /* LeakSanitizer has printed the blocks to err_path */
#endif
        fflush(NULL);
        _exit(status);
    }
    int st;
    if (waitpid(pid, &st, 0) != pid)
        return -1;
    return st;
}

/* The child's stderr: its line count, the first line in first. */
static int stderr_lines(char *first, size_t len)
{
    FILE *f = fopen(err_path, "r");
    int lines = 0, c, last = '\n';
    size_t n = 0;
    if (!f)
        return -1;
    while ((c = getc(f)) != EOF) {
        if (c == '\n')
            lines++;
        else if (lines == 0 && n + 1 < len)
            first[n++] = (char)c;
        last = c;
    }
    first[n] = '\0';
    fclose(f);
    return lines + (last != '\n'); /* an unterminated last line counts too */
}

static long read_count(void)
{
    long made = -1;
    FILE *f = fopen(count_path, "r");
    if (f) {
        if (fscanf(f, "%ld", &made) != 1)
            made = -1;
        fclose(f);
    }
    return made;
}

int main(void)
{
    const char *tmp = getenv("TMPDIR") && getenv("TMPDIR")[0] ? getenv("TMPDIR") : "/tmp";
    snprintf(dir, sizeof dir, "%s/kiosk-alloc-faults", tmp);
    snprintf(frames_dir, sizeof frames_dir, "%s/frames", dir);
    snprintf(frame_pattern, sizeof frame_pattern, "%s/f-%%04d.png", frames_dir);
    snprintf(err_path, sizeof err_path, "%s/err.txt", dir);
    snprintf(count_path, sizeof count_path, "%s/calls.txt", dir);
    mkdir(dir, 0755);
    mkdir(frames_dir, 0755);
    if (make_inputs() != 0) {
        fprintf(stderr, "cannot write the inputs in %s\n", dir);
        return 1;
    }

    /* The reference: no allocation failed. */
    char first[512];
    clear_frames();
    int st = run_child(-1);
    int lines = stderr_lines(first, sizeof first);
    long total = read_count();
    size_t ref_len = 0;
    uint8_t *ref = read_frame(&ref_len);
    if (st < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0 || lines != 0 || !ref || total < 1 ||
        clear_frames() != 1) {
        fprintf(stderr,
                "the run without a failed allocation did not give one frame "
                "(status %#x, %d stderr line(s): %s)\n",
                (unsigned)st, lines, first);
        return 1;
    }

    int failures = 0, refusals = 0, survived = 0;
    long k;
    for (k = 0; k <= 100000; k++) {
        clear_frames();
        remove(count_path);
        st = run_child(k);
        lines = stderr_lines(first, sizeof first);
        long made = read_count();
        size_t len = 0;
        uint8_t *frame = read_frame(&len);
        int frames = clear_frames();
        if (st < 0 || WIFSIGNALED(st)) {
            fprintf(stderr, "allocation %ld failed: killed by signal %d\n", k,
                    st < 0 ? -1 : WTERMSIG(st));
            failures++;
        } else if (WEXITSTATUS(st) == 92) {
            fprintf(stderr, "allocation %ld failed: memory leaked:\n", k);
            FILE *f = fopen(err_path, "r");
            for (int c; f && (c = getc(f)) != EOF;)
                fputc(c, stderr); /* LeakSanitizer's report, from the child's stderr */
            if (f)
                fclose(f);
            failures++;
        } else if (made >= 0 && made <= k) {
            /* allocation k was never reached: the run was whole, and must equal the
             * reference run bit for bit */
            int same = frame && frames == 1 && len == ref_len && !memcmp(frame, ref, len);
            if (WEXITSTATUS(st) != 0 || lines != 0 || !same) {
                fprintf(stderr,
                        "the whole run (%ld allocations) differs from the first: "
                        "exit %d, %d stderr line(s), %d frame(s)%s\n",
                        made, WEXITSTATUS(st), lines, frames,
                        frames == 1 && !same ? ", other bytes" : "");
                failures++;
            }
            free(frame);
            break;
        } else if (WEXITSTATUS(st) == 0) {
            /* an allocation the program can do without (the core's z-pair table, a worker
             * thread of the pool): only if the frame is the same, else the failure went
             * unreported */
            if (lines == 0 && frame && frames == 1 && len == ref_len && !memcmp(frame, ref, len)) {
                survived++;
            } else {
                fprintf(stderr, "allocation %ld failed: exit 0, %d frame(s)%s, unreported\n", k,
                        frames, frames == 1 ? " (not the reference's)" : "");
                failures++;
            }
        } else if (WEXITSTATUS(st) != 1 || lines != 1 || strncmp(first, "voxlum-kiosk: ", 14) ||
                   !first[14] || frames != 0) {
            fprintf(stderr, "allocation %ld failed: exit %d, %d stderr line(s), %d frame(s): %s\n",
                    k, WEXITSTATUS(st), lines, frames, first);
            failures++;
        } else {
            refusals++;
        }
        free(frame);
    }
    if (k > 100000) {
        fprintf(stderr, "no end to the allocations\n");
        failures++;
    }
    /* the hook must be in the path: a kiosk start allocates far more than this */
    if (k < 10) {
        fprintf(stderr, "only %ld allocations: the wrapper is not in the path\n", k);
        failures++;
    }
    printf("kiosk start and one frame: %ld allocation points (the first run %ld), %d refused in "
           "one line, %d done without (the same frame), %d failure(s)\n",
           k, total, refusals, survived, failures);
    free(ref);
    return failures ? 1 : 0;
}
