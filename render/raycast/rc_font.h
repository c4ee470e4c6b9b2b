/* font.h: a tiny 5x7 bitmap font for labels drawn into images (legends), no dependencies.
 *
 * Covers digits, lowercase a-z, the uppercase letters units need (P, K, M, G, T), space and
 * . , - + / ^ [ ] ( ) : % = * and '_'. Other characters draw as an empty box so a missing
 * glyph is visible rather than silently dropped.
 */
#ifndef BLOBCAST_FONT_H
#define BLOBCAST_FONT_H

#include <stdint.h>

#define RC_FONT_W 5
#define RC_FONT_H 7
#define RC_FONT_ADVANCE 6 /* pixels from one character to the next at scale 1 */

/* The glyph rows of c: 7 rows, bit 4 the leftmost pixel. Returns 0 when c has no glyph
 * (rows then hold the empty box). */
int rc_font_glyph(char c, uint8_t rows[RC_FONT_H]);
/* Width in pixels of text at scale s (s >= 1). */
int rc_font_width(const char *text, int s);
/* Draws text into an RGBA8 image (w x h, top row first) with its top-left corner at (x, y),
 * each font pixel an s x s block of rgba; clipped to the image. */
void rc_font_draw(uint8_t *img, int w, int h, int x, int y, const char *text, int s,
                  const uint8_t rgba[4]);

#endif
