/* colormap.h: colour maps for per-node attributes, and the legend image that explains them.
 *
 * RC_CMAP_VIRIDIS is perceptually ordered (dark blue-violet through teal and green to
 * yellow, lightness rising monotonically, readable in grey and by most colour-blind
 * viewers); it is sampled from published viridis values (van der Walt and Smith, matplotlib,
 * 2015). RC_CMAP_DIVERGING runs blue - light grey - red around the middle of the range, for
 * quantities with a meaningful centre (pressure around 0). One table serves the GL shading
 * (uploaded as a texture) and the legend, so the two always agree.
 */
#ifndef BLOBCAST_COLORMAP_H
#define BLOBCAST_COLORMAP_H

#include <stdint.h>

typedef enum rc_cmap {
    RC_CMAP_VIRIDIS = 0,
    RC_CMAP_DIVERGING = 1,
} rc_cmap;

#define RC_CMAP_COUNT 2
#define RC_CMAP_TEXELS 256

const char *rc_cmap_name(rc_cmap m);
/* The map named name ("viridis", "diverging"), or -1. */
int rc_cmap_parse(const char *name);
/* Colour of z in [0, 1] (clamped), 8-bit sRGB. */
void rc_cmap_eval(rc_cmap m, double z, uint8_t rgb[3]);
/* RC_CMAP_TEXELS RGBA texels from z = 0 to 1, for a 1-D lookup texture. */
void rc_cmap_table(rc_cmap m, uint8_t rgba[RC_CMAP_TEXELS * 4]);

/* A legend: a caption (e.g. "speed [m/s]"), the colour bar from lo to hi and three tick
 * labels, on a dark translucent panel. Returns an RGBA8 image (top row first, xmalloc'd:
 * the caller frees) of *w x *h pixels; scale >= 1 enlarges the font and bar. */
uint8_t *rc_legend_build(rc_cmap m, double lo, double hi, const char *caption, int scale, int *w,
                         int *h);

#endif
