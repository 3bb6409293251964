/* vl_devtest_gpio_play: plays a rotary encoder on gpio-sim lines to a command
 * (voxlum knobs --monitor --trace) and checks the knob events it prints.
 *
 * usage: vl_devtest_gpio_play --sim SIMDIR --a N --b N [--button N] --seq SEQ
 *          [--free-us US] --expect "turn=T press=P release=R" [--knob K] -- COMMAND...
 *   SIMDIR  /sys/devices/platform/gpio-sim.X/gpiochipN (has sim_gpioN/pull)
 *   SEQ     tokens separated by spaces (a file if it starts with '@'):
 *           0..3  drive the encoder to state A<<1|B (when both lines differ, they are
 *                 set back to back, through the state in the direction of travel: the
 *                 reader may miss that state, as when an edge is lost)
 *           P1/P0 drive the button line high/low; wMS waits MS milliseconds
 *   Lockstep (default): after each encoder state the player waits until the command has
 *   read the lines ("# levels encoder=0 a=.. b=.."), so the kernel sees every edge and the
 *   result is exact under TCG. --free-us US: no waiting, one state every US microseconds.
 * At the end the sum of the turns of knob K, the presses and the releases must equal
 * --expect. Prints "gpio_play: PASS" or "gpio_play: FAIL ..." and exits 0 or 1. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *simdir;
static int line_a = 0, line_b = 1, line_button = -1, knob;
static long free_us = -1;
static int out_fd = -1;
static char buf[65536];
static size_t buf_len;
static long turn_sum, presses, releases, events, level_lines;

static long now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

static int set_pull(int line, int up)
{
    char p[512];
    snprintf(p, sizeof p, "%s/sim_gpio%d/pull", simdir, line);
    int fd = open(p, O_WRONLY);
    if (fd < 0) {
        perror(p);
        return -1;
    }
    const char *s = up ? "pull-up" : "pull-down";
    ssize_t k = write(fd, s, strlen(s));
    close(fd);
    return k == (ssize_t)strlen(s) ? 0 : -1;
}

/* Takes in one line of the command's output: counts events; returns 1 for a levels line
 * equal to (a, b). */
static int take(const char *l, int a, int b)
{
    unsigned k, v;
    int d, la, lb;
    if (sscanf(l, "knob=%u turn=%d", &k, &d) == 2) {
        if ((int)k == knob)
            turn_sum += d;
        events++;
    } else if (sscanf(l, "knob=%u press=%u", &k, &v) == 2) {
        presses++;
        events++;
    } else if (sscanf(l, "knob=%u release=%u", &k, &v) == 2) {
        releases++;
        events++;
    } else if (sscanf(l, "# levels encoder=%*d a=%d b=%d", &la, &lb) == 2) {
        level_lines++;
        return la == a && lb == b;
    }
    return 0;
}

/* Reads the command's lines for up to timeout_ms; stops early at a levels line (a, b)
 * when a >= 0, or at a line containing `until`. Returns 1 if it stopped early. */
static int pump(long timeout_ms, int a, int b, const char *until)
{
    long end = now_ms() + timeout_ms;
    for (;;) {
        char *nl;
        while ((nl = memchr(buf, '\n', buf_len)) != NULL) {
            *nl = 0;
            int hit = take(buf, a, b);
            if (strncmp(buf, "# levels", 8))
                printf("  | %s\n", buf);
            if (until && strstr(buf, until))
                hit = 1;
            buf_len -= (size_t)(nl + 1 - buf);
            memmove(buf, nl + 1, buf_len);
            if (hit && (a >= 0 || until))
                return 1;
        }
        long left = end - now_ms();
        if (left <= 0 || out_fd < 0)
            return 0;
        struct pollfd p = {out_fd, POLLIN, 0};
        if (poll(&p, 1, (int)left) < 0 && errno != EINTR)
            return 0;
        if (p.revents & (POLLIN | POLLHUP)) {
            ssize_t k = read(out_fd, buf + buf_len, sizeof buf - buf_len - 1);
            if (k <= 0) {
                close(out_fd);
                out_fd = -1;
            } else {
                buf_len += (size_t)k;
            }
        }
    }
}

static char *load_seq(const char *arg)
{
    if (arg[0] != '@')
        return strdup(arg);
    FILE *f = fopen(arg + 1, "r");
    if (!f)
        return NULL;
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    return strdup(text);
}

