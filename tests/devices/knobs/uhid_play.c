/* vl_devtest_uhid: a HID device made with /dev/uhid from a report descriptor, playing input
 * reports to a command (voxlum knobs --monitor) and checking the knob events it prints.
 *
 * usage: vl_devtest_uhid --rdesc FILE --vid HEX --pid HEX [--bus usb|bt] --script FILE
 *                        -- COMMAND [ARGS...]
 *   FILE (--rdesc): the descriptor as bytes, or as hex text
 *   script lines:   R <hex bytes> [| turn K D; press K B; release K B ...]
 *                   UNPLUG          destroy the device; wait for "# hid detached"
 *                   REPLUG          create it again; wait for "# hid attached"
 *                   # comment
 * --just-run: no script; create the device, give the kernel 500 ms to make its hidraw node,
 * run the command to its end with its output passed through, exit with its status.
 * Each report is sent once the command has printed the events of the one before, so a
 * failure names the report. Events that no report expects fail the run too.
 * Prints "uhid_play: PASS" or "uhid_play: FAIL ..." and exits 0 or 1. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/uhid.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define LINE_MAX_ 512
#define MAX_EXPECT 64

static int uhid_fd = -1, out_fd = -1;
static char linebuf[65536];
static size_t line_len;
static unsigned char rdesc[4096];
static size_t rdesc_len;
static unsigned vid, pid, bus = 0x03;
static int failures;

static long now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

static size_t parse_hex(const char *s, unsigned char *out, size_t cap)
{
    size_t n = 0;
    unsigned v;
    int k;
    while (n < cap && sscanf(s, " %2x%n", &v, &k) == 1) {
        out[n++] = (unsigned char)v;
        s += k;
    }
    return n;
}

static int load_rdesc(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    static unsigned char raw[16384];
    size_t n = fread(raw, 1, sizeof raw - 1, f);
    fclose(f);
    int text = n > 0;
    for (size_t i = 0; i < n; i++)
        if (!strchr("0123456789abcdefABCDEF \t\r\n", raw[i]))
            text = 0;
    if (text) {
        raw[n] = 0;
        rdesc_len = parse_hex((char *)raw, rdesc, sizeof rdesc);
    } else {
        if (n > sizeof rdesc)
            return -1;
        memcpy(rdesc, raw, n);
        rdesc_len = n;
    }
    return rdesc_len ? 0 : -1;
}

static int uhid_send(struct uhid_event *ev)
{
    if (write(uhid_fd, ev, sizeof *ev) != (ssize_t)sizeof *ev) {
        perror("uhid_play: write /dev/uhid");
        return -1;
    }
    return 0;
}

static int create_device(void)
{
    struct uhid_event ev;
    memset(&ev, 0, sizeof ev);
    ev.type = UHID_CREATE2;
    snprintf((char *)ev.u.create2.name, sizeof ev.u.create2.name, "vl-devtest %04x:%04x", vid, pid);
    snprintf((char *)ev.u.create2.phys, sizeof ev.u.create2.phys, "vl-devtest/uhid");
    snprintf((char *)ev.u.create2.uniq, sizeof ev.u.create2.uniq, "VL0001");
    ev.u.create2.rd_size = (unsigned short)rdesc_len;
    ev.u.create2.bus = (unsigned short)bus;
    ev.u.create2.vendor = vid;
    ev.u.create2.product = pid;
    ev.u.create2.version = 0x0100;
    memcpy(ev.u.create2.rd_data, rdesc, rdesc_len);
    return uhid_send(&ev);
}

static int destroy_device(void)
{
    struct uhid_event ev;
    memset(&ev, 0, sizeof ev);
    ev.type = UHID_DESTROY;
    return uhid_send(&ev);
}

/* Answers the kernel's requests so nothing waits on us. */
static void service_uhid(void)
{
    struct uhid_event ev;
    memset(&ev, 0, sizeof ev);
    if (read(uhid_fd, &ev, sizeof ev) <= 0)
        return;
    if (ev.type == UHID_GET_REPORT) {
        struct uhid_event rep;
        memset(&rep, 0, sizeof rep);
        rep.type = UHID_GET_REPORT_REPLY;
        rep.u.get_report_reply.id = ev.u.get_report.id;
        rep.u.get_report_reply.err = EIO;
        uhid_send(&rep);
    } else if (ev.type == UHID_SET_REPORT) {
        struct uhid_event rep;
        memset(&rep, 0, sizeof rep);
        rep.type = UHID_SET_REPORT_REPLY;
        rep.u.set_report_reply.id = ev.u.set_report.id;
        uhid_send(&rep);
    }
}

/* Next line the command printed, within timeout_ms; NULL on timeout or end. Services uhid
 * meanwhile. Lines are echoed to our stdout so a case log shows them. */
