/* scene.h: scenes for the simulator, from JSON (cJSON), built-in or from a file.
 *
 * The built-in scenes are the files sim/scenes/NAME.json, embedded at build time
 * (sim/CMakeLists.txt), so the files are the only source of truth. The format is documented in
 * docs/simulator.md and in scene.c; every key is checked, unknown keys are errors, and an error
 * message names the key (as a path, e.g. "physics.eos") and its line in the text.
 *
 * A scene describes geometry in metres: the tank, static obstacles and fluid blocks (boxes
 * or spheres, filled with a cubic lattice), physics parameters and the publish rate. The
 * particle count decides the spacing: s = cbrt(fluid volume / particles).
 *
 * Errors: 0 or -EINVAL (bad scene: message in err), -ENOENT / -EIO (file). Nothing prints.
 */
#ifndef BLOBCAST_SIM_SCENE_H
#define BLOBCAST_SIM_SCENE_H

#include "sph.h"

#include <stddef.h>
#include <stdint.h>

#define SPH_SCENE_MAX_ITEMS 64
/* The packing's default random start displacement, a fraction of s (scene_build.c). */
#define SPH_PACK_JITTER 0.1f

typedef enum sph_block_kind {
    SPH_BLOCK_BOX = 0,
    SPH_BLOCK_SPHERE = 1,
} sph_block_kind;

typedef struct sph_fluid_block {
    sph_block_kind kind;
    sph_box box;
    float center[3], radius;
    float velocity[3];
} sph_fluid_block;

typedef struct sph_scene {
    char name[64];
    sph_box tank;
    geom_shape obstacles[SPH_SCENE_MAX_ITEMS];
    uint32_t obstacle_count;
    sph_fluid_block blocks[SPH_SCENE_MAX_ITEMS];
    uint32_t block_count;
    uint32_t particles; /* default particle count */
    /* physics: absolute values, or factors the build turns into sph_params. NAN marks a value
     * the scene left to the model's default (sph_params_default). */
    sph_model model;
    float rest_density;
    sph_eos eos;
    float sound_speed;        /* m/s; 0 = sound_speed_factor * sqrt(2 |g| H) */
    float sound_speed_factor; /* H = height of the highest fluid above the floor */
    float viscosity;          /* Müller: Pa s; < 0 = from viscosity_alpha */
    float viscosity_alpha;    /* Müller */
    float surface_tension;    /* Müller */
    float gravity[3];
    float restitution, friction; /* Müller: the wall clamp's bounce */
    float alpha, delta;          /* WCSPH: artificial viscosity, density diffusion */
    int integrator;              /* WCSPH: -1 = the model's, else a sph_integrator */
    int dissipation;             /* WCSPH: -1 = the model's, else a sph_dissipation */
    float riemann_eta;           /* WCSPH: the Riemann dissipation's limiter (NAN = the model's) */
    float shift;                 /* WCSPH: particle shifting A (NAN = the model's, off) */
    int pack;                    /* WCSPH: packing pseudo-steps before the run (pack.h); 0 = off */
    float pack_jitter;           /* ... the random start displacement, a fraction of s */
    int start_compressed;        /* still box blocks start (and pack) at the compressed column's
                                    pressure, sph_hydrostatic_pressure below its sunk surface,
                                    instead of rho0 |g| d below the block's top (a study
                                    option, issue 22's still tank; 0 = the default) */
    float smoothing;             /* h / s */
    float skin;                  /* skin / h */
    float dt_max;
    float gravity_ramp; /* s: gravity's smooth start (sph_params.gravity_ramp); the still
                           blocks then start at rho0, not hydrostatic; 0 = off */
    /* publishing: at most one of the two is non-zero */
    float publish_hz;       /* frames per simulated second */
    uint32_t publish_every; /* one frame every K steps */
} sph_scene;

/* A scene embedded at build time. The table ends with a NULL name. */
typedef struct sph_scene_embedded {
    const char *name;
    const char *text;
    size_t len;
} sph_scene_embedded;
extern const sph_scene_embedded sph_scene_builtins[];

/* Parses JSON text (len bytes). On error returns -EINVAL and writes
 * "SOURCE:LINE: key \"path\": what" into err (source names the text in messages). */
int sph_scene_parse(sph_scene *sc, const char *text, size_t len, const char *source, char *err,
                    size_t errlen);
/* A built-in name, else a file path. */
int sph_scene_load(sph_scene *sc, const char *name_or_path, char *err, size_t errlen);

/* Builds the world definition: parameters, and the particle lattice (jittered by up to 1 %
 * of the spacing with the seed) in *positions, *velocities and (WCSPH: the hydrostatic
 * density of each particle's depth in its block) *densities, each xmalloc'd (the caller frees
 * all three; densities may come back NULL). particles = 0 takes the scene's count. Returns 0
 * or -EINVAL (message in err). */
int sph_scene_build(const sph_scene *sc, uint32_t particles, uint64_t seed, sph_world_def *def,
                    float **positions, float **velocities, float **densities, char *err,
                    size_t errlen);
/* The names of the built-in scenes, comma separated, into buf. */
void sph_scene_builtin_names(char *buf, size_t len);

/* Builds the world of a scene in one call (the program, the benchmark and the tests all use
 * this): sph_scene_build, then tweak (may be NULL) may edit the def, then sph_world_create.
 * Returns 0, -EINVAL (message in err) or the world's error (sph_strerror, also in err). */
typedef struct sph_scene_opts {
    uint32_t particles; /* 0 = the scene's count */
    uint64_t seed;
    int threads; /* >= 1 */
    sph_nb_kind neighbors;
    void (*tweak)(sph_world_def *def, void *ctx);
    void *tweak_ctx;
    struct sph_pack_stats *pack_stats; /* NULL, or filled when the scene packs (pack.h) */
} sph_scene_opts;
int sph_scene_world(const sph_scene *sc, const sph_scene_opts *o, sph_world **out, char *err,
                    size_t errlen);

/* The line (from 1) of byte offset off in text. */
int sph_text_line(const char *text, size_t len, size_t off);
/* The byte offset of the value at path in JSON text (path: keys and "[k]" indices, e.g.
 * {"fluid", "[1]", "box"}), or of the nearest enclosing value found; -1 if none. The text
 * must be valid JSON (it is parsed by cJSON first). */
long sph_json_locate(const char *text, size_t len, const char *const *path, int depth);

#endif
