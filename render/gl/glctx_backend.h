/* glctx_backend.h: what glctx.c (the dispatch) and the backend files glctx_egl.c,
 * glctx_glfw.c and glctx_osmesa.c share. Not part of the public API.
 *
 * A backend fills in a glctx: its table of operations, its private state and, for headless
 * backends, the offscreen framebuffer that stands in for a window (created here in
 * glctx_offscreen_create, with the context current). Every backend leaves its context
 * current on success.
 */
#ifndef BLOBCAST_GLCTX_BACKEND_H
#define BLOBCAST_GLCTX_BACKEND_H

#include "glctx.h"

typedef struct glctx_ops {
    void (*destroy)(glctx *c); /* frees priv; the dispatch frees the glctx itself */
    void (*set_title)(glctx *c, const char *title);
    void (*poll)(glctx *c, glctx_input *in);
    void (*swap)(glctx *c);
    int (*make_current)(glctx *c);
} glctx_ops;

struct glctx {
    const glctx_ops *ops;
    glctx_backend kind;
    int window; /* 1 when there is a visible window */
    int width, height;
    unsigned fbo, color_rb, depth_rb; /* offscreen default target (headless backends) */
    char desc[256];
    void *priv;
};

/* Each returns 0 (context current, c filled in) or a negative code with one line in err. */
int glctx_egl_create(glctx *c, const glctx_opts *o, char *err, size_t errlen);
int glctx_glfw_create(glctx *c, const glctx_opts *o, char *err, size_t errlen);
int glctx_osmesa_create(glctx *c, const glctx_opts *o, char *err, size_t errlen);

/* Creates and binds the offscreen default target of c->width x c->height (RGBA8 and
 * depth24/stencil8 renderbuffers). Returns 0 or -EIO with a message. */
int glctx_offscreen_create(glctx *c, char *err, size_t errlen);
void glctx_offscreen_destroy(glctx *c);
/* Binds c's default target (glctx_framebuffer) as the draw and read framebuffer. */
void glctx_bind_default(glctx *c);
void glctx_gl_flush(void);
/* Installs the debug-output callback (messages go to stderr: opts.debug asked for it). */
void glctx_install_debug(void);

#endif
