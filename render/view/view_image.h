/* image.h: the image files blobcast writes and tests read: PNG via libpng, PFM by hand.
 *
 * Buffers in memory are top row first (camera.h); PFM files are bottom row first as the
 * format demands, little-endian float32 (the scale written is -1). Functions return 0 or a
 * negative errno-style code (-EINVAL for a malformed file or bad arguments, -EIO for a libpng
 * failure, -errno from the OS). Returned buffers are malloc'd and owned by the caller (free).
 * A written file appears at its path only when complete (it is written as PATH.PID.tmp and
 * renamed), so a process that dies mid-write leaves at most that temporary, never a torn file.
 */
#ifndef BLOBCAST_IMAGE_H
#define BLOBCAST_IMAGE_H

#include <stdint.h>

/* 8-bit PNG; rgba: 4 bytes per pixel, gray: 1 byte per pixel. */
int view_img_write_png_rgba(const char *path, const uint8_t *rgba, int width, int height);
int view_img_write_png_gray(const char *path, const uint8_t *gray, int width, int height);
/* The same pixels, written about 4x faster for a file ~1 % larger (libpng's fast mode): the
 * viewer's per-frame PNGs, where the write is on the frame's critical path. */
int view_img_write_png_rgba_fast(const char *path, const uint8_t *rgba, int width, int height);
/* Reads any PNG libpng reads and converts it to 8-bit gray (alpha dropped). */
int view_img_read_png_gray(const char *path, uint8_t **gray, int *width, int *height);
/* Reads any PNG as 8-bit RGBA. */
int view_img_read_png_rgba(const char *path, uint8_t **rgba, int *width, int *height);

/* PFM: channels 1 ('Pf') or 3 ('PF'), channels floats per pixel, top row first in memory. */
int view_img_write_pfm(const char *path, const float *data, int width, int height, int channels);
/* Reads 'Pf' or 'PF', either byte order, into top-row-first floats. */
int view_img_read_pfm(const char *path, float **data, int *width, int *height, int *channels);

/* Helpers for viewing buffers: depth t (0 = no hit) mapped to gray 255 (near) .. 32 (far)
 * over [tmin, tmax] of the hit pixels, 0 where no hit; normals n mapped to (n+1)/2 RGB. */
void view_img_depth_to_gray(const float *depth, int width, int height, uint8_t *gray);
void view_img_normal_to_rgba(const float *normal, const uint8_t *mask, int width, int height,
                             uint8_t *rgba);

#endif
