/* rc_internal.h: the CPU-side pieces of the ray caster (raycast.c), one concept per file:
 * neighbour lists (rc_lists.c), interior culling (rc_cull.c), the ambient grid
 * (rc_ambient.c). Not a public API: only render/ and the ray caster's tests include it. */
#ifndef BLOBCAST_RC_INTERNAL_H
#define BLOBCAST_RC_INTERNAL_H

#include "nodeset.h"
#include "raycast.h"

#include <stddef.h>
#include <stdint.h>

/* Workspace of one list-building thread, kept between builds (no per-frame allocation). */
typedef struct rc_lists_scratch {
    uint32_t *runs;  /* the scanned runs of a group of nodes: (start, end) pairs */
    uint32_t *lists; /* the group's lists before they are copied out */
    size_t runs_cap, lists_cap;
} rc_lists_scratch;

/* Per-node term lists: node i's terms are index[range[2i] .. range[2i] + range[2i+1]).
 * index is the lists' own storage (own) or, after rc_lists_build_into, the caller's buffer
 * (a mapped GL buffer: the lists are written where the shader reads them). The entries lie
 * in index[0 .. index_count), possibly with an unreferenced gap between the two threads'
 * parts. The other fields are the builder's workspace, reused from build to build. */
typedef struct rc_lists {
    uint32_t *range; /* 2 per node: offset, count */
    uint32_t *index;
    size_t index_count; /* extent of index in use (gap included) */
    size_t entries;     /* entries of all lists (index_count less the gap) */
    uint32_t nodes;
    uint32_t max_count;
    /* workspace (rc_lists.c) */
    uint32_t *own;
    size_t own_cap, range_cap, node_cap, cell_cap;
    uint32_t *cell_start; /* counting sort of the nodes into grid cells */
    uint32_t *sorted;     /* node indices in cell order */
    float *pos;           /* in cell order: node_cap x, then y, z and R */
    uint32_t *cell_of;
    rc_lists_scratch ws[2];
    double share0; /* thread 0's share of the last build's entries (where thread 1 starts) */
    /* the last build's pieces: grid (bounds and counting sort), fill, merge; wall and
     * process CPU ms */
    double ms[3], cpu[3];
} rc_lists;

/* Ball radius of every node for the scene's field (rho_i bounded, R_i classic) into ball. */
void rc_ball_radii(const rc_scene *s, float *ball);
/* Exact lists: every node j whose support reaches ball i, |p_j - p_i| < ball_i + R_j
 * (i itself included; a few j just beyond that reach may be included too, which only adds
 * terms that are 0 on the ball), found with a uniform grid on two threads. Non-finite
 * input never makes it loop or fail, only slow (rc_lists.c). */
void rc_lists_build(rc_lists *l, const rc_node *nodes, const float *ball, uint32_t n);
/* The same lists written straight into dst (cap entries; no copy: both threads write their
 * parts into it). Returns 0, or -ENOSPC when dst is too small (the lists are void then; grow
 * dst, e.g. to twice cap, and build again). index then points into dst. */
int rc_lists_build_into(rc_lists *l, const rc_node *nodes, const float *ball, uint32_t n,
                        uint32_t *dst, size_t cap);
/* Entries a destination for the next build of n nodes should hold: the last build's with a
 * quarter more (64 per node before any build). */
size_t rc_lists_room(const rc_lists *l, uint32_t n);
/* The k nearest (by centre distance) of each exact list, nearest first. */
void rc_lists_knn(rc_lists *dst, const rc_lists *exact, const rc_node *nodes, int k);
/* Moves the entries into the lists' own storage (a copy) if they lie in a caller's buffer:
 * before that buffer is overwritten or freed. */
void rc_lists_own(rc_lists *l);
/* The identity list 0..n-1 appended as one extra entry (for the brute-force pass); returns
 * its offset in index. */
uint32_t rc_lists_append_all(rc_lists *l, uint32_t n);
void rc_lists_free(rc_lists *l);

/* Marks inside[i] = 1 for every node whose whole ball provably lies strictly inside the
 * surface (field > T everywhere in it), using its exact list. Returns how many. Runs on
 * two threads (pthreads) for large scenes; its cost is bounded (rc_cull.c). */
