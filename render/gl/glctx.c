/* glctx.c: the backend-independent half of glctx.h: the dispatch to the backend files,
 * backend names, the offscreen default target of the headless backends, and the queries
 * every backend answers the same way (describe, version, read-back).
 *
 * Which backends a build holds is decided at compile time: the ordinary build (GL through
 * libepoxy) holds EGL and GLFW; the OSMesa build (BLOBCAST_GL_OSMESA defined, GL entry
 * points straight from libOSMesa, see gl.h) holds only OSMesa, because libepoxy aborts on
 * an OSMesa context and the two sets of entry points must not meet in one executable.
 *
 * GLCTX_AUTO picks a window when DISPLAY or WAYLAND_DISPLAY is set and GLFW comes up, else
 * surfaceless EGL (in the OSMesa build: OSMesa).
 */
#include "glctx_backend.h"

#include "gl.h"
#include "xalloc.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *glctx_backend_name(glctx_backend b)
{
    switch (b) {
    case GLCTX_AUTO:
        return "auto";
    case GLCTX_GLFW:
        return "glfw";
    case GLCTX_EGL:
        return "egl";
    case GLCTX_OSMESA:
        return "osmesa";
    }
    return "unknown";
}

int glctx_parse_backend(const char *s, glctx_backend *out)
{
    static const glctx_backend all[] = {GLCTX_AUTO, GLCTX_GLFW, GLCTX_EGL, GLCTX_OSMESA};
    if (!s || !out)
        return -EINVAL;
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        if (strcmp(s, glctx_backend_name(all[i])) == 0) {
            *out = all[i];
            return 0;
        }
    }
    return -EINVAL;
}

int glctx_backend_built(glctx_backend b)
{
#ifdef BLOBCAST_GL_OSMESA
    return b == GLCTX_AUTO || b == GLCTX_OSMESA;
#else
    return b == GLCTX_AUTO || b == GLCTX_EGL || b == GLCTX_GLFW;
#endif
}

#ifndef BLOBCAST_GL_OSMESA
static int has_display(void)
{
    const char *x = getenv("DISPLAY"), *w = getenv("WAYLAND_DISPLAY");
    return (x && *x) || (w && *w);
}
#endif

int glctx_create(glctx **out, const glctx_opts *opts, char *err, size_t errlen)
{
    char dummy[8];
    if (!err || errlen == 0) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = '\0';
    if (!out || !opts) {
        snprintf(err, errlen, "glctx_create: missing argument");
        return -EINVAL;
    }
    *out = NULL;
    if (opts->width <= 0 || opts->height <= 0 || opts->width > 16384 || opts->height > 16384) {
        snprintf(err, errlen, "bad context size %dx%d (1..16384 each)", opts->width, opts->height);
        return -EINVAL;
    }
    if (!glctx_backend_built(opts->backend)) {
        snprintf(err, errlen, "backend %s is not in this build%s",
                 glctx_backend_name(opts->backend),
                 opts->backend == GLCTX_OSMESA ? " (OSMesa has its own executable)" : "");
        return -ENOTSUP;
    }
    glctx *c = xcalloc(1, sizeof *c);
    c->width = opts->width;
    c->height = opts->height;
    int rc;
#ifdef BLOBCAST_GL_OSMESA
    rc = glctx_osmesa_create(c, opts, err, errlen);
#else
    switch (opts->backend) {
    case GLCTX_GLFW:
        rc = glctx_glfw_create(c, opts, err, errlen);
        break;
    case GLCTX_EGL:
        rc = glctx_egl_create(c, opts, err, errlen);
        break;
    default:
        rc = -ENODEV;
        if (has_display()) {
            char werr[256];
            rc = glctx_glfw_create(c, opts, werr, sizeof werr);
        }
        if (rc != 0)
            rc = glctx_egl_create(c, opts, err, errlen);
        break;
    }
#endif
    if (rc != 0) {
        free(c);
        return rc;
    }
    const char *ren = (const char *)glGetString(GL_RENDERER);
    const char *ver = (const char *)glGetString(GL_VERSION);
    snprintf(c->desc, sizeof c->desc, "%s / %s", ren ? ren : "?", ver ? ver : "?");
    int major = 0, minor = 0;
    glctx_gl_version(&major, &minor);
    if (major * 10 + minor < 43) {
        snprintf(err, errlen, "%s context is GL %d.%d, need >= 4.3 core",
                 glctx_backend_name(c->kind), major, minor);
        glctx_destroy(c);
        return -ENOTSUP;
    }
    *out = c;
    return 0;
}

