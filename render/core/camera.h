/* camera.h: the one camera convention shared by the GL ray caster, the CPU reference and
 * marching cubes, so that their images compare pixel for pixel.
 *
 * A pinhole camera at eye looking at at, with up roughly up, vertical field of view fov_deg,
 * an image of width x height pixels. Pixel (i, j) has its centre at (i + 0.5, j + 0.5);
 * row j = 0 is the top row of the image (as written to PNG/PFM files: PFM files are written
 * bottom row first as the format demands, but buffers in memory are top row first).
 * A ray is o + t d with d of unit length, so t (the "depth" of every buffer) is the distance
 * along the view ray in world units.
 */
#ifndef BLOBCAST_CAMERA_H
#define BLOBCAST_CAMERA_H

typedef struct core_camera {
    double eye[3], at[3], up[3];
    double fov_deg; /* vertical */
    int width, height;
    double znear, zfar; /* clip distances for GL (along the view axis) */
} core_camera;

/* Orthonormal basis: forward f (eye to at), right r, true up u. */
void core_camera_basis(const core_camera *c, double f[3], double r[3], double u[3]);
/* The ray through image point (px, py) in pixels (centre of pixel (i,j) is (i+.5, j+.5)). */
void core_camera_ray(const core_camera *c, double px, double py, double o[3], double d[3]);
/* Column-major 4x4 view and projection matrices (OpenGL conventions) for this camera. */
void core_camera_matrices(const core_camera *c, float view[16], float proj[16]);
/* Default framing: looks at the centre of [lo, hi] from a direction slightly above and to
 * the side, far enough that the bounding sphere fits the vertical and horizontal fov. Keeps
 * width, height and fov_deg (fov 40 if 0); sets znear/zfar to enclose the bounds. */
void core_camera_frame_bounds(core_camera *c, const float lo[3], const float hi[3]);
/* Parses "X,Y,Z" into v; returns 0 or -EINVAL. */
int core_parse_vec3(const char *s, double v[3]);

#endif
