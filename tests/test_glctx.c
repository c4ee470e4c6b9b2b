/* test_glctx.c: the GL context backends.
 *
 * Headless EGL (surfaceless Mesa, llvmpipe here): a context is created at the requested
 * size, reports GL >= 4.3 core, has no window, and its offscreen default target is
 * complete: a clear colour is read back exactly, top row first (a scissored clear of the
 * top half checks the row order). Two contexts live at once and each renders its own
 * colour. Backend names parse both ways. No context is a failure, saying why
 * (a skip only with BLOBCAST_ALLOW_GL_SKIP=1, check.h). Built twice: once with libepoxy (EGL), once
 * against libOSMesa (BLOBCAST_GL_OSMESA defined), where the OSMesa backend is tested the same way.
 */
#include "check.h"
#include "gl.h"
#include "glctx.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifdef BLOBCAST_GL_OSMESA
#define BACKEND GLCTX_OSMESA
#define NAME "test_glctx_osmesa"
#else
#define BACKEND GLCTX_EGL
#define NAME "test_glctx"
#endif

#ifdef BLOBCAST_GL_OSMESA
/* LeakSanitizer hook (an unused function without sanitizers): libOSMesa keeps a few hundred bytes
 * of context state past OSMesaDestroyContext (Mesa's, not ours; the EGL build runs with no
 * suppression). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\n";
}
#endif

static void test_parse(void)
{
    const char *names[] = {"auto", "glfw", "egl", "osmesa"};
    for (int i = 0; i < 4; i++) {
        glctx_backend b = (glctx_backend)-1;
        int rc = glctx_parse_backend(names[i], &b);
        CHECK(rc == 0, "parse %s: expected 0, got %d", names[i], rc);
        CHECK(strcmp(glctx_backend_name(b), names[i]) == 0, "round trip %s: got %s", names[i],
              glctx_backend_name(b));
    }
    glctx_backend b = GLCTX_EGL;
    const char *bad[] = {"", "EGL", "egl ", "x11", "osmesa2"};
    for (int i = 0; i < 5; i++) {
        int rc = glctx_parse_backend(bad[i], &b);
        CHECK(rc == -EINVAL, "parse '%s': expected -EINVAL, got %d", bad[i], rc);
    }
    CHECK(glctx_parse_backend(NULL, &b) == -EINVAL, "parse NULL should be -EINVAL");
}

/* Clears the default target: all to (r,g,b), then the top half to green; checks both. */
static void check_clear(glctx *c, int w, int h, uint8_t r, uint8_t g, uint8_t b)
{
    glBindFramebuffer(GL_FRAMEBUFFER, glctx_framebuffer(c));
    glViewport(0, 0, w, h);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(r / 255.0f, g / 255.0f, b / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, h / 2, w, h - h / 2); /* GL rows run bottom up: this is the top half */
    glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    uint8_t *px = malloc((size_t)w * h * 4);
    int rc = glctx_read_pixels(c, px);
    CHECK(rc == 0, "read_pixels: expected 0, got %d", rc);
    const uint8_t *top = px, *bottom = px + ((size_t)(h - 1) * w + (w - 1)) * 4;
    CHECK(top[0] == 0 && top[1] == 255 && top[2] == 0 && top[3] == 255,
          "top-left pixel: expected 0,255,0,255, got %u,%u,%u,%u", top[0], top[1], top[2], top[3]);
    CHECK(bottom[0] == r && bottom[1] == g && bottom[2] == b && bottom[3] == 255,
          "bottom-right pixel: expected %u,%u,%u,255, got %u,%u,%u,%u", r, g, b, bottom[0],
          bottom[1], bottom[2], bottom[3]);
    free(px);
}