uint32_t rc_cull_interior(const rc_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, rc_field field, uint8_t *inside);
/* The culling's third-order bound of one term (exposed for its test): the largest
 * |d^3/dt^3 P(x + t v)| R^3 over unit v and points whose u = |x - p|^2 / R^2 lies in
 * [umin, umax], P = K^2 - T K (bounded) or K (classic) with K = s (1 - u)^2 taken as a
 * polynomial also past u = 1 (rc_cull.c). */
double rc_cull_third_bound(int classic, double umin, double umax, double s, double T);

/* The ambient grid: res[0..2] voxels over [lo, hi], voxel centres sampled, two floats per
 * voxel (sum K, sum K^2), x fastest. res_max bounds the longest axis. Returns the voxel
 * array (xmalloc'd) and fills res, lo, hi (the grid's box, a little larger than the
 * scene's bounds so that trilinear lookups at the edges see zero). */
float *rc_ambient_build(const rc_node *nodes, uint32_t n, const float bmin[3], const float bmax[3],
                        int res_max, int res[3], float lo[3], float hi[3]);

/* Screen-tile candidate lists (rc_tiles.c): tile j = ty * nx + tx (rows from the top) lists
 * entry[2 off[j] .. 2 off[j + 1]): pairs (node, float bits of a lower bound of the entry t of
 * that and every later entry of the list), in the box sort's order; exit_key[] (only when
 * built with exit_keys) holds per entry an upper bound of the exit t of that and every
 * earlier entry. list[0, nonempty) are the tiles with an entry. Buffers are kept and grown. */
typedef struct rc_view rc_view;
typedef struct rc_tiles {
    int size, nx, ny; /* tile edge in pixels; tiles across, down */
    uint32_t nonempty, entries;
    uint32_t *off;   /* nx * ny + 1 */
    uint32_t *entry; /* 2 per entry */
    uint32_t *dst;   /* where the last build wrote its entries: entry, or the caller's room */
    float *exit_key; /* 1 per entry */
    uint32_t *list;  /* the non-empty tiles, in row order */
    /* workspace: per drawn ball its tile rectangle and keys, the fill cursors */
    uint32_t *rect, *fill;
    float *kin, *kout;
    size_t off_cap, entry_cap, exit_cap, list_cap, rect_cap, fill_cap, kin_cap, kout_cap;
    /* Anisotropic kernels: NULL (spheres of radius ball[i]), or per node the iso-ellipsoid's
     * dual matrix rho^2 (G G)^-1 (6 doubles, xx xy xz yy yz zz), set by the caller before a
     * build: each rectangle is then the projected ellipsoid's bounding box (its tangent
     * planes through the eye), padded by a pixel; the keys stay the sphere's (ball). */
    const double *dual;
} rc_tiles;
/* Bins the m drawn balls order[0, m) (nodes' centres, radii ball[]) seen from eye with view
 * v into tiles of size x size pixels of a width x height image (docs/raycast.md "Screen
 * tiles"): every pixel whose ray meets a ball lies in a tile listing it. */
void rc_tiles_build(rc_tiles *t, const rc_node *nodes, const float *ball, const uint32_t *order,
                    uint32_t m, const double eye[3], const rc_view *v, int width, int height,
                    int size, int exit_keys);
/* rc_tiles_build, writing the entries (2 total uint32 each) to room(ctx, total) instead of
 * t->entry when room returns non-NULL (a persistently mapped GL buffer); t->dst says where
 * they went. */
void rc_tiles_build_into(rc_tiles *t, const rc_node *nodes, const float *ball,
                         const uint32_t *order, uint32_t m, const double eye[3], const rc_view *v,
                         int width, int height, int size, int exit_keys,
                         uint32_t *(*room)(void *ctx, size_t entries), void *ctx);
void rc_tiles_free(rc_tiles *t);

/* A GL program from the embedded shaders (rc_shader.c): vs + fs, or cs alone (NULL for the
 * stages not used); defines go right after the #version line. Needs a current context.
 * Returns the program, or 0 with "what failed (sources: ...):" and the driver's log in err. */
unsigned rc_shader_program(const char *vs, const char *fs, const char *cs, const char *defines,
                           char *err, size_t errlen);

/* The compositing pass (rc_compose.c): GL objects behind an opaque pointer so this header
 * stays free of GL types (names are GLuint values). */
