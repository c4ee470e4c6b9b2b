/* image.c: PNG (libpng's simplified API) and PFM (by hand) for image.h.
 *
 * Every file is written under a temporary name and renamed onto its own when complete
 * (out_open / out_close below): a file at the asked-for path is always whole.
 *
 * PFM: "PF\n" or "Pf\n", "W H\n", a scale whose sign gives the byte order (negative: little
 * endian), then W*H*channels float32 rows bottom to top. The reader checks every header
 * field and that the data is all there before it allocates; it accepts either byte order.
 */
#include "view_image.h"

#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define IMG_MAX_SIDE 65536

static int img_dims_ok(int w, int h)
{
    return w > 0 && h > 0 && w <= IMG_MAX_SIDE && h <= IMG_MAX_SIDE;
}

/* A file is written whole or not at all. The bytes go to a temporary name beside the path
 * (PATH.PID.tmp, the same directory so the same file system) and are renamed onto the path
 * once complete and closed: rename replaces the name in one step, so a reader, or a process
 * killed mid-write (SIGKILL, a crash), finds at the path either nothing, the old file or the
 * new one whole, never a truncated file. A kill leaves at most the temporary behind. A path
 * that exists and is not a regular file (a FIFO, /dev/stdout) is written in place. What this
 * does not cover is the machine losing power before the kernel has written the page cache
 * out (no fsync: it would cost every frame a disk flush). */
typedef struct img_out {
    FILE *fp;
    char *tmp; /* NULL: written in place */
    const char *path;
} img_out;

static int out_open(img_out *o, const char *path)
{
    struct stat sb;
    o->path = path;
    o->tmp = NULL;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        o->fp = fopen(path, "wb");
    } else {
        size_t n = strlen(path) + 32;
        o->tmp = xmalloc(n);
        snprintf(o->tmp, n, "%s.%ld.tmp", path, (long)getpid());
        o->fp = fopen(o->tmp, "wb");
    }
    if (o->fp)
        return 0;
    int rc = errno ? -errno : -EIO;
    free(o->tmp);
    o->tmp = NULL;
    return rc;
}

/* Closes the file; rc 0 (everything written) renames it onto the path, else it is removed.
 * Returns rc, or the close's or the rename's failure. */
static int out_close(img_out *o, int rc)
{
    if (fclose(o->fp) != 0 && !rc)
        rc = -EIO;
    if (o->tmp) {
        if (!rc && rename(o->tmp, o->path) != 0)
            rc = errno ? -errno : -EIO;
        if (rc)
            unlink(o->tmp);
        free(o->tmp);
        o->tmp = NULL;
    }
    return rc;
}

/* flags: 0, or PNG_IMAGE_FLAG_FAST (libpng's faster filter and compression choice: the same
 * pixels, a file a little larger). */
static int png_write(const char *path, const uint8_t *px, int w, int h, png_uint_32 format,
                     png_uint_32 flags)
{
    if (!path || !px || !img_dims_ok(w, h))
        return -EINVAL;
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)w;
    img.height = (png_uint_32)h;
    img.format = format;
    img.flags = flags;
    img_out o;
    int rc = out_open(&o, path);
    if (rc)
        return rc;
    int ok = png_image_write_to_stdio(&img, o.fp, 0, px, 0, NULL);
    png_image_free(&img);
    return out_close(&o, ok ? 0 : -EIO);
}

int view_img_write_png_rgba(const char *path, const uint8_t *rgba, int width, int height)
{
    return png_write(path, rgba, width, height, PNG_FORMAT_RGBA, 0);
}

int view_img_write_png_rgba_fast(const char *path, const uint8_t *rgba, int width, int height)
{
    return png_write(path, rgba, width, height, PNG_FORMAT_RGBA, PNG_IMAGE_FLAG_FAST);
}

int view_img_write_png_gray(const char *path, const uint8_t *gray, int width, int height)
{
    return png_write(path, gray, width, height, PNG_FORMAT_GRAY, 0);
}

static int png_read(const char *path, uint8_t **out, int *w, int *h, png_uint_32 format)
{
    if (!path || !out || !w || !h)
        return -EINVAL;
    *out = NULL;
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return errno ? -errno : -EIO;
    int rc = 0;
    if (!png_image_begin_read_from_stdio(&img, fp)) {
        rc = -EINVAL;
    } else if (!img_dims_ok((int)img.width, (int)img.height)) {
        png_image_free(&img);
        rc = -EINVAL;
    } else {
        img.format = format;
        uint8_t *buf = xmalloc(PNG_IMAGE_SIZE(img));
        if (!png_image_finish_read(&img, NULL, buf, 0, NULL)) {
            free(buf);
            rc = -EINVAL;
        } else {
            *out = buf;
            *w = (int)img.width;
            *h = (int)img.height;
        }
    }
    fclose(fp);
    return rc;
}

int view_img_read_png_gray(const char *path, uint8_t **gray, int *width, int *height)
{
    return png_read(path, gray, width, height, PNG_FORMAT_GRAY);
}

int view_img_read_png_rgba(const char *path, uint8_t **rgba, int *width, int *height)
{
    return png_read(path, rgba, width, height, PNG_FORMAT_RGBA);
}

static void put_le32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    p[0] = (uint8_t)u;
    p[1] = (uint8_t)(u >> 8);
    p[2] = (uint8_t)(u >> 16);
    p[3] = (uint8_t)(u >> 24);
}

