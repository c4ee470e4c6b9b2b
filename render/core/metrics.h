/* metrics.h: how far a candidate image (GL ray caster, marching cubes, ...) is from the CPU
 * reference (render/core/cpuref.h; docs/design.md section 5), on the same scene and camera.
 * The one implementation of these numbers: tests, benchmarks and the docs' tables all come
 * from core_metrics_compare.
 *
 * Definitions (a pixel is "hit" in the candidate where its mask is nonzero):
 *  - Coverage mismatch: pixels hit in exactly one image (missed: reference only; extra:
 *    candidate only). mismatch_pct = 100 * mismatch / all pixels. The unambiguous count
 *    leaves out the pixels the reference flags ambiguous (cpuref.h: a ray that grazes the
 *    surface within its tolerance), and mismatch_unamb_pct divides by the unambiguous
 *    pixels only (pixels - ambiguous), so 100 % means every unambiguous pixel is wrong.
 *  - Non-finite values: a candidate hit whose depth or normal holds a NaN or an Inf, or
 *    whose normal is zero, counts in nan_pixels, whether or not the reference hit there.
 *    Such a pixel still counts in coverage by its mask but is left out of the depth and
 *    normal statistics, so one NaN neither poisons an average nor disappears: callers
 *    assert nan_pixels == 0 or print it beside the errors.
 *  - Depth error: |t - t_ref| / R over pixels hit in both (with finite values), RMS and max;
 *    R is the caller's unit (the scene's smallest support radius, usually).
 *  - Normal error: the angle between the candidate's normal and the reference's, both
 *    normalised here, as atan2(|a x b|, a . b) in degrees: accurate at small angles, where
 *    acos of a rounded dot product has a floor of ~0.003 deg for float normals. Mean and max.
 *  - The *_unamb statistics leave out the ambiguous reference pixels as well.
 */
#ifndef BLOBCAST_METRICS_H
#define BLOBCAST_METRICS_H

#include "cpuref.h"

#include <stddef.h>
#include <stdint.h>

typedef struct core_metrics {
    uint64_t pixels; /* width * height */
    uint64_t ref_hits, cand_hits;
    uint64_t ambiguous;                      /* reference pixels flagged ambiguous */
    uint64_t mismatch;                       /* hit in exactly one image */
    uint64_t mismatch_unamb;                 /* the same, ambiguous reference pixels excluded */
    uint64_t missed, extra;                  /* reference hit but candidate not / the other way */
    double mismatch_pct;                     /* 100 * mismatch / pixels */
    double mismatch_unamb_pct;               /* 100 * mismatch_unamb / (pixels - ambiguous) */
    uint64_t both;                           /* hit in both with finite candidate values */
    double depth_rms, depth_max;             /* units of R; over `both` pixels (0 when both = 0) */
    double depth_rms_unamb, depth_max_unamb; /* over `both` minus ambiguous */
    uint64_t normals;                        /* pixels with both normals compared */
    double normal_mean_deg, normal_max_deg;
    double normal_mean_unamb_deg, normal_max_unamb_deg;
    uint64_t nan_pixels; /* candidate hits with a NaN/Inf depth or normal */
} core_metrics;

/* Compares a candidate of ref's size with ref. mask: nonzero = hit (NULL: hit where depth is
 * > 0 or NaN); depth: t per pixel (required); normal: 3 floats per pixel (NULL: no normal
 * statistics, normals = 0). R > 0 is the unit of depth errors. Returns 0 or -EINVAL. */
int core_metrics_compare(const core_cpuref_image *ref, const uint8_t *mask, const float *depth,
                         const float *normal, double R, core_metrics *m);

/* Formats m on one line ("mismatch 0.12% (unamb 0.01%) depth rms .. max .. R normal mean ..
 * max .. deg nan N") into buf; returns what snprintf returns. */
int core_metrics_format(const core_metrics *m, char *buf, size_t len);

#endif