typedef struct rc_compose rc_compose;
struct rc_look;
typedef struct rc_compose_frame {
    unsigned fbo;                         /* draws into its colour attachment 0 */
    unsigned tex_t, tex_normal, tex_exit; /* the cast's targets */
    int width, height;
    int shading;                       /* rc_shading */
    float eye[3], d0[3], dx[3], dy[3]; /* the cast's ray */
    const rc_scene *scene;
    const struct rc_look *look;
} rc_compose_frame;
int rc_compose_create(rc_compose **out, char *err, size_t errlen);
void rc_compose_destroy(rc_compose *c); /* NULL is a no-op */
/* Draws the picture; the look's program is compiled on first use: 0, or -EIO / -EINVAL with
 * the reason in err. */
int rc_compose_draw(rc_compose *c, const rc_compose_frame *f, char *err, size_t errlen);

/* The GL renderer behind rc_renderer (raycast.h), shared by raycast.c (lifecycle, program
 * cache, per-frame preparation, rc_render and readback), rc_targets.c (render targets) and
 * rc_passes.c (the frame's uniforms and draw passes, chunked by rc_set_poll). GL names are
 * plain unsigned/int here (GLuint/GLint) so that this header stays free of GL types. */
#define RC_MAX_PROGRAMS 24
#define RC_MAXT 128

typedef struct rc_program {
    int key;            /* packed variant, -1 unused */
    unsigned long used; /* the renderer's use clock at its last use (least recent goes) */
    unsigned prog;
    unsigned wg; /* a compute program's workgroup size in x (1 for the others) */
    int u_viewproj, u_eye, u_d0, u_dx, u_dy, u_height, u_threshold, u_inv_tscale, u_shading,
        u_attr_range, u_brute_range, u_bmin, u_bmax, u_rmin, u_amb_lo, u_amb_inv, u_amb_res,
        u_early_out, u_eye_outside, u_cand_cap, u_pix_count, u_pix_base, u_box_base, u_width;
} rc_program;