int main(int argc, char **argv)
{
    const char *seq_arg = NULL, *expect = NULL;
    int cmd = -1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--") && i + 1 < argc) {
            cmd = i + 1;
            break;
        }
        if (i + 1 >= argc)
            break;
        if (!strcmp(argv[i], "--sim"))
            simdir = argv[++i];
        else if (!strcmp(argv[i], "--a"))
            line_a = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--b"))
            line_b = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--button"))
            line_button = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--seq"))
            seq_arg = argv[++i];
        else if (!strcmp(argv[i], "--free-us"))
            free_us = atol(argv[++i]);
        else if (!strcmp(argv[i], "--expect"))
            expect = argv[++i];
        else if (!strcmp(argv[i], "--knob"))
            knob = atoi(argv[++i]);
    }
    long want_turn = 0, want_press = 0, want_release = 0;
    if (!simdir || !seq_arg || !expect || cmd < 0 ||
        sscanf(expect, "turn=%ld press=%ld release=%ld", &want_turn, &want_press, &want_release) !=
            3) {
        fprintf(stderr,
                "usage: %s --sim DIR --a N --b N [--button N] --seq SEQ "
                "--expect \"turn=T press=P release=R\" -- COMMAND...\n",
                argv[0]);
        return 2;
    }
    char *seq = load_seq(seq_arg);
    if (!seq)
        return 2;
    /* Rest: encoder at 00, button low, before the command requests the lines. */
    if (set_pull(line_a, 0) || set_pull(line_b, 0) ||
        (line_button >= 0 && set_pull(line_button, 0)))
        return 2;
    signal(SIGPIPE, SIG_IGN);
    int pfd[2];
    if (pipe(pfd))
        return 2;
    pid_t child = fork();
    if (child == 0) {
        dup2(pfd[1], 1);
        close(pfd[0]);
        close(pfd[1]);
        execvp(argv[cmd], argv + cmd);
        perror(argv[cmd]);
        _exit(127);
    }
    close(pfd[1]);
    out_fd = pfd[0];
    int failures = 0;
    if (!pump(10000, -1, -1, "# ready")) {
        printf("gpio_play: FAIL the command did not get ready\n");
        failures++;
    }
    static const int cycle[4] = {0, 1, 3, 2}, gray[4] = {0, 1, 3, 2};
    int state = 0, transitions = 0, lockstep_misses = 0, last_dir = 0;
    long t0 = now_ms();
    for (char *tok = strtok(seq, " \t\r\n"); tok && !failures; tok = strtok(NULL, " \t\r\n")) {
        if (tok[0] >= '0' && tok[0] <= '3' && !tok[1]) {
            int next = tok[0] - '0', diff = state ^ next;
            if (!diff)
                continue;
            int step = (gray[next] - gray[state]) & 3;
            if (step == 2) {
                /* Both lines change: set first the one that leads through the state in
                 * the direction of travel, as a fast turn does; the reader may see that
                 * state or miss it, and either way the count is the same. */
                int mid = cycle[(gray[state] + (last_dir < 0 ? 3 : 1)) & 3];
                int first = (state ^ mid) & 2 ? line_a : line_b;
                int second = first == line_a ? line_b : line_a;
                set_pull(first, first == line_a ? next & 2 : next & 1);
                set_pull(second, second == line_a ? next & 2 : next & 1);
            } else {
                last_dir = step == 1 ? 1 : -1;
                if (diff & 2)
                    set_pull(line_a, next & 2);
                if (diff & 1)
                    set_pull(line_b, next & 1);
            }
            state = next;
            transitions++;
            if (free_us > 0) {
                usleep((useconds_t)free_us);
                pump(0, -1, -1, NULL);
            } else if (!pump(3000, (state >> 1) & 1, state & 1, NULL)) {
                printf("gpio_play: no levels line for state %d (transition %d)\n", state,
                       transitions);
                if (++lockstep_misses > 3)
                    failures++;
            }
        } else if (tok[0] == 'P' && line_button >= 0) {
            set_pull(line_button, tok[1] == '1');
            if (free_us > 0)
                usleep((useconds_t)free_us);
        } else if (tok[0] == 'w') {
            pump(atol(tok + 1), -1, -1, NULL);
        } else {
            printf("gpio_play: unknown token '%s'\n", tok);
            failures++;
        }
    }
    long play_ms = now_ms() - t0;
    /* Let the last edges and a pending button settle, then stop the command. */
    pump(500, -1, -1, NULL);
    kill(child, SIGTERM);
    pump(3000, -1, -1, "# end");
    int st = 0;
    waitpid(child, &st, 0);
    printf("gpio_play: %d transitions in %ld ms (%s), %ld level reads; turn=%ld press=%ld "
           "release=%ld (expected turn=%ld press=%ld release=%ld)\n",
           transitions, play_ms, free_us > 0 ? "free-running" : "lockstep", level_lines, turn_sum,
           presses, releases, want_turn, want_press, want_release);
    if (turn_sum != want_turn || presses != want_press || releases != want_release)
        failures++;
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        printf("gpio_play: the command ended with status %d\n", st);
        failures++;
    }
    printf("gpio_play: %s\n", failures ? "FAIL" : "PASS");
    free(seq);
    return failures ? 1 : 0;
}