void glctx_destroy(glctx *c)
{
    if (!c)
        return;
    if (c->ops && c->ops->destroy)
        c->ops->destroy(c);
    free(c);
}

glctx_backend glctx_kind(const glctx *c)
{
    return c ? c->kind : GLCTX_AUTO;
}

int glctx_has_window(const glctx *c)
{
    return c ? c->window : 0;
}

void glctx_set_title(glctx *c, const char *title)
{
    if (c && title && c->ops->set_title)
        c->ops->set_title(c, title);
}

void glctx_poll(glctx *c, glctx_input *in)
{
    if (c && c->ops->poll) {
        c->ops->poll(c, in);
        return;
    }
    if (in) {
        memset(in, 0, sizeof *in);
        if (c) {
            in->width = c->width;
            in->height = c->height;
        }
    }
}

void glctx_swap(glctx *c)
{
    if (c && c->ops->swap)
        c->ops->swap(c);
}

const char *glctx_describe(glctx *c)
{
    return c ? c->desc : "";
}

int glctx_make_current(glctx *c)
{
    if (!c)
        return -EINVAL;
    return c->ops->make_current ? c->ops->make_current(c) : 0;
}

void glctx_size(const glctx *c, int *width, int *height)
{
    if (width)
        *width = c ? c->width : 0;
    if (height)
        *height = c ? c->height : 0;
}

unsigned glctx_framebuffer(const glctx *c)
{
    return c ? c->fbo : 0;
}

void glctx_gl_version(int *major, int *minor)
{
    GLint ma = 0, mi = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &ma);
    glGetIntegerv(GL_MINOR_VERSION, &mi);
    if (ma == 0) { /* a pre-3.0 context does not know the enums: parse the string */
        const char *v = (const char *)glGetString(GL_VERSION);
        if (v)
            sscanf(v, "%d.%d", &ma, &mi);
    }
    if (major)
        *major = ma;
    if (minor)
        *minor = mi;
}

int glctx_read_pixels(glctx *c, unsigned char *rgba)
{
    if (!c || !rgba)
        return -EINVAL;
    int w = c->width, h = c->height;
    while (glGetError() != GL_NO_ERROR)
        ;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, c->fbo);
    if (c->fbo == 0)
        glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    if (glGetError() != GL_NO_ERROR)
        return -EIO;
    /* GL rows run bottom to top; the convention everywhere else is top row first. */
    size_t row = (size_t)w * 4;
    unsigned char *tmp = xmalloc(row);
    for (int j = 0; j < h / 2; j++) {
        unsigned char *a = rgba + (size_t)j * row, *b = rgba + (size_t)(h - 1 - j) * row;
        memcpy(tmp, a, row);
        memcpy(a, b, row);
        memcpy(b, tmp, row);
    }
    free(tmp);
    return 0;
}

int glctx_offscreen_create(glctx *c, char *err, size_t errlen)
{
    glGenFramebuffers(1, &c->fbo);
    glGenRenderbuffers(1, &c->color_rb);
    glGenRenderbuffers(1, &c->depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, c->color_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, c->width, c->height);
    glBindRenderbuffer(GL_RENDERBUFFER, c->depth_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, c->width, c->height);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c->color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                              c->depth_rb);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, errlen, "offscreen framebuffer incomplete (0x%x)", (unsigned)st);
        glctx_offscreen_destroy(c);
        return -EIO;
    }
    glViewport(0, 0, c->width, c->height);
    return 0;
}

void glctx_bind_default(glctx *c)
{
    glBindFramebuffer(GL_FRAMEBUFFER, c->fbo);
}

void glctx_gl_flush(void)
{
    glFlush();
}

void glctx_offscreen_destroy(glctx *c)
{
    if (c->fbo) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &c->fbo);
    }
    if (c->color_rb)
        glDeleteRenderbuffers(1, &c->color_rb);
    if (c->depth_rb)
        glDeleteRenderbuffers(1, &c->depth_rb);
    c->fbo = c->color_rb = c->depth_rb = 0;
}

static void APIENTRY debug_cb(GLenum source, GLenum type, GLuint id, GLenum severity,
                              GLsizei length, const GLchar *msg, const void *user)
{
    (void)source, (void)id, (void)length, (void)user;
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION)
        return;
    fprintf(stderr, "gl debug: %s0x%x: %s\n", type == GL_DEBUG_TYPE_ERROR ? "ERROR " : "",
            (unsigned)type, msg);
}

void glctx_install_debug(void)
{
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(debug_cb, NULL);
}
