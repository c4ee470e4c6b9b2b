/* view_test_util.h: what the viewer tests share: running blobcast-view (found through
 * BLOBCAST_BIN) in the foreground with its output captured, or in the background, and
 * small file helpers. */
#ifndef BLOBCAST_TESTS_VIEW_TEST_UTIL_H
#define BLOBCAST_TESTS_VIEW_TEST_UTIL_H

#include "bc_clock.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* Path of a program in BLOBCAST_BIN (static buffer per call site is fine for tests). */
static inline const char *vt_bin(const char *prog, char *buf, size_t n)
{
    const char *dir = getenv("BLOBCAST_BIN");
    snprintf(buf, n, "%s/%s", dir && *dir ? dir : ".", prog);
    return buf;
}

/* Starts argv (argv[0] a path) with stdout and stderr appended to log (NULL: /dev/null). */
static inline pid_t vt_spawn(char *const argv[], const char *log)
{
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log ? log : "/dev/null", O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    return pid;
}

/* Waits for pid up to timeout_s; kills it (SIGKILL) past that. Returns the exit status,
 * 128 + signal for a signalled child, -1 on timeout. */
static inline int vt_wait(pid_t pid, double timeout_s)
{
    double t0 = bc_clock_s(CLOCK_MONOTONIC);
    for (;;) {
        int st;
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        if (bc_clock_s(CLOCK_MONOTONIC) - t0 > timeout_s) {
            kill(pid, SIGKILL);
            waitpid(pid, &st, 0);
            return -1;
        }
        usleep(10000);
    }
}

/* Reads a whole file into a NUL-terminated malloc'd buffer (NULL if it cannot). */
static inline char *vt_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    size_t got;
    while ((got = fread(b + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 >= cap)
            b = realloc(b, cap *= 2);
    }
    b[n] = '\0';
    fclose(f);
    return b;
}

static inline int vt_count_lines(const char *s)
{
    int n = 0;
    for (; s && *s; s++)
        n += *s == '\n';
    return n;
}

/* Runs argv to completion with output captured into *out (malloc'd); returns vt_wait's
 * status. */
static inline int vt_run(char *const argv[], double timeout_s, char **out, const char *tmpdir)
{
    char log[512];
    snprintf(log, sizeof log, "%s/run.log", tmpdir);
    unlink(log);
    int st = vt_wait(vt_spawn(argv, log), timeout_s);
    *out = vt_slurp(log);
    if (!*out)
        *out = calloc(1, 1);
    return st;
}

static inline void vt_sleep(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* rm -r of a test's own scratch directory (one level of files). */
static inline void vt_rmdir(const char *dir)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "warning: could not remove %s\n", dir);
}

#if defined(BLOBCAST_TESTS_CHECK_H)
/* A window test without DISPLAY runs itself again under `xvfb-run -a` with an X screen of
 * screen ("640x480x24"); returns only where there is a display (or the rerun itself). */
static inline void vt_rerun_under_xvfb(int argc, char **argv, const char *screen)
{
    const char *d = getenv("DISPLAY");
    if ((d && *d) || (argc > 1 && strcmp(argv[1], "--under-xvfb") == 0))
        return;
    char self[4096], server[64];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
        self[n] = '\0';
        snprintf(server, sizeof server, "-screen 0 %s", screen);
        char *xargv[] = {"xvfb-run", "-a", "-s", server, self, "--under-xvfb", NULL};
        execvp("xvfb-run", xargv);
    }
    test_gl_unavailable("no DISPLAY and xvfb-run cannot be run");
}
#endif

#if defined(BLOBCAST_GLCTX_H)
/* Whether a headless GL context can be made here (the viewer under test makes its own):
 * 0 if so, else -1 with why[] saying what failed, for test_gl_unavailable (check.h). */
static inline int vt_gl_probe(char *why, size_t n)
{
    glctx *c = NULL;
    char err[256];
    glctx_opts o = {.backend = GLCTX_EGL, .width = 16, .height = 16};
    if (glctx_create(&c, &o, err, sizeof err) != 0) {
        snprintf(why, n, "no GL context can be made here (%s)", err);
        return -1;
    }
    glctx_destroy(c);
    return 0;
}
#endif

#if defined(BLOBCAST_FRAME_H)
/* Frame seq of the ring tests' producers: six nodes on a slowly turning ring (25 per
 * simulated second), bounds computed. */
static inline void vt_ring_frame(frame *f, uint64_t seq)
{
    f->hdr.seq = seq;
    f->hdr.step = seq;
    f->hdr.time = seq / 25.0;
    f->hdr.node_count = 6;
    f->hdr.threshold = 0.3f;
    f->hdr.radius = 0.5f;
    for (uint32_t i = 0; i < 6; i++) {
        double a = 2 * M_PI * i / 6 + 0.05 * (double)seq;
        f->nodes[i] = (frame_node){(float)(0.35 * cos(a)), (float)(0.35 * sin(a)),
                                   (float)(0.1 * sin(3 * a)), 0.5f};
    }
    frame_compute_bounds(f);
}
#endif

#if defined(BLOBCAST_FRAME_H) && defined(BLOBCAST_NODESET_H) && defined(BLOBCAST_CPUREF_H)
/* The CPU reference of vt_ring_frame(seq) into ref, side x side, from the ring tests' camera
 * (the one their viewers are given); the node set is built here, not by the viewer's
 * core_nodeset_from_frame. Returns core_cpuref_render's code. */
static inline int vt_ring_cpuref(uint64_t seq, int side, core_cpuref_image *ref)
{
    frame *f = frame_create(16);
    vt_ring_frame(f, seq);
    core_nodeset *s = core_nodeset_create();
    for (uint32_t i = 0; i < f->hdr.node_count; i++)
        core_nodeset_add(s, f->nodes[i].x, f->nodes[i].y, f->nodes[i].z, f->nodes[i].r, 1.0f, 0.0f);
    s->threshold = f->hdr.threshold;
    s->field = CORE_FIELD_BOUNDED;
    core_camera c = {.eye = {0.1, 0.2, 2.5},
                     .at = {0, 0, 0},
                     .up = {0, 1, 0},
                     .fov_deg = 40,
                     .width = side,
                     .height = side};
    int rc = core_cpuref_render(s, &c, NULL, ref);
    core_nodeset_destroy(s);
    frame_destroy(f);
    return rc;
}
#endif

#endif
