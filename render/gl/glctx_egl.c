/* glctx_egl.c: the headless backend, Mesa's surfaceless EGL platform.
 *
 * eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY) needs no X,
 * no Wayland and no GBM device; with EGL_KHR_no_config_context and
 * EGL_KHR_surfaceless_context the context is made current with no config and no surface
 * (measured here, see docs/design.md section 6); without no-config contexts any desktop-GL
 * config is taken (the context still draws only into framebuffer objects). There is then no usable
 * framebuffer 0, so the backend creates an offscreen target of the requested size
 * (glctx_framebuffer names it).
 *
 * Where the surfaceless platform is missing (NVIDIA's EGL), the first EGL device
 * (EGL_EXT_platform_device, hardware before software) is used the same way.
 *
 * Versions are tried from 4.5 core down to 4.3 core; 4.6 fails on Mesa 22.3.
 * Entry points come from libepoxy (include <epoxy/egl.h>, never <EGL/egl.h>: mixing them
 * breaks epoxy's dispatch).
 */
#include "glctx_backend.h"

#include "gl.h"
#include "xalloc.h"

#include <epoxy/egl.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct egl_state {
    EGLDisplay dpy;
    EGLContext ctx;
} egl_state;

static void egl_destroy(glctx *c)
{
    egl_state *s = c->priv;
    if (!s)
        return;
    if (s->ctx != EGL_NO_CONTEXT) {
        if (eglGetCurrentContext() == s->ctx)
            glctx_offscreen_destroy(c);
        eglMakeCurrent(s->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(s->dpy, s->ctx);
    }
    /* No eglTerminate: the display is shared by every context of the process and Mesa
     * reference-counts nothing here; terminating would kill a second live context. */
    free(s);
    c->priv = NULL;
}

static int egl_make_current(glctx *c)
{
    egl_state *s = c->priv;
    if (!eglMakeCurrent(s->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, s->ctx))
        return -EIO;
    glBindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    return 0;
}

static void egl_swap(glctx *c)
{
    (void)c;
    glFlush();
}

static const glctx_ops egl_ops = {
    .destroy = egl_destroy,
    .swap = egl_swap,
    .make_current = egl_make_current,
};

/* Mesa's surfaceless platform, or NULL. */
static EGLDisplay open_surfaceless(void)
{
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
        return EGL_NO_DISPLAY;
    return eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
}

/* The first initialisable EGL device, hardware before software (Mesa's llvmpipe device
 * says EGL_MESA_device_software). For EGL implementations without the surfaceless platform
 * (NVIDIA's). Returns an initialised display or EGL_NO_DISPLAY. */
static EGLDisplay open_device(void)
{
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device") ||
        !epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration"))
        return EGL_NO_DISPLAY;
    EGLDeviceEXT devs[16];
    EGLint n = 0;
    if (!eglQueryDevicesEXT(16, devs, &n) || n <= 0)
        return EGL_NO_DISPLAY;
    for (int pass = 0; pass < 2; pass++) {
        for (EGLint i = 0; i < n; i++) {
            const char *ext = NULL;
            if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_query"))
                ext = eglQueryDeviceStringEXT(devs[i], EGL_EXTENSIONS);
            int software = ext && strstr(ext, "EGL_MESA_device_software");
            if (software != pass)
                continue;
            EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devs[i], NULL);
            EGLint a, b;
            if (d != EGL_NO_DISPLAY && eglInitialize(d, &a, &b))
                return d;
        }
    }
    return EGL_NO_DISPLAY;
}

int glctx_egl_create(glctx *c, const glctx_opts *o, char *err, size_t errlen)
{
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_base")) {
        snprintf(err, errlen, "egl: no EGL_EXT_platform_base (is an EGL driver installed?)");
        return -ENODEV;
    }
    /* BLOBCAST_EGL_PLATFORM=surfaceless|device picks one platform (tests, diagnosis);
     * otherwise surfaceless first, then the device platform. */
    const char *want = getenv("BLOBCAST_EGL_PLATFORM");
    int try_sl = !want || !*want || strcmp(want, "surfaceless") == 0;
    int try_dev = !want || !*want || strcmp(want, "device") == 0;
    EGLDisplay dpy = EGL_NO_DISPLAY;
    if (try_sl) {
        dpy = open_surfaceless();
        EGLint vmaj = 0, vmin = 0;
        if (dpy != EGL_NO_DISPLAY && !eglInitialize(dpy, &vmaj, &vmin))
            dpy = EGL_NO_DISPLAY;
    }
    if (dpy == EGL_NO_DISPLAY && try_dev)
        dpy = open_device();
    if (dpy == EGL_NO_DISPLAY) {
        snprintf(err, errlen,
                 "egl: neither the surfaceless platform nor an EGL device works (error 0x%x%s)",
                 eglGetError(), try_sl && try_dev ? "" : "; BLOBCAST_EGL_PLATFORM restricts it");
        return -ENODEV;
    }
    if (!epoxy_has_egl_extension(dpy, "EGL_KHR_surfaceless_context")) {
        snprintf(err, errlen, "egl: display lacks EGL_KHR_surfaceless_context");
        return -ENODEV;
    }
    /* No config where the display allows it (Mesa), else any desktop-GL config. */
    EGLConfig cfg = EGL_NO_CONFIG_KHR;
    if (!epoxy_has_egl_extension(dpy, "EGL_KHR_no_config_context")) {
        const EGLint want_cfg[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLint got = 0;
        if (!eglChooseConfig(dpy, want_cfg, &cfg, 1, &got) || got < 1) {
            snprintf(err, errlen, "egl: no config for desktop OpenGL (error 0x%x)", eglGetError());
            return -ENODEV;
        }
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        snprintf(err, errlen, "egl: desktop OpenGL API not available (error 0x%x)", eglGetError());
        return -ENODEV;
    }
    EGLContext ctx = EGL_NO_CONTEXT;
    for (int minor = 5; minor >= 3 && ctx == EGL_NO_CONTEXT; minor--) {
        EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION,
                          4,
                          EGL_CONTEXT_MINOR_VERSION,
                          minor,
                          EGL_CONTEXT_OPENGL_PROFILE_MASK,
                          EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                          EGL_CONTEXT_OPENGL_DEBUG,
                          o->debug ? EGL_TRUE : EGL_FALSE,
                          EGL_NONE};
        ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, attrs);
    }
    if (ctx == EGL_NO_CONTEXT) {
        snprintf(err, errlen, "egl: cannot create a GL 4.3+ core context (error 0x%x)",
                 eglGetError());
        return -ENODEV;
    }
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        snprintf(err, errlen, "egl: eglMakeCurrent failed (error 0x%x)", eglGetError());
        eglDestroyContext(dpy, ctx);
        return -EIO;
    }
    egl_state *s = xcalloc(1, sizeof *s);
    s->dpy = dpy;
    s->ctx = ctx;
    c->priv = s;
    c->ops = &egl_ops;
    c->kind = GLCTX_EGL;
    c->window = 0;
    if (o->debug)
        glctx_install_debug();
    int rc = glctx_offscreen_create(c, err, errlen);
    if (rc != 0) {
        egl_destroy(c);
        return rc;
    }
    return 0;
}