int main(void)
{
    test_parse();
    CHECK(glctx_backend_built(BACKEND), "backend %s should be built", glctx_backend_name(BACKEND));

    /* Bad sizes are refused before any GL is touched. */
    glctx *c = NULL;
    char err[256];
    glctx_opts bad = {.backend = BACKEND, .width = 0, .height = 64};
    int rc = glctx_create(&c, &bad, err, sizeof err);
    CHECK(rc == -EINVAL && c == NULL, "size 0x64: expected -EINVAL, got %d", rc);
    CHECK(err[0] != '\0', "size 0x64: expected a message");

    glctx_opts o = {.backend = BACKEND, .width = 96, .height = 64, .title = NAME};
    rc = glctx_create(&c, &o, err, sizeof err);
    if (rc != 0) {
        char why[400];
        snprintf(why, sizeof why, "no %s GL context can be made here: %s",
                 glctx_backend_name(BACKEND), err);
        test_gl_unavailable(why);
    }
    printf("%s: %s\n", glctx_backend_name(glctx_kind(c)), glctx_describe(c));
    CHECK(glctx_kind(c) == BACKEND, "kind: expected %s, got %s", glctx_backend_name(BACKEND),
          glctx_backend_name(glctx_kind(c)));
    CHECK(!glctx_has_window(c), "headless backend claims a window");
    int major = 0, minor = 0;
    glctx_gl_version(&major, &minor);
    CHECK(major * 10 + minor >= 43, "GL version: expected >= 4.3, got %d.%d", major, minor);
    GLint mask = 0;
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
    CHECK(mask & GL_CONTEXT_CORE_PROFILE_BIT, "profile mask: expected core bit, got 0x%x",
          (unsigned)mask);
    int w = 0, h = 0;
    glctx_size(c, &w, &h);
    CHECK(w == 96 && h == 64, "size: expected 96x64, got %dx%d", w, h);
    CHECK(glctx_framebuffer(c) != 0, "headless backend should have an offscreen target");
    check_clear(c, w, h, 200, 10, 30);
    glctx_input in;
    memset(&in, 0x55, sizeof in);
    glctx_poll(c, &in);
    CHECK(in.width == 96 && in.height == 64 && in.keys[0] == 0 && !in.should_close,
          "headless poll: expected 96x64, no keys, got %dx%d key %d close %d", in.width, in.height,
          in.keys[0], in.should_close);
    glctx_swap(c);
    CHECK(strstr(glctx_describe(c), "/") != NULL, "describe: got '%s'", glctx_describe(c));

    /* A second live context renders independently of the first. */
    glctx *c2 = NULL;
    glctx_opts o2 = {.backend = BACKEND, .width = 32, .height = 48};
    rc = glctx_create(&c2, &o2, err, sizeof err);
    CHECK(rc == 0, "second context: expected 0, got %d (%s)", rc, err);
    if (rc == 0) {
        check_clear(c2, 32, 48, 5, 6, 7);
        CHECK(glctx_make_current(c) == 0, "make_current back to the first failed");
        check_clear(c, w, h, 1, 2, 3);
        glctx_destroy(c2);
    }
    CHECK(glctx_make_current(c) == 0, "make_current after destroying the second failed");
    check_clear(c, w, h, 9, 8, 7);
    glctx_destroy(c);

#ifndef BLOBCAST_GL_OSMESA
    /* Each EGL platform on its own, where this EGL has it (Mesa has both). */
    const char *platforms[] = {"surfaceless", "device"};
    for (int i = 0; i < 2; i++) {
        setenv("BLOBCAST_EGL_PLATFORM", platforms[i], 1);
        glctx *e = NULL;
        glctx_opts eo = {.backend = GLCTX_EGL, .width = 40, .height = 30};
        rc = glctx_create(&e, &eo, err, sizeof err);
        if (rc != 0) {
            printf("note: EGL platform %s not available here: %s\n", platforms[i], err);
            continue;
        }
        printf("egl platform %s: %s\n", platforms[i], glctx_describe(e));
        glctx_gl_version(&major, &minor);
        CHECK(major * 10 + minor >= 43, "%s: GL version: expected >= 4.3, got %d.%d", platforms[i],
              major, minor);
        check_clear(e, 40, 30, 50, 60, 70);
        glctx_destroy(e);
    }
    unsetenv("BLOBCAST_EGL_PLATFORM");
#endif
    glctx_destroy(NULL);
    return test_finish(NAME);
}
