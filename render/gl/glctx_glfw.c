/* glctx_glfw.c: the window backend, GLFW 3.3.
 *
 * A 4.5 core window (4.4, 4.3 tried after), GL entry points through libepoxy (it resolves
 * them for the GLX or EGL context GLFW made). Input arrives through GLFW callbacks into a
 * small per-window accumulator that glctx_poll hands over and clears: keys pressed since the
 * last poll, scroll since the last poll; cursor, buttons and framebuffer size are sampled at
 * poll time.
 *
 * glfwInit/glfwTerminate are process-wide: a count of live windows decides when to
 * terminate. GLFW reports errors through a callback; the last message is kept for err.
 * GLFW is not thread-safe: use every window from the main thread.
 *
 * Read the back buffer before glctx_swap: after the swap the buffer's content is undefined
 * (under Xvfb the front buffer reads zeros, measured).
 */
#include "glctx_backend.h"

#include "gl.h"
#include "xalloc.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct glfw_state {
    GLFWwindow *win;
    int keys[16];
    int nkeys;
    double scroll_y;
} glfw_state;

static int glfw_windows; /* live windows; glfwTerminate when it drops to 0 */
static char glfw_last_error[256];

static void on_error(int code, const char *desc)
{
    snprintf(glfw_last_error, sizeof glfw_last_error, "%s (0x%x)", desc ? desc : "?", code);
}

static void on_key(GLFWwindow *w, int key, int scancode, int action, int mods)
{
    (void)scancode, (void)mods;
    glfw_state *s = glfwGetWindowUserPointer(w);
    if (!s || key == GLFW_KEY_UNKNOWN || action == GLFW_RELEASE)
        return;
    if (s->nkeys < (int)(sizeof s->keys / sizeof s->keys[0]) - 1)
        s->keys[s->nkeys++] = key;
}

static void on_scroll(GLFWwindow *w, double dx, double dy)
{
    (void)dx;
    glfw_state *s = glfwGetWindowUserPointer(w);
    if (s)
        s->scroll_y += dy;
}

static void glfw_release(void)
{
    if (--glfw_windows == 0)
        glfwTerminate();
}

static void glfw_destroy(glctx *c)
{
    glfw_state *s = c->priv;
    if (!s)
        return;
    if (s->win) {
        glfwDestroyWindow(s->win);
        glfw_release();
    }
    free(s);
    c->priv = NULL;
}

static void glfw_set_title(glctx *c, const char *title)
{
    glfw_state *s = c->priv;
    glfwSetWindowTitle(s->win, title);
}

static void glfw_poll(glctx *c, glctx_input *in)
{
    glfw_state *s = c->priv;
    glfwPollEvents();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(s->win, &fw, &fh);
    if (fw > 0 && fh > 0) {
        c->width = fw;
        c->height = fh;
    }
    if (in) {
        memset(in, 0, sizeof *in);
        glfwGetCursorPos(s->win, &in->mouse_x, &in->mouse_y);
        if (glfwGetMouseButton(s->win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS)
            in->buttons |= 1;
        if (glfwGetMouseButton(s->win, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
            in->buttons |= 2;
        if (glfwGetMouseButton(s->win, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS)
            in->buttons |= 4;
        in->scroll_y = s->scroll_y;
        memcpy(in->keys, s->keys, sizeof s->keys);
        in->keys[s->nkeys] = 0;
        in->width = c->width;
        in->height = c->height;
        in->should_close = glfwWindowShouldClose(s->win);
    }
    s->scroll_y = 0;
    s->nkeys = 0;
}

static void glfw_swap(glctx *c)
{
    glfw_state *s = c->priv;
    glfwSwapBuffers(s->win);
}

static int glfw_make_current(glctx *c)
{
    glfw_state *s = c->priv;
    glfwMakeContextCurrent(s->win);
    return 0;
}

static const glctx_ops glfw_ops = {
    .destroy = glfw_destroy,
    .set_title = glfw_set_title,
    .poll = glfw_poll,
    .swap = glfw_swap,
    .make_current = glfw_make_current,
};

int glctx_glfw_create(glctx *c, const glctx_opts *o, char *err, size_t errlen)
{
    glfwSetErrorCallback(on_error);
    glfw_last_error[0] = '\0';
    if (glfw_windows == 0 && !glfwInit()) {
        snprintf(err, errlen, "glfw: init failed: %s",
                 glfw_last_error[0] ? glfw_last_error : "no display?");
        return -ENODEV;
    }
    glfw_windows++;
    GLFWwindow *win = NULL;
    for (int minor = 5; minor >= 3 && !win; minor--) {
        glfwDefaultWindowHints();
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, minor);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, o->debug ? GLFW_TRUE : GLFW_FALSE);
        glfwWindowHint(GLFW_DEPTH_BITS, 24);
        win = glfwCreateWindow(o->width, o->height, o->title ? o->title : "blobcast", NULL, NULL);
    }
    if (!win) {
        snprintf(err, errlen, "glfw: cannot open a GL 4.3+ core window: %s",
                 glfw_last_error[0] ? glfw_last_error : "unknown error");
        glfw_release();
        return -ENODEV;
    }
    glfw_state *s = xcalloc(1, sizeof *s);
    s->win = win;
    glfwSetWindowUserPointer(win, s);
    glfwSetKeyCallback(win, on_key);
    glfwSetScrollCallback(win, on_scroll);
    glfwMakeContextCurrent(win);
    glfwSwapInterval(0);
    c->priv = s;
    c->ops = &glfw_ops;
    c->kind = GLCTX_GLFW;
    c->window = 1;
    c->fbo = 0;
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win, &fw, &fh);
    if (fw > 0 && fh > 0) {
        c->width = fw;
        c->height = fh;
    }
    if (o->debug)
        glctx_install_debug();
    return 0;
}