static const char *next_line(long timeout_ms)
{
    static char line[LINE_MAX_];
    long until = now_ms() + timeout_ms;
    for (;;) {
        char *nl = memchr(linebuf, '\n', line_len);
        if (nl) {
            size_t n = (size_t)(nl - linebuf);
            if (n >= sizeof line)
                n = sizeof line - 1;
            memcpy(line, linebuf, n);
            line[n] = 0;
            line_len -= (size_t)(nl + 1 - linebuf);
            memmove(linebuf, nl + 1, line_len);
            printf("  | %s\n", line);
            fflush(stdout);
            return line;
        }
        long left = until - now_ms();
        if (left <= 0 || out_fd < 0)
            return NULL;
        struct pollfd p[2] = {{out_fd, POLLIN, 0}, {uhid_fd, POLLIN, 0}};
        if (poll(p, 2, (int)left) < 0 && errno != EINTR)
            return NULL;
        if (p[1].revents & POLLIN)
            service_uhid();
        if (p[0].revents & (POLLIN | POLLHUP)) {
            ssize_t k = read(out_fd, linebuf + line_len, sizeof linebuf - line_len - 1);
            if (k <= 0) {
                close(out_fd);
                out_fd = -1;
            } else {
                line_len += (size_t)k;
            }
        }
    }
}

/* "knob=0 turn=+1 ..." -> "turn 0 +1"; "knob=0 press=3" -> "press 0 3". 0 if no event. */
static int event_of(const char *line, char *out, size_t len)
{
    unsigned knob, b;
    int d;
    if (sscanf(line, "knob=%u turn=%d", &knob, &d) == 2)
        snprintf(out, len, "turn %u %+d", knob, d);
    else if (sscanf(line, "knob=%u press=%u", &knob, &b) == 2)
        snprintf(out, len, "press %u %u", knob, b);
    else if (sscanf(line, "knob=%u release=%u", &knob, &b) == 2)
        snprintf(out, len, "release %u %u", knob, b);
    else
        return 0;
    return 1;
}

/* Normalises "turn 0 1" to "turn 0 +1". */
static void norm_expect(const char *s, char *out, size_t len)
{
    char kind[16];
    unsigned knob;
    int v;
    out[0] = 0;
    if (sscanf(s, " %15s %u %d", kind, &knob, &v) != 3)
        return;
    if (!strcmp(kind, "turn"))
        snprintf(out, len, "turn %u %+d", knob, v);
    else
        snprintf(out, len, "%s %u %d", kind, knob, v);
}

static int wait_notice(const char *what, long timeout_ms)
{
    long until = now_ms() + timeout_ms;
    for (;;) {
        long left = until - now_ms();
        const char *l = left > 0 ? next_line(left) : NULL;
        if (!l)
            return -1;
        char ev[64];
        if (event_of(l, ev, sizeof ev)) {
            printf("uhid_play: unexpected event '%s' while waiting for '%s'\n", ev, what);
            failures++;
        }
        if (strstr(l, what))
            return 0;
    }
}

