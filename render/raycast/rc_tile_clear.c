/* rc_tile_clear.c: the screen tiles' frames without a full-screen clear of the t and normal
 * targets (docs/raycast-poster.md, "The ninth round").
 *
 * Idea. Every other path clears t and the normal and writes them where it hits. On llvmpipe
 * the clear is a fill on the rasteriser threads, the RGBA32F normal 16 bytes at a time per
 * pixel (about 0.9 CPU ms of the poster's frame at 512 x 512). The tiles' first walk writes
 * every pixel of every non-empty tile instead: t and the normal at a hit, zeros at a miss
 * (rc_pixel.comp). So after a tile frame only the pixels of that frame's non-empty tiles can
 * hold anything but zero, and the next frame on the same grid needs zeros only in the tiles
 * that were non-empty then and are empty now ("stale"): rc_tile_zero.comp writes them, one
 * workgroup per stale tile. The targets then hold the bytes a clear and the walk would have
 * left, so the pictures cannot change.
 *
 * Invariant. tc_size != 0 means: t and the normal are zero at every pixel outside the tiles
 * of tc_dirty (the last tile frame's non-empty tiles, on the grid tc_nx x tc_ny of tc_size
 * pixels). Whatever else writes those targets or leaves a walk unfinished forgets the
 * record (rc_tile_clear_forget): new targets (rc_free_targets), a frame of another path, a
 * tile frame without a walk, a cancelled walk. A frame without a record clears as before and
 * starts one.
 *
 * A frame with more than a share 1 / RC_TILE_CLEAR_SHARE of the grid's tiles stale (a camera
 * jump) clears instead; so does one whose zeroing program cannot be built. Either way the
 * same bytes. */
#include "gl.h"
#include "rc_renderer.h"
#include "xalloc.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* a stale tile's zeros cost more than its share of the clear (a dispatch's workgroup
 * against a fill; bench/results/issue20/poster9-stale.txt) */
#define RC_TILE_CLEAR_SHARE 8u

void rc_tile_clear_forget(rc_renderer *r)
{
    r->tc_size = 0;
    r->tc_nstale = 0;
}

void rc_tile_clear_free(rc_renderer *r)
{
    free(r->tc_dirty);
    free(r->tc_stale);
    r->tc_dirty = NULL;
    r->tc_stale = NULL;
    r->tc_cap = 0;
    if (r->buf_tc_stale)
        glDeleteBuffers(1, &r->buf_tc_stale);
    if (r->prog_tc_zero)
        glDeleteProgram(r->prog_tc_zero);
    r->buf_tc_stale = r->prog_tc_zero = 0;
    r->tc_zero_failed = 0;
    r->tc_stale_cap = 0;
    rc_tile_clear_forget(r);
}

/* Records this frame's non-empty tiles as the dirty ones; the stale list is what was dirty
 * and is not now (computed before the record moves on). */
static void record(rc_renderer *r, int stale)
{
    const rc_tiles *t = &r->tiles;
    size_t ntile = (size_t)t->nx * (size_t)t->ny;
    r->tc_nstale = 0;
    for (uint32_t k = 0; k < t->nonempty; k++)
        if (t->list[k] < ntile)
            r->tc_dirty[t->list[k]] |= 2; /* 2: dirty after this frame */
    for (size_t i = 0; i < ntile; i++) {
        uint8_t d = r->tc_dirty[i];
        if (stale && d == 1)
            r->tc_stale[r->tc_nstale++] = (uint32_t)i;
        r->tc_dirty[i] = d >> 1;
    }
    r->tc_nx = t->nx;
    r->tc_ny = t->ny;
    r->tc_size = t->size;
}

/* The zeroing program, built on first use; 0 when it cannot be (then every frame clears). */
static unsigned zero_program(rc_renderer *r)
{
    if (r->prog_tc_zero || r->tc_zero_failed)
        return r->prog_tc_zero;
    char err[512];
    r->prog_tc_zero = rc_program_build(RC_PROGRAM_TILE_ZERO, "", err, sizeof err);
    r->tc_zero_failed = r->prog_tc_zero == 0;
    if (r->prog_tc_zero) {
        r->u_tc_tile = glGetUniformLocation(r->prog_tc_zero, "u_tile_size");
        r->u_tc_size = glGetUniformLocation(r->prog_tc_zero, "u_size");
    }
    return r->prog_tc_zero;
}

int rc_tile_clear_plan(rc_renderer *r)
{
    const rc_tiles *t = &r->tiles;
    size_t ntile = (size_t)t->nx * (size_t)t->ny;
    if (r->tc_cap < ntile) {
        free(r->tc_dirty);
        free(r->tc_stale);
        r->tc_dirty = xmalloc_array(ntile, 1);
        r->tc_stale = xmalloc_array(ntile, sizeof *r->tc_stale);
        r->tc_cap = ntile;
        r->tc_size = 0; /* the grid is new */
    }
    int same = r->tc_size == t->size && r->tc_nx == t->nx && r->tc_ny == t->ny;
    if (!same)
        memset(r->tc_dirty, 0, ntile);
    record(r, same);
    if (same && (size_t)r->tc_nstale * RC_TILE_CLEAR_SHARE <= ntile &&
        (!r->tc_nstale || zero_program(r))) {
        if (r->tc_nstale) {
            size_t bytes = (size_t)r->tc_nstale * sizeof *r->tc_stale;
            if (!r->buf_tc_stale)
                glGenBuffers(1, &r->buf_tc_stale);
            glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->buf_tc_stale);
            if (bytes > r->tc_stale_cap) {
                r->tc_stale_cap = bytes + bytes / 4;
                glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)r->tc_stale_cap, NULL,
                             GL_DYNAMIC_DRAW);
            }
            glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, (GLsizeiptr)bytes, r->tc_stale);
        }
        return 0;
    }
    r->tc_nstale = 0; /* the clear zeroes them */
    return 1;
}

void rc_tile_clear_draw(rc_renderer *r)
{
    if (!r->tc_nstale)
        return;
    glUseProgram(r->prog_tc_zero);
    glUniform1i(r->u_tc_tile, r->tc_size);
    glUniform2i(r->u_tc_size, r->width, r->height);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, r->buf_tc_stale);
    glBindImageTexture(3, r->tex_t, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
    glBindImageTexture(4, r->tex_normal, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glDispatchCompute(r->tc_nstale, 1, 1);
}
