/* glctx.h: a GL 4.5 core (or the highest >= 4.3 available) context behind one interface,
 * with backends in files named for the platform: glctx_glfw.c (a window), glctx_egl.c
 * (headless, Mesa's surfaceless platform), glctx_osmesa.c (optional, where the library
 * exists). All GL code in render/ includes "gl.h" and nothing else for GL.
 *
 * Errors: create returns 0 or a negative code and writes one line into err.
 */
#ifndef BLOBCAST_GLCTX_H
#define BLOBCAST_GLCTX_H

#include <stddef.h>

typedef enum glctx_backend {
    GLCTX_AUTO = 0, /* window when there is a display, else EGL */
    GLCTX_GLFW,
    GLCTX_EGL,
    GLCTX_OSMESA,
} glctx_backend;

typedef struct glctx glctx;

typedef struct glctx_opts {
    glctx_backend backend;
    int width, height; /* window size, or the size of the offscreen default target */
    const char *title; /* window title */
    int debug;         /* ask for a debug context and log GL errors */
} glctx_opts;

/* Input events from a window backend, for the viewer's camera and keys. */
typedef struct glctx_input {
    double mouse_x, mouse_y;
    int buttons;       /* bit 0 left, 1 right, 2 middle */
    double scroll_y;   /* accumulated since last poll */
    int keys[16];      /* key codes pressed since last poll (GLFW key codes), 0-terminated */
    int width, height; /* current framebuffer size */
    int should_close;
} glctx_input;

int glctx_create(glctx **out, const glctx_opts *opts, char *err, size_t errlen);
void glctx_destroy(glctx *c); /* NULL is a no-op */
glctx_backend glctx_kind(const glctx *c);
const char *glctx_backend_name(glctx_backend b);
int glctx_parse_backend(const char *s, glctx_backend *out); /* 0 or -EINVAL */
/* 1 when the context has a visible window (then glctx_swap presents it). */
int glctx_has_window(const glctx *c);
void glctx_set_title(glctx *c, const char *title);
/* Processes window events (no-op headless) and fills in (may be NULL). */
void glctx_poll(glctx *c, glctx_input *in);
void glctx_swap(glctx *c);
/* "GL_RENDERER / GL_VERSION" of the current context. */
const char *glctx_describe(glctx *c);

/* Added with the backends. */
/* Makes c current on the calling thread. 0 or -EIO. */
int glctx_make_current(glctx *c);
/* Current size of the default target (window framebuffer or offscreen target). */
void glctx_size(const glctx *c, int *width, int *height);
/* The framebuffer object standing in for the default framebuffer: 0 with a window, the
 * offscreen target's name headless (surfaceless EGL and OSMesa have no usable FBO 0).
 * Bind it where a window would bind 0. */
unsigned glctx_framebuffer(const glctx *c);
/* Reads the default target (the back buffer of a window: call before glctx_swap) as RGBA8,
 * top row first, into rgba (4 * width * height bytes of glctx_size). 0 or -EIO. */
int glctx_read_pixels(glctx *c, unsigned char *rgba);
/* 1 when this build can create contexts of backend b (GLCTX_AUTO: any), else 0. */
int glctx_backend_built(glctx_backend b);
/* Major and minor GL version of the current context (parsed from GL_VERSION). */
void glctx_gl_version(int *major, int *minor);

#endif