struct rc_renderer {
    rc_program progs[RC_MAX_PROGRAMS];
    unsigned vao, fbo, tex_colour, tex_t, tex_normal, tex_depth, tex_resolved, tex_ambient;
    unsigned tex_head; /* per-pixel lists: the newest candidate of each pixel */
    unsigned buf_nodes, buf_ranges, buf_indices, buf_boxes, buf_counters;
    unsigned tex_nodes; /* buffer texture over buf_nodes: the compute pass's node reads
                           (rc_solve.glsl) */
    int max_texels;     /* GL_MAX_TEXTURE_BUFFER_SIZE: tex_nodes holds 2 texels per node,
                           tex_tile one per tile entry */
    unsigned buf_cand, buf_cand_t, buf_pix; /* per-pixel lists: (node, next), t0, pixels */
    uint32_t cand_cap;                      /* candidates buf_cand holds */
    /* screen tiles (rc_tiles.c): entries, offsets, non-empty tiles, exit keys */
    unsigned buf_tile[4];
    unsigned tex_tile;  /* buffer texture over buf_tile[0]: the walk's entry reads */
    size_t tile_cap[4]; /* bytes allocated in buf_tile[] */
    uint32_t *map_tile; /* buf_tile[0] persistently mapped (the entries), or NULL */
    int tile_no_map;    /* mapping buf_tile[0] failed once: upload from then on */
    rc_tiles tiles;
    int tiles_built;         /* this frame binned its tiles (exit keys too: 2) */
    uint32_t npix;           /* pixels in buf_pix after this frame's candidate pass */
    char err[1024];          /* the last error's message (rc_renderer_error) */
    unsigned long use_clock; /* program cache: uses so far */
    unsigned q_time;
    int width, height;
    /* scene cache */
    const rc_scene *scene_ptr;
    uint64_t scene_hash;
    uint32_t scene_count;
    int lists_kind; /* 0 exact, 1 knn (with knn_k) */
    int lists_k;
    int ambient_res;
    int have_ambient;
    float amb_lo[3], amb_inv[3], amb_res[3];
    uint32_t brute_off;
    int have_brute;    /* the identity list is appended to the exact lists */
    size_t buf_cap[4]; /* bytes allocated in buf_nodes, buf_ranges, buf_indices, buf_boxes */
    /* buf_indices persistently mapped (GL 4.4 buffer storage; can_map 0 without it): the
     * exact lists are built straight into it (raycast.c, index_map_ensure) */
    int can_map;
    uint32_t *map_index;
    size_t map_cap;     /* entries */
    rc_node *gpu_nodes; /* the nodes as uploaded (ball radius in pad0), kept between frames */
    uint32_t gpu_nodes_cap;
    /* Anisotropic kernels (the scene's has_aniso): gpu_nodes then hold each support's and
     * iso-ellipsoid's bounding spheres in r and pad0 (so the lists, boxes and tiles work on
     * spheres that hold the ellipsoids), and buf_aniso (tex_aniso over it) 8 floats per node:
     * G, rho^2 and the solver's length scale (shaders/field.glsl, g0 and g1). */
    int aniso;
    unsigned buf_aniso, tex_aniso;
    size_t aniso_cap; /* bytes allocated in buf_aniso */
    float *gpu_aniso; /* 8 per node, gpu_aniso_cap nodes */
    uint32_t gpu_aniso_cap;
    float aniso_rmin;   /* the brute-force pass's scale: the largest bounding radius */
    double *tile_dual;  /* 6 per node: rc_tiles.dual (rho^2 (G G)^-1) */
    float *ball;
    uint8_t *inside;
    uint32_t inside_count;
    int have_inside;
    rc_lists exact, knn;
    uint32_t *boxes;
    uint32_t *keys;
    uint32_t *tmp;
    uint32_t *keys2; /* the radix sort's second key array */
    uint32_t boxes_cap;
    uint32_t nquad; /* per-pixel lists: boxes[0, nquad) draw as screen quads (rc_partition_quads) */
    int early_out;  /* 1 by default; rc_set_early_out */
    int pass_timing;          /* rc_set_pass_timing: glFinish after every pass */
    double mark_ms, mark_cpu; /* the last rc_part_mark: wall and process CPU ms */
    double part_ms[RC_PART_COUNT], part_cpu[RC_PART_COUNT]; /* this frame's, so far */
    double ms_lists, ms_cull; /* this frame's preparation: lists, culling (0: not rebuilt) */
    double prep_ms[RC_PREP_COUNT], prep_cpu[RC_PREP_COUNT]; /* this frame's, by piece */
    /* the picture (rc_compose.c) and the exit cast of the water preset */
    unsigned fbo_exit, tex_exit, tex_depth_exit;
    rc_compose *compose;
    rc_look look;
    int (*poll)(void *ctx);
    void *poll_ctx;
    double chunk_ms;
};

/* The passes a program serves (rc_render). */
enum { RC_PASS_BOXES = 0, RC_PASS_CAND = 1, RC_PASS_PIXELS = 2, RC_PASS_CAND_QUADS = 3 };
/* Key bits beyond rc_variant_key: the exit cast, and the compute pass walking screen tiles
 * of 8 or 16 pixels (rc_pixel.comp with RC_TILES) instead of the linked lists. */

/* Variant key: brute(1) classic(1) solver(1) ambient(2) iters(7) pass(2) reverse(1). */
static inline int rc_variant_key(int brute, int classic, int solver, int ambient, int iters,
                                 int pass)
{
    return brute | classic << 1 | solver << 2 | ambient << 3 | iters << 5 | pass << 12;
}
#define RC_KEY_REVERSE (1 << 14) /* the exit cast: last crossing out of the fluid */
#define RC_KEY_TILES8 (1 << 15)
#define RC_KEY_TILES16 (1 << 16)
/* Anisotropic kernels (RC_ANISO): set by rc_get_program itself while the renderer's scene
 * has them (rc_renderer.aniso), so every pass of such a frame gets its variant. */
#define RC_KEY_ANISO (1 << 17)

/* The frame's view: the ray D(px, py) = D0 + px Dx + py Dy with D . forward = 1 (pinhole:
 * linear), the depth scale (farthest bounds corner from the eye, never below a small floor)
 * and the view-projection matrix. */
struct rc_view {
    float d0[3], dx[3], dy[3];
    float tscale;
    float vp[16];
    int eye_outside; /* field(eye) < T with a margin, in double */
    float rmin;      /* smallest support radius (the brute-force pass's step scale; the
                        largest bounding sphere's with anisotropic kernels) */
};

