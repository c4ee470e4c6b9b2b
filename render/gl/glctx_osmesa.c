/* glctx_osmesa.c: the software backend through libOSMesa (Mesa's off-screen renderer).
 *
 * Built only into blobcast_gl_osmesa, where gl.h takes GL from <GL/glcorearb.h> with
 * prototypes and the executable links libOSMesa instead of libepoxy/libGL: libepoxy aborts
 * on an OSMesa context ("Couldn't find current GLX or EGL context"), and one process
 * holding both sets of entry points resolves gl* to whichever library the linker saw first.
 * libOSMesa exports only part of the core entry points, so every gl* call of this build is
 * a pointer (gl.h), loaded here with OSMesaGetProcAddress once the context is current.
 * Mesa's pointers are context-independent dispatch stubs, so loading them once is enough.
 *
 * OSMesa needs a client colour buffer to make a context current; the image is rendered
 * into the offscreen target (glctx_framebuffer) like the EGL backend's, so that the two
 * headless backends behave the same. 4.5 core is asked first, then 4.4 and 4.3.
 */
#include "glctx_backend.h"

#include "xalloc.h"

/* Not gl.h: <GL/osmesa.h> includes <GL/gl.h>, which cannot meet the OSMesa build's gl.h
 * (it hides glcorearb.h's 1.1 types and declares the names gl.h turns into pointers). The
 * few GL calls of this file go through glctx.c (glctx_bind_default, glctx_gl_flush). */
#include <GL/osmesa.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct osmesa_state {
    OSMesaContext ctx;
    unsigned char *buffer; /* OSMesa's own colour buffer, 4 * width * height bytes */
    int bw, bh;
} osmesa_state;

static void osmesa_destroy(glctx *c)
{
    osmesa_state *s = c->priv;
    if (!s)
        return;
    if (s->ctx) {
        if (OSMesaGetCurrentContext() == s->ctx)
            glctx_offscreen_destroy(c);
        OSMesaDestroyContext(s->ctx);
    }
    free(s->buffer);
    free(s);
    c->priv = NULL;
}

static int osmesa_make_current(glctx *c)
{
    osmesa_state *s = c->priv;
    if (!OSMesaMakeCurrent(s->ctx, s->buffer, GL_UNSIGNED_BYTE, s->bw, s->bh))
        return -EIO;
    glctx_bind_default(c);
    return 0;
}

static void osmesa_swap(glctx *c)
{
    (void)c;
    glctx_gl_flush();
}

/* The generated loader of the OSMesa build's GL pointers (bc_gl_osmesa_procs.c). */
typedef void (*bc_gl_proc)(void);
int bc_gl_osmesa_load(bc_gl_proc (*getproc)(const char *name));

static const glctx_ops osmesa_ops = {
    .destroy = osmesa_destroy,
    .swap = osmesa_swap,
    .make_current = osmesa_make_current,
};

int glctx_osmesa_create(glctx *c, const glctx_opts *o, char *err, size_t errlen)
{
    OSMesaContext ctx = NULL;
    for (int minor = 5; minor >= 3 && !ctx; minor--) {
        const int attrs[] = {OSMESA_FORMAT,
                             OSMESA_RGBA,
                             OSMESA_DEPTH_BITS,
                             24,
                             OSMESA_STENCIL_BITS,
                             8,
                             OSMESA_PROFILE,
                             OSMESA_CORE_PROFILE,
                             OSMESA_CONTEXT_MAJOR_VERSION,
                             4,
                             OSMESA_CONTEXT_MINOR_VERSION,
                             minor,
                             0};
        ctx = OSMesaCreateContextAttribs(attrs, NULL);
    }
    if (!ctx) {
        snprintf(err, errlen, "osmesa: cannot create a GL 4.3+ core context");
        return -ENODEV;
    }
    osmesa_state *s = xcalloc(1, sizeof *s);
    s->ctx = ctx;
    s->bw = c->width;
    s->bh = c->height;
    s->buffer = xmalloc_array((size_t)c->width * (size_t)c->height, 4);
    c->priv = s;
    c->ops = &osmesa_ops;
    c->kind = GLCTX_OSMESA;
    c->window = 0;
    if (!OSMesaMakeCurrent(ctx, s->buffer, GL_UNSIGNED_BYTE, s->bw, s->bh)) {
        snprintf(err, errlen, "osmesa: OSMesaMakeCurrent failed");
        osmesa_destroy(c);
        return -EIO;
    }
    /* every gl* of this build is a pointer (gl.h): load them for this context */
    int missing = bc_gl_osmesa_load(OSMesaGetProcAddress);
    if (missing > 0 && !OSMesaGetProcAddress("glCreateShader")) {
        snprintf(err, errlen, "osmesa: OSMesaGetProcAddress lacks core entry points (%d missing)",
                 missing);
        osmesa_destroy(c);
        return -ENOTSUP;
    }
    if (o->debug)
        glctx_install_debug();
    int rc = glctx_offscreen_create(c, err, errlen);
    if (rc != 0) {
        osmesa_destroy(c);
        return rc;
    }
    return 0;
}
