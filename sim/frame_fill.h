/* frame_fill.h: a world's state as a blobcast frame (frame.h).
 *
 * The renderer's surface: nodes at the particle centres, one support radius R and the iso
 * threshold T for all of them (the field and the lone-node iso-radius rho = R sqrt(1 -
 * sqrt(T)) are in docs/design.md section 4):
 *   R = 2 s   (s = the initial particle spacing): a neighbour at distance s contributes
 *             K = (1 - 1/4)^2 = 0.56, so neighbours blend; R equals the SPH support h at
 *             the default smoothing h = 2 s;
 *   T = 0.4   for the bounded field S^ = sum K^2 / sum K the viewers draw by default. S^ is
 *             a K-weighted mean of the K_i, so inside a lattice of spacing s it is only
 *             0.467..0.493 (measured at every point of a cell; the classic sum is 7.6..7.9
 *             there): T must sit below that or the fluid's interior reads as outside (an
 *             earlier T = 0.8, chosen from a lone node's radius, drew nothing at all). At
 *             T = 0.4 the free surface of a lattice lies 0.80..0.91 s above its top layer,
 *             the interior keeps a margin of 0.067 against compression noise, and a lone
 *             droplet shows with rho = 2 s sqrt(1 - sqrt(0.4)) = 1.21 s.
 * bounds = the tank; arrays = the fields asked for (sph_fields_parse): velocity (3, m/s),
 * density (kg/m^3), pressure (Pa) and aniso (6, 1/m: the anisotropic kernels of
 * common/aniso/aniso.h, computed here from the fluid's positions at publish time), all four
 * by default. With aniso the node centres are the kernels' (smoothed by the parameters'
 * lambda; the default 0 keeps the particle centres).
 */
#ifndef BLOBCAST_SIM_FRAME_FILL_H
#define BLOBCAST_SIM_FRAME_FILL_H

#include "sph.h"

#include <aniso.h>
#include <frame.h>
#include <stddef.h>

#define SPH_FRAME_RADIUS_FACTOR 2.0f
#define SPH_FRAME_THRESHOLD 0.4f

/* The per-node arrays a frame may carry (a bit set). */
enum sph_field {
    SPH_FIELD_VELOCITY = 1u << 0,
    SPH_FIELD_DENSITY = 1u << 1,
    SPH_FIELD_PRESSURE = 1u << 2,
    SPH_FIELD_ANISO = 1u << 3,
    SPH_FIELDS_DEFAULT =
        SPH_FIELD_VELOCITY | SPH_FIELD_DENSITY | SPH_FIELD_PRESSURE | SPH_FIELD_ANISO,
};
/* The most arrays and floats per node a simulator frame carries (the ring's slots are sized
 * for them): the fields above and room for the kernel's matrix (6). */
#define SPH_FRAME_MAX_ARRAYS 6
#define SPH_FRAME_MAX_FLOATS 16

/* Parses a comma-separated list of field names ("velocity,density,pressure,aniso"; "none" for
 * none, "all" for all) into *fields. Returns 0, or -EINVAL with the offending name in bad
 * (badlen bytes). */
int sph_fields_parse(const char *list, uint32_t *fields, char *bad, size_t badlen);

/* R and T for a world whose particles started at spacing s. */
void sph_frame_params(float spacing, float *radius, float *threshold);
/* Fills f (grown as needed) from w with sequence number seq and the arrays of fields
 * (SPH_FIELD_* bits) and validates it. Returns 0 or
 * the FRAME_E_* code of frame_validate (then *bad_node, if not NULL, is the first bad node):
 * a frame that fails is never to be published. */
int sph_frame_fill(frame *f, const sph_world *w, uint64_t seq, uint32_t fields, uint32_t *bad_node);
/* The same with the anisotropy's parameters (NULL: aniso_params_default with the world's
 * thread count) and what the computation did (stats, when not NULL and fields has aniso). */
int sph_frame_fill_aniso(frame *f, const sph_world *w, uint64_t seq, uint32_t fields,
                         const aniso_params *ap, aniso_stats *stats, uint32_t *bad_node);

#endif
