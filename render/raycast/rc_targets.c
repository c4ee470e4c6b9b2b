/* rc_targets.c: the ray caster's render targets: the cast's colour, t, normal, depth,
 * resolved-depth and list-head textures and its FBO, the exit cast's FBO, created or
 * resized to the frame's size on demand, and the readback of one texture (rc_read). */
#include "gl.h"
#include "rc_renderer.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void rc_free_targets(rc_renderer *r)
{
    GLuint t[8] = {r->tex_colour,   r->tex_t,    r->tex_normal, r->tex_depth,
                   r->tex_resolved, r->tex_head, r->tex_exit,   r->tex_depth_exit};
    glDeleteTextures(8, t);
    r->tex_colour = r->tex_t = r->tex_normal = r->tex_depth = r->tex_resolved = r->tex_head = 0;
    r->colour_gen = r->colour_gen + 1 ? r->colour_gen + 1 : 1; /* the kept background is gone */
    r->tex_exit = r->tex_depth_exit = 0;
    r->width = r->height = 0;
    rc_tile_clear_forget(r); /* new targets hold nothing known */
}

static GLuint make_tex(GLenum ifmt, int w, int h)
{
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, ifmt, w, h);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
}

int rc_ensure_targets(rc_renderer *r, int w, int h)
{
    if (r->width == w && r->height == h && r->tex_colour)
        return 0;
    rc_free_targets(r);
    /* the driver zeroes each new texture: seconds for the RGBA32F one at 6144^2, so a stop
     * (rc_set_stop) is looked at after each */
#define RC_TARGET_STOP()                                                                           \
    do {                                                                                           \
        if (r->stop && *r->stop) {                                                                 \
            rc_free_targets(r);                                                                    \
            return -ECANCELED;                                                                     \
        }                                                                                          \
    } while (0)
    r->tex_colour = make_tex(GL_RGBA8, w, h);
    r->tex_t = make_tex(GL_R32F, w, h);
    RC_TARGET_STOP();
    r->tex_normal = make_tex(GL_RGBA32F, w, h);
    RC_TARGET_STOP();
    r->tex_depth = make_tex(GL_DEPTH_COMPONENT32F, w, h);
    r->tex_resolved = make_tex(GL_R32UI, w, h);
    RC_TARGET_STOP();
    r->tex_head = make_tex(GL_R32UI, w, h);
    RC_TARGET_STOP();
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tex_colour, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tex_t, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, r->tex_normal, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->tex_depth, 0);
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    /* the exit cast: its t into location 1, its own depth (kept with GL_GREATER) */
    r->tex_exit = make_tex(GL_R32F, w, h);
    RC_TARGET_STOP();
    r->tex_depth_exit = make_tex(GL_DEPTH_COMPONENT32F, w, h);
    RC_TARGET_STOP();
#undef RC_TARGET_STOP
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_exit);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tex_exit, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->tex_depth_exit,
                           0);
    const GLenum ebufs[3] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_NONE};
    glDrawBuffers(3, ebufs);
    GLenum st_exit = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (st != GL_FRAMEBUFFER_COMPLETE || st_exit != GL_FRAMEBUFFER_COMPLETE) {
        rc_free_targets(r);
        return -EIO;
    }
    r->width = w;
    r->height = h;
    /* the per-pixel lists' pixel list: at most one entry per pixel */
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->buf_pix);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)w * h * sizeof(uint32_t), NULL,
                 GL_DYNAMIC_COPY);
    return 0;
}

void rc_read_tex(GLuint tex, GLenum fmt, GLenum type, int w, int h, size_t px_bytes, void *dst)
{
    size_t row = (size_t)w * px_bytes;
    unsigned char *tmp = xmalloc_array((size_t)h, row);
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_2D, 0, fmt, type, tmp);
    unsigned char *d = dst;
    for (int y = 0; y < h; y++) /* GL rows are bottom first */
        memcpy(d + (size_t)y * row, tmp + (size_t)(h - 1 - y) * row, row);
    free(tmp);
}