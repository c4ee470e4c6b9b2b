/* metrics.h: how far a candidate image (GL ray caster, marching cubes, ...) is from the CPU
 * reference (render/core/cpuref.h; docs/design.md section 5), on the same scene and camera.
 *
 * Coverage mismatch: pixels hit in exactly one of the two images, % of all pixels, counted
 * over all pixels and over the reference's unambiguous pixels (cpuref.h). Depth error:
 * |t - t_ref| over pixels hit in both, RMS and max, in units of R (the caller's). Normal
 * error: angle between the candidate's normal (normalised here) and the reference's, mean and
 * max, degrees. A candidate pixel hit with NaN/Inf in its depth or normal (or a zero normal)
 * counts in nan_pixels and is left out of the depth and normal statistics, never silently:
 * callers print nan_pixels beside the errors.
 */
#ifndef BLOBCAST_METRICS_H
#define BLOBCAST_METRICS_H

#include "cpuref.h"

#include <stddef.h>
#include <stdint.h>

typedef struct rc_metrics {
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
} rc_metrics;

/* Compares a candidate of ref's size with ref. mask: nonzero = hit (NULL: hit where depth is
 * > 0 or NaN); depth: t per pixel (required); normal: 3 floats per pixel (NULL: no normal
 * statistics, normals = 0). R > 0 is the unit of depth errors. Returns 0 or -EINVAL. */
int rc_metrics_compare(const rc_cpuref_image *ref, const uint8_t *mask, const float *depth,
                       const float *normal, double R, rc_metrics *m);

/* Formats m on one line ("mismatch 0.12% (unamb 0.01%) depth rms .. max .. R normal mean ..
 * max .. deg nan N") into buf; returns what snprintf returns. */
int rc_metrics_format(const rc_metrics *m, char *buf, size_t len);

#endif
