/* rc_tiles.h: the screen tiles' candidate lists (rc_tiles.c), binned on the CPU for the
 * default path's walk (rc_pixel.comp with RC_TILES). */
#ifndef BLOBCAST_RC_TILES_H
#define BLOBCAST_RC_TILES_H

#include "nodeset.h"
#include "rc_view.h"

#include <stddef.h>
#include <stdint.h>

/* An entry's node word: with rc_tiles.masks the node in the low 24 bits and the cells of the
 * tile the ball's footprint reaches in the top 8 (bit 2 row + column of the tile's 2 x 4
 * cells of size/2 x size/4 pixels, rows from the top); without, the node alone. */
#define RC_TILES_MASK_SHIFT 24
#define RC_TILES_NODE_BITS 0x00FFFFFFu

/* Screen-tile candidate lists (rc_tiles.c): tile j = ty * nx + tx (rows from the top) lists
 * entry[2 off[j] .. 2 off[j + 1]): pairs (node word, float bits of a lower bound of the entry
 * t of that and every later entry of the list), in the box sort's order; exit_key[] (only when
 * built with exit_keys) holds per entry an upper bound of the exit t of that and every
 * earlier entry. list[0, nonempty) are the tiles with an entry. Buffers are kept and grown. */
typedef struct rc_tiles {
    int size, nx, ny; /* tile edge in pixels; tiles across, down */
    uint32_t nonempty, entries;
    int masks;     /* the node words carry cell masks (cells set, every drawn node index < 2^24) */
    uint32_t *off; /* nx * ny + 1 */
    uint32_t *entry; /* 2 per entry */
    uint32_t *dst;   /* where the last build wrote its entries: entry, or the caller's room */
    float *exit_key; /* 1 per entry */
    uint32_t *list;  /* the non-empty tiles, in row order */
    /* workspace: per drawn ball its tile rectangle and keys, the fill cursors */
    uint32_t *rect, *fill;
    float *kin, *kout;
    size_t off_cap, entry_cap, exit_cap, list_cap, rect_cap, fill_cap, kin_cap, kout_cap;
    uint8_t *cellm[2]; /* per share of the binning, each rectangle's tiles' cell masks */
    size_t cellm_len[2], cellm_cap[2];
    /* Anisotropic kernels: NULL (spheres of radius ball[i]), or per node the iso-ellipsoid's
     * dual matrix rho^2 (G G)^-1 (6 doubles, xx xy xz yy yz zz), set by the caller before a
     * build: each rectangle is then the projected ellipsoid's bounding box (its tangent
     * planes through the eye), padded by a pixel; and with aniso (8 floats per node: G, rho^2,
     * s, rc_prepare.c) the keys are the ellipsoid's where tighter (rc_tiles_reach). */
    const double *dual;
    const float *aniso;
    /* Set by the caller before a build: 1 to give the entries cell masks (rc_tiles.c,
     * "Cells"; a tile whose mask is empty then gets no entry); masks says whether it did. */
    int cells;
    /* Set by the caller before a build, or NULL: per node (indexed by node, not by order) its
     * keys and tile rectangle, made by rc_tiles_ball_of with geometry pre_geom; used by a
     * build without cells whose own geometry is the same, else ignored. */
    const struct rc_tiles_ball *pre;
    const struct rc_tiles_geom *pre_geom;
} rc_tiles;

/* One screen axis of the view (dx or dy, n pixels): unit direction, pixels per unit of
 * x / z, and the offset of pixel 0 (rc_quad.vert's el, e / el and off). */
typedef struct rc_tiles_axis {
    double u[3], el, off;
    int n;
} rc_tiles_axis;

/* What a ball's keys and tile rectangle depend on besides the ball: the eye, the unit view
 * direction f as rc_quad.vert derives it, the two axes and the tiles. rc_tiles_geom_of fills
 * every byte (so two can be compared with memcmp). */
typedef struct rc_tiles_geom {
    double eye[3], f[3];
    rc_tiles_axis ax, ay;
    int width, height, size, nx, ny;
} rc_tiles_geom;
void rc_tiles_geom_of(rc_tiles_geom *g, const double eye[3], const rc_view *v, int width,
                      int height, int size);
/* Whether tile rectangles of geometry g fit rc_tiles_ball's 16-bit tile indices. */
int rc_tiles_geom_fits(const rc_tiles_geom *g);

/* A drawn ball's share of the binning that depends on it alone: its entry and exit keys and
 * its tile rectangle (tiles x0 y0 x1 y1, inclusive; x1 < x0: in no tile). */
typedef struct rc_tiles_ball {
    float kin, kout;
    uint16_t rect[4];
} rc_tiles_ball;
/* Node a's (radius ball; dual and aniso its 6 doubles and 8 floats, or NULL for a sphere)
 * record under geometry g, as the binning computes it. Returns |a - eye| less its reach
 * towards the eye (rc_tiles_reach with both dual and aniso, else ball): rc_order_boxes'
 * distance before its clamp at 0. */
double rc_tiles_ball_of(const rc_tiles_geom *g, const core_node *a, double ball, const double *dual,
                        const float *aniso, rc_tiles_ball *out);
/* How far node i's iso-ellipsoid (its dual matrix, 6 doubles; aniso its 8 floats), as the
 * shader's ellipsoid_segment_of widens it, reaches towards the eye at V = centre - eye
 * (|V| = dist), at most ball: every point x of a segment the shader finds has
 * (x - eye) . V / dist >= dist - reach (docs/raycast-aniso.md, "Keys"). */
double rc_tiles_reach(const double dual[6], const float aniso[8], const double V[3], double dist,
                      double ball);
/* Bins the m drawn balls order[0, m) (nodes' centres, radii ball[]) seen from eye with view
 * v into tiles of size x size pixels of a width x height image (docs/raycast.md "Screen
 * tiles"): every pixel whose ray meets a ball lies in a tile listing it. */
void rc_tiles_build(rc_tiles *t, const core_node *nodes, const float *ball, const uint32_t *order,
                    uint32_t m, const double eye[3], const rc_view *v, int width, int height,
                    int size, int exit_keys);
/* rc_tiles_build, writing the entries (2 total uint32 each) to room(ctx, total) instead of
 * t->entry when room returns non-NULL (a persistently mapped GL buffer); t->dst says where
 * they went. */
void rc_tiles_build_into(rc_tiles *t, const core_node *nodes, const float *ball,
                         const uint32_t *order, uint32_t m, const double eye[3], const rc_view *v,
                         int width, int height, int size, int exit_keys,
                         uint32_t *(*room)(void *ctx, size_t entries), void *ctx);
void rc_tiles_free(rc_tiles *t);

/* The node of an entry's node word w, and its cell mask (all 8 cells without masks). */
static inline uint32_t rc_tiles_node(const rc_tiles *t, uint32_t w)
{
    return t->masks ? w & RC_TILES_NODE_BITS : w;
}
static inline uint32_t rc_tiles_cells(const rc_tiles *t, uint32_t w)
{
    return t->masks ? w >> RC_TILES_MASK_SHIFT : 0xFFu;
}

#endif
