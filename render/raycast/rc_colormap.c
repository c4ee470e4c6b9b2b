/* colormap.c: the attribute colour maps and the legend image (colormap.h).
 *
 * Maps are piecewise linear between a few control colours in sRGB; nine points are enough
 * for viridis to stay within a couple of 8-bit steps of the full table. */
#include "rc_colormap.h"

#include "rc_font.h"
#include "xalloc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct cmap_def {
    const char *name;
    int n;
    uint8_t rgb[9][3];
} cmap_def;

static const cmap_def maps[RC_CMAP_COUNT] = {
    {"viridis",
     9,
     {{68, 1, 84},
      {72, 36, 117},
      {59, 82, 139},
      {44, 114, 142},
      {33, 145, 140},
      {40, 174, 128},
      {94, 201, 98},
      {173, 220, 48},
      {253, 231, 37}}},
    {"diverging",
     5,
     {{59, 76, 192}, {132, 160, 240}, {221, 221, 221}, {240, 150, 120}, {180, 4, 38}}},
};

const char *rc_cmap_name(rc_cmap m)
{
    return (unsigned)m < RC_CMAP_COUNT ? maps[m].name : "?";
}

int rc_cmap_parse(const char *name)
{
    for (int m = 0; m < RC_CMAP_COUNT; m++)
        if (name && !strcmp(name, maps[m].name))
            return m;
    return -1;
}

void rc_cmap_eval(rc_cmap m, double z, uint8_t rgb[3])
{
    const cmap_def *d = &maps[(unsigned)m < RC_CMAP_COUNT ? m : 0];
    if (!(z > 0.0))
        z = 0.0;
    if (z > 1.0)
        z = 1.0;
    double x = z * (d->n - 1);
    int i = (int)floor(x);
    if (i >= d->n - 1)
        i = d->n - 2;
    double f = x - i;
    for (int k = 0; k < 3; k++)
        rgb[k] = (uint8_t)lround(d->rgb[i][k] + f * (d->rgb[i + 1][k] - d->rgb[i][k]));
}

void rc_cmap_table(rc_cmap m, uint8_t rgba[RC_CMAP_TEXELS * 4])
{
    for (int i = 0; i < RC_CMAP_TEXELS; i++) {
        rc_cmap_eval(m, i / (double)(RC_CMAP_TEXELS - 1), rgba + 4 * i);
        rgba[4 * i + 3] = 255;
    }
}

static void fill(uint8_t *img, int w, int x0, int y0, int x1, int y1, const uint8_t c[4])
{
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            memcpy(img + ((size_t)y * w + x) * 4, c, 4);
}

uint8_t *rc_legend_build(rc_cmap m, double lo, double hi, const char *caption, int scale, int *w,
                         int *h)
{
    int s = scale < 1 ? 1 : scale;
    char tick[3][32];
    double v[3] = {lo, 0.5 * (lo + hi), hi};
    for (int i = 0; i < 3; i++)
        snprintf(tick[i], sizeof tick[i], "%.3g", v[i]);
    int pad = 6 * s, bar_w = 160 * s, bar_h = 10 * s, th = RC_FONT_H * s;
    int cw = rc_font_width(caption, s);
    int half0 = rc_font_width(tick[0], s) / 2, half2 = rc_font_width(tick[2], s) / 2;
    int left = pad + half0, width = left + bar_w + half2 + pad;
    if (width < cw + 2 * pad)
        width = cw + 2 * pad;
    int height = pad + th + 4 * s + bar_h + 3 * s + th + pad;
    uint8_t *img = xcalloc((size_t)width * height, 4);
    const uint8_t panel[4] = {16, 18, 24, 200}, white[4] = {240, 240, 240, 255};
    fill(img, width, 0, 0, width, height, panel);
    rc_font_draw(img, width, height, pad, pad, caption, s, white);
    int by = pad + th + 4 * s;
    for (int x = 0; x < bar_w; x++) {
        uint8_t c[4] = {0, 0, 0, 255};
        rc_cmap_eval(m, x / (double)(bar_w - 1), c);
        fill(img, width, left + x, by, left + x + 1, by + bar_h, c);
    }
    int ty = by + bar_h + 3 * s;
    for (int i = 0; i < 3; i++) {
        int cx = left + (int)lround(i * 0.5 * (bar_w - 1));
        fill(img, width, cx - (s > 1 ? 1 : 0), by + bar_h, cx + 1, by + bar_h + 2 * s, white);
        int tw = rc_font_width(tick[i], s);
        int tx = cx - tw / 2;
        if (tx + tw > width - 1)
            tx = width - 1 - tw;
        rc_font_draw(img, width, height, tx < 0 ? 0 : tx, ty, tick[i], s, white);
    }
    *w = width;
    *h = height;
    return img;
}