static float get_f32(const uint8_t *p, int little)
{
    uint32_t u =
        little ? (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24
               : (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24;
    float v;
    memcpy(&v, &u, 4);
    return v;
}

int view_img_write_pfm(const char *path, const float *data, int width, int height, int channels)
{
    if (!path || !data || !img_dims_ok(width, height) || (channels != 1 && channels != 3))
        return -EINVAL;
    img_out o;
    int rc = out_open(&o, path);
    if (rc)
        return rc;
    FILE *fp = o.fp;
    if (fprintf(fp, "%s\n%d %d\n-1.0\n", channels == 3 ? "PF" : "Pf", width, height) < 0)
        rc = -EIO;
    size_t rowlen = (size_t)width * (size_t)channels;
    uint8_t *row = xmalloc_array(rowlen, 4);
    for (int y = height - 1; y >= 0 && !rc; y--) {
        const float *src = data + (size_t)y * rowlen;
        for (size_t i = 0; i < rowlen; i++)
            put_le32(row + 4 * i, src[i]);
        if (fwrite(row, 4, rowlen, fp) != rowlen)
            rc = -EIO;
    }
    free(row);
    return out_close(&o, rc);
}

/* Reads one whitespace-delimited header token (no comments in PFM). */
static int pfm_token(FILE *fp, char *buf, size_t cap)
{
    int c;
    do
        c = fgetc(fp);
    while (c == ' ' || c == '\t' || c == '\n' || c == '\r');
    size_t n = 0;
    while (c != EOF && c != ' ' && c != '\t' && c != '\n' && c != '\r') {
        if (n + 1 >= cap)
            return -1;
        buf[n++] = (char)c;
        c = fgetc(fp);
    }
    buf[n] = '\0';
    /* The single whitespace after the scale ends the header; c consumed it. */
    return n ? 0 : -1;
}

int view_img_read_pfm(const char *path, float **data, int *width, int *height, int *channels)
{
    if (!path || !data || !width || !height || !channels)
        return -EINVAL;
    *data = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return errno ? -errno : -EIO;
    char tok[64];
    int rc = -EINVAL, ch = 0;
    long w = 0, h = 0;
    double scale = 0.0;
    char *e;
    if (pfm_token(fp, tok, sizeof tok) != 0)
        goto out;
    if (strcmp(tok, "PF") == 0)
        ch = 3;
    else if (strcmp(tok, "Pf") == 0)
        ch = 1;
    else
        goto out;
    if (pfm_token(fp, tok, sizeof tok) != 0 || (w = strtol(tok, &e, 10), *e != '\0'))
        goto out;
    if (pfm_token(fp, tok, sizeof tok) != 0 || (h = strtol(tok, &e, 10), *e != '\0'))
        goto out;
    if (pfm_token(fp, tok, sizeof tok) != 0 || (scale = strtod(tok, &e), *e != '\0'))
        goto out;
    if (!img_dims_ok((int)(w > IMG_MAX_SIDE ? 0 : w), (int)(h > IMG_MAX_SIDE ? 0 : h)) ||
        scale == 0.0 || !isfinite(scale))
        goto out;
    long pos = ftell(fp);
    if (pos < 0 || fseek(fp, 0, SEEK_END) != 0)
        goto out;
    long end = ftell(fp);
    size_t rowlen = (size_t)w * (size_t)ch;
    if (end < pos || (size_t)(end - pos) != rowlen * (size_t)h * 4 || fseek(fp, pos, SEEK_SET))
        goto out;
    float *img = xmalloc_array(rowlen * (size_t)h, sizeof *img);
    uint8_t *row = xmalloc_array(rowlen, 4);
    int little = scale < 0.0;
    rc = 0;
    for (long y = h - 1; y >= 0; y--) {
        if (fread(row, 4, rowlen, fp) != rowlen) {
            rc = -EIO;
            break;
        }
        float *dst = img + (size_t)y * rowlen;
        for (size_t i = 0; i < rowlen; i++)
            dst[i] = get_f32(row + 4 * i, little);
    }
    free(row);
    if (rc) {
        free(img);
        goto out;
    }
    *data = img;
    *width = (int)w;
    *height = (int)h;
    *channels = ch;
out:
    fclose(fp);
    return rc;
}

void view_img_depth_to_gray(const float *depth, int width, int height, uint8_t *gray)
{
    size_t n = (size_t)width * (size_t)height;
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; i++)
        if (depth[i] > 0.0f && isfinite(depth[i])) {
            lo = depth[i] < lo ? depth[i] : lo;
            hi = depth[i] > hi ? depth[i] : hi;
        }
    float span = hi > lo ? hi - lo : 1.0f;
    for (size_t i = 0; i < n; i++) {
        if (!(depth[i] > 0.0f) || !isfinite(depth[i])) {
            gray[i] = 0;
            continue;
        }
        float a = (depth[i] - lo) / span;
        gray[i] = (uint8_t)lrintf(255.0f - a * 223.0f);
    }
}

void view_img_normal_to_rgba(const float *normal, const uint8_t *mask, int width, int height,
                             uint8_t *rgba)
{
    size_t n = (size_t)width * (size_t)height;
    for (size_t i = 0; i < n; i++) {
        uint8_t *p = rgba + 4 * i;
        if (mask && !mask[i]) {
            p[0] = p[1] = p[2] = 0;
            p[3] = 255;
            continue;
        }
        for (int k = 0; k < 3; k++) {
            float v = normal[3 * i + k];
            v = isfinite(v) ? 0.5f * (v + 1.0f) : 0.0f;
            v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
            p[k] = (uint8_t)lrintf(v * 255.0f);
        }
        p[3] = 255;
    }
}