/* raycast.c */
double rc_now_ms(void); /* CLOCK_MONOTONIC in ms */
double rc_cpu_ms(void); /* CLOCK_PROCESS_CPUTIME_ID in ms: every thread of the process */
/* With pass timing on (rc_set_pass_timing): rc_part_start clears the frame's parts and
 * starts the clock (after glFinish); rc_part_mark waits for the GL work queued so far and
 * adds the time since the previous mark to part p. No-ops with it off. */
void rc_part_start(rc_renderer *r);
void rc_part_mark(rc_renderer *r, rc_part p);
/* The cached program of a variant key (rc_variant_key), built on first use; NULL with the
 * reason in err when it fails to build. */
rc_program *rc_get_program(rc_renderer *r, int key, char *err, size_t errlen);

/* rc_prepare.c: a frame's CPU preparation, called by rc_render in this order. */
/* Whether the lists and tile entries may go into persistently mapped buffers (llvmpipe,
 * softpipe: buffers in the same memory; a discrete GPU uploads instead). */
int rc_can_map_buffers(void);
/* Hashes and uploads the nodes and builds the exact term lists when the scene changed. */
void rc_prepare_scene(rc_renderer *r, const rc_scene *s, const rc_opts *o);
/* The drawn nodes front to back from eye into r->boxes (culled ones left out); their count. */
uint32_t rc_order_boxes(rc_renderer *r, const rc_scene *s, const double eye[3], int cull);
/* Moves the first m boxes wholly in front of the eye plane to the front (drawn as quads);
 * their count. */
uint32_t rc_partition_quads(rc_renderer *r, const rc_scene *s, const rc_camera *cam, uint32_t m);
/* Adds the time since (*w, *c) to prep piece p and moves the mark to now. */
void rc_prep_mark(rc_renderer *r, rc_prep p, double *w, double *c);
/* Uploads data into storage buffer slot, growing it when needed. */
void rc_upload_slot(rc_renderer *r, int slot, const void *data, size_t bytes);
/* rc_tiles_build_into's room: the mapped tile-entry buffer (ctx: the renderer), or NULL. */
uint32_t *rc_tile_entry_room(void *ctx, size_t entries);

/* On (the default where rc_can_map_buffers allows it): the exact lists are built into the
 * persistently mapped index buffer; off: into their own memory, then uploaded (the path of
 * a discrete GPU). For tests that compare the two; the next frame rebuilds. */
void rc_set_list_mapping(rc_renderer *r, int on);

/* rc_targets.c: the frame's textures and FBOs (cast, exit cast), resized on demand. */
void rc_free_targets(rc_renderer *r);
/* Returns 0, or -1 when a framebuffer is incomplete (the targets are freed then). */
int rc_ensure_targets(rc_renderer *r, int w, int h);
/* Reads texture tex (w x h, px_bytes per pixel) into dst, top row first. */
void rc_read_tex(unsigned tex, unsigned fmt, unsigned type, int w, int h, size_t px_bytes,
                 void *dst);

/* rc_passes.c */
void rc_view_setup(const rc_scene *scene, const rc_camera *cam, rc_view *v);
void rc_bind_frame(rc_renderer *r, const rc_program *g, const rc_scene *s, const rc_camera *cam,
                   const rc_opts *o, const rc_view *v);
void rc_read_counters(rc_renderer *r, uint32_t cnt[8]);
void rc_begin_raster(rc_renderer *r, const rc_camera *cam, int brute);
int rc_draw_boxes(rc_renderer *r, const rc_program *g, int brute, uint32_t nbox, int height);
int rc_draw_pixel_lists(rc_renderer *r, const rc_program *cand_quads, const rc_program *cand,
                        const rc_program *pix, uint32_t nbox, uint32_t counts[8]);
/* Screen tiles: uploads r->tiles (with its exit keys when exit_keys), then the walk. */
void rc_upload_tiles(rc_renderer *r, int exit_keys);
int rc_draw_tiles(rc_renderer *r, const rc_program *pix, uint32_t counts[8]);
/* lists: an rc_path; the exit cast walks the same structure as the frame's cast. */
int rc_draw_exit(rc_renderer *r, const rc_scene *scene, const rc_camera *cam, const rc_opts *o,
                 const rc_view *v, uint32_t nbox, int lists);
void rc_end_raster(int prev_fbo, const int prev_vp[4]);

#endif
