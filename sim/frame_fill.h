/* frame_fill.h: a world's state as a blobcast frame (frame.h).
 *
 * The renderer's surface: nodes at the particle centres, one support radius R and the iso
 * threshold T for all of them (the field and the lone-node iso-radius rho = R sqrt(1 -
 * sqrt(T)) are in DESIGN.md section 2):
 *   R = 2 s   (s = the initial particle spacing): a neighbour at distance s contributes
 *             K = (1 - 1/4)^2 = 0.56, so neighbours blend; R equals the SPH support h at
 *             the default smoothing h = 2 s;
 *   T = 0.8   gives rho = 2 s sqrt(1 - sqrt(0.8)) = 0.650 s: a lone droplet shows as a
 *             ball of about its own volume-equivalent radius (0.62 s for volume s^3), and
 *             the midpoint between two neighbours (K = 0.88 > T) lies inside.
 * bounds = the tank; attr = speed |v| (FRAME_ATTR_SPEED).
 */
#ifndef BLOBCAST_SIM_FRAME_FILL_H
#define BLOBCAST_SIM_FRAME_FILL_H

#include "sph.h"

#include <frame.h>

#define SPH_FRAME_RADIUS_FACTOR 2.0f
#define SPH_FRAME_THRESHOLD 0.8f

/* R and T for a world whose particles started at spacing s. */
void sph_frame_params(float spacing, float *radius, float *threshold);
/* Fills f (grown as needed) from w with sequence number seq and validates it. Returns 0 or
 * the FRAME_E_* code of frame_validate (then *bad_node, if not NULL, is the first bad node):
 * a frame that fails is never to be published. */
int sph_frame_fill(frame *f, const sph_world *w, uint64_t seq, uint32_t *bad_node);

#endif
