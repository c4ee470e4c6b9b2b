/* nodeset.h: what the renderers draw: nodes with centre, support radius, strength and an
 * attribute, one iso threshold, one field kind. Built from a frame (frame.h) or a node file.
 *
 * Each node carries a compact polynomial kernel K_i (POV-Ray's blob component); the classic
 * field sums them, the bounded field (the poster's) is their K-weighted mean. The surface is
 * {field = T}; inside is field > T. The formulas, and a lone node's iso-radius rho_i, are
 * defined once in field_spec.h.
 */
#ifndef BLOBCAST_NODESET_H
#define BLOBCAST_NODESET_H

#include "frame.h"

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

typedef enum core_field {
    CORE_FIELD_BOUNDED = 0, /* S^ = sum K^2 / sum K */
    CORE_FIELD_CLASSIC = 1, /* S = sum K */
} core_field;

/* One node as the GPU sees it: two vec4s, (x, y, z, R) and (s, attr, 0, 0). 32 bytes: the
 * GLSL twin is rc_node_gpu in shaders/field.glsl (pr, sa); the ray caster writes the ball
 * radius into pad0 (sa.z) of its uploaded copy. */
typedef struct core_node {
    float x, y, z, r;
    float s, attr, pad0, pad1;
} core_node;
_Static_assert(sizeof(core_node) == 32 && offsetof(core_node, s) == 16,
               "core_node must match rc_node_gpu in shaders/field.glsl (two vec4s, std430)");

typedef struct core_nodeset {
    core_node *nodes; /* owned */
    uint32_t count;
    uint32_t capacity;
    float threshold; /* T */
    core_field field;
    float attr_min, attr_max; /* range of attr over the nodes, for colouring */
    /* extent of the support balls (with has_aniso: of each kernel's bounding sphere, as
     * core_nodeset_update_bounds last found it) */
    float bounds_min[3], bounds_max[3];
    /* The domain the nodes live in (a frame's header bounds: the simulator's tank), for
     * framing a camera that should not lose the fluid as it moves. Equal to the bounds for
     * scenes built node by node, or when a frame's header bounds are empty. */
    float domain_min[3], domain_max[3];
    /* What a default camera frames, the same whichever kernels are drawn: the nodes' centres
     * grown by each node's radius r (the sphere's support, not a kernel's reach), joined with
     * the domain when the frame or file gave one. Kept by core_nodeset_update_bounds from
     * the centres it finds; a caller that moves the centres for drawing (the viewer's centre
     * smoothing of computed kernels) keeps the set's value from before (view_source.c). */
    float home_min[3], home_max[3];
    /* What attr holds: the quantity colour_by asked for (a frame_quantity name; empty: the
     * frame's first, frame_quantity_list), as the last core_nodeset_from_frame found it, with
     * its unit; empty when the nodes carry no quantity. */
    char colour_by[FRAME_NAME_MAX];
    char attr_name[FRAME_NAME_MAX], attr_unit[FRAME_UNIT_MAX];
    /* The quantities the nodes could be coloured by (frame_quantity_list of the last frame
     * core_nodeset_colour saw), for a key that cycles through them. */
    char quantities[FRAME_MAX_ARRAYS + 1][FRAME_NAME_MAX];
    int quantity_count;
    /* The components of each quantity's array ("speed": velocity's), so that a message can
     * say which NAME[k] there are. */
    uint8_t quantity_components[FRAME_MAX_ARRAYS + 1];
    /* The anisotropic kernels: 6 floats per node (frame.h's FRAME_ARRAY_ANISO: symmetric G,
     * xx xy xz yy yz zz, support |G (x - c)| < 1), owned, capacity entries; has_aniso says
     * whether they hold the current nodes' (else every kernel is the sphere of radius r). */
    float *aniso;
    int has_aniso;
    /* Each kernel's reach (fs_aniso_reach of its matrix: the radius of the centred sphere
     * holding its support), as core_nodeset_update_bounds last found it for the bounds: owned,
     * reach_cap entries, the first reach_count filled (0 without kernels). Read through
     * core_nodeset_reach, so that a frame's nodes are reached once, not by every stage. */
    double *reach;
    uint32_t reach_count, reach_cap;
    /* The clip box (has_clip 1): the surface every renderer draws is the field's {> T} inside
     * [clip_min, clip_max] only, the tank's inside, so that no kernel shows beyond a wall
     * (docs/raycast-aniso.md, "The tank's walls"). 0 (the default): no clip. Set by the
     * caller (the viewer, from a frame's domain); frames and node files never set it. */
    int has_clip;
    float clip_min[3], clip_max[3];
} core_nodeset;

core_nodeset *core_nodeset_create(void);
void core_nodeset_destroy(core_nodeset *s); /* NULL is a no-op */
/* 1 when a node may enter a scene: finite, |x|, |y|, |z|, R, s <= NF_VALUE_MAX (nodefile.h),
 * R >= NF_RADIUS_MIN, s > 0. */
int core_node_valid(float x, float y, float z, float r, float strength, float attr);
/* Replaces the contents with a validated frame's nodes (strength from the frame header),
 * attr from the quantity colour_by names (or the frame's first; 0 when it has none) and
 * the kernels from its "aniso" array when it has one. Returns 0, or -EINVAL (scene
 * unchanged) when a node fails core_node_valid or T <= 0. */