static int play_report(const char *spec, int lineno)
{
    unsigned char rep[UHID_DATA_MAX];
    char *bar = strchr(spec, '|');
    char expect_text[LINE_MAX_] = "";
    if (bar) {
        snprintf(expect_text, sizeof expect_text, "%s", bar + 1);
        *bar = 0;
    }
    size_t n = parse_hex(spec, rep, sizeof rep);
    if (!n) {
        printf("uhid_play: script line %d: no report bytes\n", lineno);
        return -1;
    }
    char expect[MAX_EXPECT][64];
    int n_expect = 0;
    for (char *tok = strtok(expect_text, ";"); tok && n_expect < MAX_EXPECT;
         tok = strtok(NULL, ";")) {
        norm_expect(tok, expect[n_expect], sizeof expect[0]);
        if (expect[n_expect][0])
            n_expect++;
    }
    struct uhid_event ev;
    memset(&ev, 0, sizeof ev);
    ev.type = UHID_INPUT2;
    ev.u.input2.size = (unsigned short)n;
    memcpy(ev.u.input2.data, rep, n);
    if (uhid_send(&ev))
        return -1;
    int got = 0;
    while (got < n_expect) {
        const char *l = next_line(5000);
        if (!l) {
            printf("uhid_play: FAIL script line %d: expected '%s', got nothing\n", lineno,
                   expect[got]);
            failures++;
            return 0;
        }
        char e[64];
        if (!event_of(l, e, sizeof e))
            continue;
        if (strcmp(e, expect[got])) {
            printf("uhid_play: FAIL script line %d: expected '%s', got '%s'\n", lineno, expect[got],
                   e);
            failures++;
        }
        got++;
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *rdesc_path = NULL, *script_path = NULL;
    int cmd = -1, just_run = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--") && i + 1 < argc) {
            cmd = i + 1;
            break;
        }
        if (!strcmp(argv[i], "--just-run")) {
            just_run = 1;
            continue;
        }
        if (i + 1 >= argc)
            break;
        if (!strcmp(argv[i], "--rdesc"))
            rdesc_path = argv[++i];
        else if (!strcmp(argv[i], "--script"))
            script_path = argv[++i];
        else if (!strcmp(argv[i], "--vid"))
            vid = (unsigned)strtoul(argv[++i], NULL, 16);
        else if (!strcmp(argv[i], "--pid"))
            pid = (unsigned)strtoul(argv[++i], NULL, 16);
        else if (!strcmp(argv[i], "--bus")) {
            i++;
            bus = !strcmp(argv[i], "bt") ? 0x05 : 0x03;
        }
    }
    if (!rdesc_path || (!script_path && !just_run) || cmd < 0) {
        fprintf(stderr,
                "usage: %s --rdesc FILE --vid HEX --pid HEX [--bus usb|bt] --script FILE -- "
                "COMMAND...\n",
                argv[0]);
        return 2;
    }
    if (load_rdesc(rdesc_path)) {
        fprintf(stderr, "uhid_play: %s: cannot read a descriptor\n", rdesc_path);
        return 2;
    }
    FILE *script = just_run ? NULL : fopen(script_path, "r");
    if (!just_run && !script) {
        perror(script_path);
        return 2;
    }
    uhid_fd = open("/dev/uhid", O_RDWR | O_CLOEXEC);
    if (uhid_fd < 0) {
        perror("uhid_play: /dev/uhid");
        return 2;
    }
    signal(SIGPIPE, SIG_IGN);
    /* The device first, so the command finds it on its first scan. */
    if (create_device())
        return 2;
    if (just_run) {
        int st = 0;
        for (int k = 0; k < 50; k++) {
            struct pollfd p = {uhid_fd, POLLIN, 0};
            if (poll(&p, 1, 10) == 1)
                service_uhid();
        }
        fflush(stdout);
        pid_t c = fork();
        if (c == 0) {
            close(uhid_fd);
            execvp(argv[cmd], argv + cmd);
            _exit(127);
        }
        while (waitpid(c, &st, WNOHANG) == 0) {
            struct pollfd p = {uhid_fd, POLLIN, 0};
            if (poll(&p, 1, 10) == 1)
                service_uhid();
        }
        destroy_device();
        return WIFEXITED(st) ? WEXITSTATUS(st) : 1;
    }
    int pfd[2];
    if (pipe(pfd))
        return 2;
    pid_t child = fork();
    if (child == 0) {
        dup2(pfd[1], 1);
        close(pfd[0]);
        close(pfd[1]);
        close(uhid_fd);
        execvp(argv[cmd], argv + cmd);
        perror(argv[cmd]);
        _exit(127);
    }
    close(pfd[1]);
    out_fd = pfd[0];
    printf("uhid_play: device %04x:%04x, descriptor %zu bytes, bus %u\n", vid, pid, rdesc_len, bus);

    int ok_start = wait_notice("# hid attached", 10000) == 0;
    if (!ok_start) {
        printf("uhid_play: FAIL the command never attached the device\n");
        failures++;
    }
    char line[4096];
    int lineno = 0, reports = 0;
    while (ok_start && fgets(line, sizeof line, script)) {
        lineno++;
        char *s = line;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '#' || *s == '\n' || !*s)
            continue;
        if (!strncmp(s, "UNPLUG", 6)) {
            destroy_device();
            if (wait_notice("# hid detached", 10000)) {
                printf("uhid_play: FAIL script line %d: no detach notice\n", lineno);
                failures++;
            }
        } else if (!strncmp(s, "REPLUG", 6)) {
            create_device();
            if (wait_notice("# hid attached", 15000)) {
                printf("uhid_play: FAIL script line %d: the device was not picked up again\n",
                       lineno);
                failures++;
                break;
            }
        } else if (s[0] == 'R' && (s[1] == ' ' || s[1] == '\t')) {
            play_report(s + 1, lineno);
            reports++;
        } else {
            printf("uhid_play: script line %d: unknown '%s'\n", lineno, s);
            failures++;
        }
    }
    fclose(script);
    /* Strays: anything printed in the next 300 ms that no report asked for. */
    const char *l;
    while ((l = next_line(300)) != NULL) {
        char e[64];
        if (event_of(l, e, sizeof e)) {
            printf("uhid_play: FAIL unexpected event '%s' after the last report\n", e);
            failures++;
        }
    }
    kill(child, SIGTERM);
    int st = 0;
    while (next_line(2000))
        ;
    waitpid(child, &st, 0);
    destroy_device();
    close(uhid_fd);
    int clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
    if (!clean) {
        printf("uhid_play: FAIL the command ended with status %d\n", st);
        failures++;
    }
    printf("uhid_play: %d reports played, %s\n", reports, failures ? "FAIL" : "PASS");
    return failures ? 1 : 0;
}