int core_nodeset_from_frame(core_nodeset *s, const frame *f);
/* Sets every node's attr from f's quantity colour_by names (else f's first; 0 when f has
 * none), with attr_name, attr_unit, quantities and the attr range. f must hold the scene's
 * nodes (f->hdr.node_count == s->count; only its arrays are read). Returns 0, or -EINVAL
 * (scene unchanged) when the counts differ. */
int core_nodeset_colour(core_nodeset *s, const frame *f);
/* For a person: the quantities as "speed (|velocity|, or velocity[0..2]), density, ..."
 * ("none" without any). */
void core_nodeset_quantities_describe(const core_nodeset *s, char *buf, size_t cap);
/* The components of the array a quantity name stands for ("speed" and "velocity": the
 * velocity's), or 0 when the nodes have no such quantity. */
int core_nodeset_quantity_components(const core_nodeset *s, const char *name);
/* Appends one node (grows as needed) and keeps bounds and attr range up to date. Returns 0,
 * or -EINVAL (nothing added) when the node fails core_node_valid. */
int core_nodeset_add(core_nodeset *s, float x, float y, float z, float r, float strength,
                     float attr);
void core_nodeset_clear(core_nodeset *s);
/* Gives the current nodes the kernel matrices g (6 floats per node, s->count nodes, checked
 * by the caller: frame_aniso_check), or makes the set isotropic when g is NULL; bounds and
 * domain follow the kernels' reach. */
void core_nodeset_set_aniso(core_nodeset *s, const float *g);
/* Sets the domain to [lo, hi] (a frame's or file's tank) and joins it to the home box. */
void core_nodeset_set_domain(core_nodeset *s, const float lo[3], const float hi[3]);
/* Clips the surface to the box [lo, hi] (has_clip 1), or drops the clip when lo is NULL.
 * The box must be finite with lo <= hi (the caller's check: a frame's validated bounds). */
void core_nodeset_set_clip(core_nodeset *s, const float lo[3], const float hi[3]);
/* 1 when s clips and x lies outside its clip box (there the drawn surface is empty). */
int core_nodeset_clip_outside(const core_nodeset *s, const double x[3]);
/* The stretch [*lo, *hi] of the unit ray o + t d, t >= 0, inside s's clip box (slab test, in
 * double), and in face the outward normal of the face it enters through; [0, inf] and a zero
 * face without a clip. Returns 0 when the ray misses the box. A ray parallel to a face
 * (d[k] == 0) is in that slab for every t when lo <= o[k] <= hi (the closed slab) and for
 * none otherwise: the shaders' rule too (shaders/rc_slab.glsl). */
int core_nodeset_clip_range(const core_nodeset *s, const double o[3], const double d[3], double *lo,
                            double *hi, double face[3]);
/* Recomputes bounds and attribute range from the nodes (and, with kernels, each one's reach). */
void core_nodeset_update_bounds(core_nodeset *s);
/* Node i's reach (s has kernels, i < count): the value core_nodeset_update_bounds kept when it
 * still holds for the node's current matrix (G G - I / reach^2 factorises as positive
 * definite: a few products, no eigenvalue), else fs_aniso_reach afresh. Never smaller than
 * 1 / sigma_min(G), whatever was written to s->aniso since. */
double core_nodeset_reach(const core_nodeset *s, uint32_t i);

/* Loads a node file (any format of common/files/nodefile.h; nodeset_file.h has the options): a
 * missing radius takes the caller's, else the file header's, else 2x the median spacing;
 * strength 1 unless the header says otherwise. threshold/radius < 0 mean "not given by the
 * caller". Returns 0, or -EINVAL with a message "FILE:LINE: what" in err. */
int core_nodeset_load_nodes(core_nodeset *s, const char *path, float threshold, float radius,
                            char *err, size_t errlen);

/* Iso radius of a lone node: R sqrt(1 - sqrt(T/s)); 0 when T >= s. */
double core_iso_radius(double R, double s, double T);
/* Radius of the ball a node's box must cover for this field: rho for bounded, R for classic;
 * with has_aniso (n one of s's nodes) the sphere around the node's iso-ellipsoid (bounded) or
 * support (classic), from fs_aniso_reach. */
double core_node_ball_radius(const core_nodeset *s, const core_node *n);

/* The linear upper bound core_nodeset_list_entries tries first (list_budget.c): for each
 * node, the nodes in the grid cells that the box of half side (its ball + the largest R)
 * touches. Never below the lists' entries; within a few times of them on fluid frames,
 * whatever the largest ball (one stretched kernel widens only its own box). */
double core_nodeset_list_bound(const core_nodeset *s);

/* Entries the ray caster's exact term lists of s would hold (i itself and every j whose
 * support reaches i's ball, summed over i; 4 bytes each in its index buffer), found before
 * they are built (list_budget.c): an upper bound, or the count when the bound passes limit.
 * Returns 0 when they fit limit, 1 when they do not (*entries > limit then, found once the
 * count passed it, at a cost of about limit distance tests), -ECANCELED when *stop became
 * non-zero meanwhile. Linear in n when the bound fits. */
int core_nodeset_list_entries(const core_nodeset *s, uint64_t limit,
                              const volatile sig_atomic_t *stop, uint64_t *entries);

#endif
