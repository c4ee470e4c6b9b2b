/* scene_build.c: from a parsed scene (scene.c) to a world: the particle lattice, the
 * physics the scene leaves to be derived (the sound speed from the fluid's height, WCSPH's
 * hydrostatic start densities), and sph_scene_world, the one scene-to-world call the program,
 * the benchmarks and the tests share.
 *
 * The lattice: spacing s = cbrt(V / N) for the total fluid volume V and the wanted particle
 * count N; boxes are filled with points min + (i + 1/2) s, spheres with centre + i s inside
 * the radius; a point inside an obstacle, outside the tank or inside an earlier block is
 * dropped. Each point is jittered by up to 1 % of s (splitmix64 of the seed), which breaks
 * the lattice's symmetry and makes the seed matter while keeping the start at rest density.
 */
#include "scene.h"

#include "pack.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static float uniform_pm1(uint64_t *s)
{
    return (float)((double)(splitmix64(s) >> 11) * (2.0 / 9007199254740992.0) - 1.0);
}

static int in_block(const sph_fluid_block *b, const float p[3])
{
    if (b->kind == SPH_BLOCK_BOX) {
        for (int a = 0; a < 3; a++)
            if (!(p[a] >= b->box.min[a] && p[a] < b->box.max[a]))
                return 0;
        return 1;
    }
    float d2 = 0;
    for (int a = 0; a < 3; a++)
        d2 += (p[a] - b->center[a]) * (p[a] - b->center[a]);
    return d2 < b->radius * b->radius;
}

typedef struct pbuf {
    float *x, *v;
    uint32_t *block; /* the block each particle came from */
    size_t n, cap;
} pbuf;

static void pbuf_push(pbuf *b, const float x[3], const float v[3], uint32_t block)
{
    if (b->n == b->cap) {
        b->cap = b->cap ? 2 * b->cap : 4096;
        b->x = xrealloc_array(b->x, 3 * b->cap, sizeof(float));
        b->v = xrealloc_array(b->v, 3 * b->cap, sizeof(float));
        b->block = xrealloc_array(b->block, b->cap, sizeof(uint32_t));
    }
    memcpy(b->x + 3 * b->n, x, 3 * sizeof(float));
    memcpy(b->v + 3 * b->n, v, 3 * sizeof(float));
    b->block[b->n] = block;
    b->n++;
}

/* margin: how far outside an obstacle a fluid point must lie (WCSPH keeps half a spacing
 * clear of its boundary particles, which sit inside the obstacle's surface). */
static int point_free(const sph_scene *sc, uint32_t block, const float p[3], float margin)
{
    for (int a = 0; a < 3; a++)
        if (!(p[a] >= sc->tank.min[a] && p[a] <= sc->tank.max[a]))
            return 0;
    for (uint32_t k = 0; k < sc->obstacle_count; k++) {
        geom_shape o = sc->obstacles[k];
        if (o.kind == GEOM_BOX)
            for (int a = 0; a < 3; a++)
                o.a[a] -= margin, o.b[a] += margin;
        else
            o.b[0] += margin;
        if (sph_point_in_obstacle(&o, p))
            return 0;
    }
    for (uint32_t k = 0; k < block; k++)
        if (in_block(&sc->blocks[k], p))
            return 0;
    return 1;
}

static float block_volume(const sph_fluid_block *b)
{
    if (b->kind == SPH_BLOCK_BOX)
        return (b->box.max[0] - b->box.min[0]) * (b->box.max[1] - b->box.min[1]) *
               (b->box.max[2] - b->box.min[2]);
    return (float)(4.0 / 3.0 * 3.14159265358979 * pow(b->radius, 3.0));
}

/* Fills pb with the lattice of every block (see the file's comment). */
static int fill_lattice(const sph_scene *sc, const float sa[3], uint64_t seed, size_t limit,
                        float margin, pbuf *pb, char *err, size_t errlen)
{
    const float s = cbrtf(sa[0] * sa[1] * sa[2]);
    uint64_t rng = seed ^ 0x6a09e667f3bcc908ull;
    for (uint32_t k = 0; k < sc->block_count; k++) {
        const sph_fluid_block *b = &sc->blocks[k];
        float lo[3], cnt[3];
        for (int a = 0; a < 3; a++) {
            if (b->kind == SPH_BLOCK_BOX) {
                lo[a] = b->box.min[a] + 0.5f * sa[a];
                cnt[a] = floorf((b->box.max[a] - b->box.min[a]) / sa[a] + 0.5f);
            } else {
                float m = floorf(b->radius / sa[a]);
                lo[a] = b->center[a] - m * sa[a];
                cnt[a] = 2.0f * m + 1.0f;
            }
            if (cnt[a] < 1.0f)
                cnt[a] = 1.0f;
        }
        for (int iz = 0; iz < (int)cnt[2]; iz++)
            for (int iy = 0; iy < (int)cnt[1]; iy++)
                for (int ix = 0; ix < (int)cnt[0]; ix++) {
                    float p[3] = {lo[0] + (float)ix * sa[0], lo[1] + (float)iy * sa[1],
                                  lo[2] + (float)iz * sa[2]};
                    if (b->kind == SPH_BLOCK_SPHERE && !in_block(b, p))
                        continue;
                    if (!point_free(sc, k, p, margin))
                        continue;
                    for (int a = 0; a < 3; a++) {
                        p[a] += 0.01f * s * uniform_pm1(&rng);
                        p[a] = fminf(fmaxf(p[a], sc->tank.min[a]), sc->tank.max[a]);
                    }
                    if (pb->n >= limit) {
                        snprintf(err, errlen, "scene %s: lattice would exceed %zu particles",
                                 sc->name, limit);
                        return -EINVAL;
                    }
                    pbuf_push(pb, p, b->velocity, k);
                }
    }
    return 0;
}

/* The unit vector along gravity (0 if there is none) and its magnitude. */
static float gravity_dir(const sph_scene *sc, float gd[3])
{
    float g = sqrtf(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] +
                    sc->gravity[2] * sc->gravity[2]);
    for (int a = 0; a < 3; a++)
        gd[a] = g > 0.0f ? sc->gravity[a] / g : 0.0f;
    return g;
}

/* c = factor * sqrt(2 |g| H), the speed of a fall from the highest fluid point to the floor,
 * so that density varies by about 1 / factor^2 (1 % for factor 10); at least the fastest
 * initial velocity times the factor. */
static float auto_sound_speed(const sph_scene *sc, const pbuf *pb, float s)
{
    float gd[3];
    float g = gravity_dir(sc, gd);
    float vref = 1.0f;
    if (g > 0.0f) {
        float floor_h = INFINITY, top = -INFINITY;
        for (int corner = 0; corner < 8; corner++) {
            float q[3];
            for (int a = 0; a < 3; a++)
                q[a] = (corner >> a) & 1 ? sc->tank.max[a] : sc->tank.min[a];
            floor_h = fminf(floor_h, -(q[0] * gd[0] + q[1] * gd[1] + q[2] * gd[2]));
        }
        for (size_t i = 0; i < pb->n; i++) {
            const float *q = pb->x + 3 * i;
            top = fmaxf(top, -(q[0] * gd[0] + q[1] * gd[1] + q[2] * gd[2]));
        }
        vref = sqrtf(2.0f * g * fmaxf(top - floor_h, s));
    }
    for (size_t i = 0; i < pb->n; i++) {
        const float *v = pb->v + 3 * i;
        vref = fmaxf(vref, sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
    return sc->sound_speed_factor * vref;
}

/* Whether block b's particles are packed: a still box (the others keep their lattice and
 * only push the packed ones, like the walls). */
static int block_packed(const sph_fluid_block *b)
{
    return b->kind == SPH_BLOCK_BOX && b->velocity[0] == 0.0f && b->velocity[1] == 0.0f &&
           b->velocity[2] == 0.0f;
}

/* Appends to fz the frozen frame of the packing around each packed block: its lattice
 * continued `layers` cells beyond its faces, where that lies in the free part of the tank and
 * in no fluid block (a free surface: the walls' own particles stand beyond the others). */
static void pack_ghosts(const sph_scene *sc, const float sa[3], int layers, float margin, pbuf *fz)
{
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t k = 0; k < sc->block_count; k++) {
        const sph_fluid_block *b = &sc->blocks[k];
        if (!block_packed(b))
            continue;
        float lo[3];
        int cnt[3];
        for (int a = 0; a < 3; a++) {
            lo[a] = b->box.min[a] + 0.5f * sa[a];
            cnt[a] = (int)fmaxf(1.0f, floorf((b->box.max[a] - b->box.min[a]) / sa[a] + 0.5f));
        }
        for (int iz = -layers; iz < cnt[2] + layers; iz++)
            for (int iy = -layers; iy < cnt[1] + layers; iy++)
                for (int ix = -layers; ix < cnt[0] + layers; ix++) {
                    if (ix >= 0 && ix < cnt[0] && iy >= 0 && iy < cnt[1] && iz >= 0 && iz < cnt[2])
                        continue;
                    float p[3] = {lo[0] + (float)ix * sa[0], lo[1] + (float)iy * sa[1],
                                  lo[2] + (float)iz * sa[2]};
                    if (!point_free(sc, sc->block_count, p, margin))
                        continue;
                    pbuf_push(fz, p, zero, k);
                }
    }
}

/* A box block's top: its highest corner along -g (0 without gravity). */
static float block_top(const sph_fluid_block *b, const float gd[3])
{
    float top = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        float q[3];
        for (int a = 0; a < 3; a++)
            q[a] = (corner >> a) & 1 ? b->box.max[a] : b->box.min[a];
        top = fmaxf(top, -(q[0] * gd[0] + q[1] * gd[1] + q[2] * gd[2]));
    }
    return top;
}

/* The block's top as the start's pressure sees it: with sph_scene.start_compressed, the
 * compressed column's surface, which lies sph_hydrostatic_sink below the top of the block's
 * height along gravity (the same mass at the EOS's densities). */
static float block_surface(const sph_scene *sc, const sph_fluid_block *b, const float gd[3],
                           const sph_params *pp, float g)
{
    float top = block_top(b, gd);
    if (!sc->start_compressed)
        return top;
    float bottom = INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        float q[3];
        for (int a = 0; a < 3; a++)
            q[a] = (corner >> a) & 1 ? b->box.max[a] : b->box.min[a];
        bottom = fminf(bottom, -(q[0] * gd[0] + q[1] * gd[1] + q[2] * gd[2]));
    }
    return top - sph_hydrostatic_sink(pp, g, top - bottom);
}

static float gravity_dir(const sph_scene *sc, float gd[3]);

/* Packs the particles of the still box blocks (pack.h) against the walls, the frozen frame
 * of pack_ghosts and the other blocks' particles; fills *st. */
static int pack_blocks(const sph_scene *sc, const sph_params *pp, const float sa[3], uint64_t seed,
                       const sph_world_def *def, pbuf *pb, sph_pack_stats *st)
{
    const float s = pp->spacing;
    int layers = pp->wall_layers ? pp->wall_layers : sph_wall_layers_needed(pp->h, s);
    float *xw = NULL, volw = 0.0f, gd[3];
    const float g = gravity_dir(sc, gd);
    uint32_t nw =
        sph_boundary_build(&sc->tank, sc->obstacles, sc->obstacle_count, s, layers, &xw, &volw);
    pbuf fz = {0}, mv = {0};
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t i = 0; i < nw; i++)
        pbuf_push(&fz, xw + 3 * (size_t)i, zero, SPH_PACK_WALL);
    free(xw);
    size_t nghost0 = fz.n;
    pack_ghosts(sc, sa, layers, 0.5f * s, &fz);
    for (size_t i = nghost0; i < fz.n; i++)
        fz.block[i] = SPH_PACK_GHOST;
    for (size_t i = 0; i < pb->n; i++) {
        int packed = block_packed(&sc->blocks[pb->block[i]]);
        pbuf_push(packed ? &mv : &fz, pb->x + 3 * i, zero, packed ? pb->block[i] : SPH_PACK_FLUID);
    }
    int rc = 0;
    if (mv.n) {
        uint8_t *kind = xmalloc_array(fz.n ? fz.n : 1, 1);
        float *top = xmalloc_array(mv.n, sizeof(float));
        for (size_t i = 0; i < fz.n; i++)
            kind[i] = (uint8_t)fz.block[i];
        for (size_t i = 0; i < mv.n; i++)
            top[i] = block_surface(sc, &sc->blocks[mv.block[i]], gd, pp, g);
        sph_pack_def pd = {.params = pp,
                           .x = mv.x,
                           .top = top,
                           .compressed = sc->start_compressed,
                           .n = (uint32_t)mv.n,
                           .frozen = fz.x,
                           .kind = kind,
                           .nf = (uint32_t)fz.n,
                           .volume = sa[0] * sa[1] * sa[2],
                           .wall_volume = volw,
                           .iterations = sc->pack,
                           .jitter = sc->pack_jitter,
                           .seed = seed,
                           .threads = def->threads > 0 ? def->threads : 1,
                           .neighbors = def->neighbors};
        memcpy(pd.lo, sc->tank.min, sizeof pd.lo);
        memcpy(pd.hi, sc->tank.max, sizeof pd.hi);
        rc = sph_pack(&pd, st);
        size_t q = 0;
        for (size_t i = 0; i < pb->n && !rc; i++)
            if (block_packed(&sc->blocks[pb->block[i]]))
                memcpy(pb->x + 3 * i, mv.x + 3 * q++, 3 * sizeof(float));
        free(kind);
        free(top);
    }
    free(fz.x), free(fz.v), free(fz.block), free(mv.x), free(mv.v), free(mv.block);
    return rc;
}

/* The hydrostatic start: a particle of a box block at rest has the density whose pressure
 * is rho0 |g| d, d its depth below the block's top (along gravity); moving blocks and spheres
 * (drops, in free fall) start at rho0, and so does everything when gravity is ramped up from
 * 0 (physics.gravity_ramp): at t = 0 there is no weight to balance. */
static float *hydrostatic_densities(const sph_scene *sc, const pbuf *pb, const sph_params *pp)
{
    float gd[3];
    float g = gravity_dir(sc, gd);
    float *rho = xmalloc_array(pb->n, sizeof(float));
    for (size_t i = 0; i < pb->n; i++) {
        const sph_fluid_block *b = &sc->blocks[pb->block[i]];
        const float *x = pb->x + 3 * i;
        float depth = 0.0f;
        int still = b->velocity[0] == 0.0f && b->velocity[1] == 0.0f && b->velocity[2] == 0.0f;
        if (g > 0.0f && still && b->kind == SPH_BLOCK_BOX && !(pp->gravity_ramp > 0.0f)) {
            depth = fmaxf(block_surface(sc, b, gd, pp, g) +
                              (x[0] * gd[0] + x[1] * gd[1] + x[2] * gd[2]),
                          0.0f);
        }
        rho[i] = sph_eos_density(pp, sc->start_compressed ? sph_hydrostatic_pressure(pp, g, depth)
                                                          : pp->rest_density * g * depth);
    }
    return rho;
}

/* Scene values over the model's defaults; -EINVAL when the scene sets a value the model does
 * not use (so nobody tunes a knob that does nothing). */
static int apply_physics(const sph_scene *sc, sph_params *pp, char *err, size_t errlen)
{
    const int muller = sc->model == SPH_MODEL_MULLER;
    struct {
        const char *key;
        float v;
        int muller_only;
    } knobs[] = {
        {"viscosity", sc->viscosity, 1},
        {"viscosity_alpha", sc->viscosity_alpha, 1},
        {"surface_tension", sc->surface_tension, 1},
        {"restitution", sc->restitution, 1},
        {"friction", sc->friction, 1},
        {"alpha", sc->alpha, 0},
        {"delta", sc->delta, 0},
        {"shift", sc->shift, 0},
        {"integrator", sc->integrator >= 0 ? 0.0f : NAN, 0},
        {"dissipation", sc->dissipation >= 0 ? 0.0f : NAN, 0},
        {"riemann_eta", sc->riemann_eta, 0},
    };
    for (size_t k = 0; k < sizeof knobs / sizeof knobs[0]; k++)
        if (!isnan(knobs[k].v) && knobs[k].muller_only != muller) {
            snprintf(err, errlen, "scene %s: physics.%s applies to the %s model only (this is %s)",
                     sc->name, knobs[k].key, knobs[k].muller_only ? "muller" : "wcsph",
                     sph_model_name(sc->model));
            return -EINVAL;
        }
    float skin_ratio = isnan(sc->skin) ? pp->skin / pp->h : sc->skin;
    if (!isnan(sc->smoothing))
        pp->h = sc->smoothing * pp->spacing;
    pp->skin = skin_ratio * pp->h;
    pp->surface_threshold = 0.25f / pp->h;
    pp->rest_density = sc->rest_density;
    pp->eos = sc->eos;
    memcpy(pp->gravity, sc->gravity, sizeof pp->gravity);
    if (!isnan(sc->restitution))
        pp->restitution = sc->restitution;
    if (!isnan(sc->friction))
        pp->friction = sc->friction;
    if (!isnan(sc->surface_tension))
        pp->surface_tension = sc->surface_tension;
    if (!isnan(sc->alpha))
        pp->alpha = sc->alpha;
    if (!isnan(sc->delta))
        pp->delta = sc->delta;
    if (!isnan(sc->shift))
        pp->shift = sc->shift;
    if (sc->integrator >= 0)
        pp->integrator = (sph_integrator)sc->integrator;
    if (sc->dissipation >= 0)
        pp->dissipation = (sph_dissipation)sc->dissipation;
    if (!isnan(sc->riemann_eta))
        pp->riemann_eta = sc->riemann_eta;
    pp->dt_max = sc->dt_max;
    pp->gravity_ramp = sc->gravity_ramp;
    return 0;
}

static int scene_build(const sph_scene *sc, uint32_t particles, uint64_t seed, sph_world_def *def,
                       float **positions, float **velocities, float **densities,
                       sph_pack_stats *pst, char *err, size_t errlen)
{
    *positions = *velocities = *densities = NULL;
    uint32_t want = particles ? particles : sc->particles;
    double volume = 0.0;
    for (uint32_t k = 0; k < sc->block_count; k++)
        volume += block_volume(&sc->blocks[k]);
    float s = (float)cbrt(volume / (double)want);
    /* WCSPH: the first box block holds a whole number of cells on each axis (spacing s_a
     * within a few % of s), so its lattice meets the walls' (boundary.c) with half a cell
     * on every face instead of overlapping them; every block uses that lattice and the
     * particle volume is s_x s_y s_z. The Müller model keeps the seed's cubic lattice. */
    float sa[3] = {s, s, s};
    if (sc->model == SPH_MODEL_WCSPH && sc->blocks[0].kind == SPH_BLOCK_BOX) {
        for (int a = 0; a < 3; a++) {
            float len = sc->blocks[0].box.max[a] - sc->blocks[0].box.min[a];
            float n = fmaxf(1.0f, roundf(len / s));
            sa[a] = len / n;
        }
        s = cbrtf(sa[0] * sa[1] * sa[2]);
    }
    pbuf pb = {0};
    float margin = sc->model == SPH_MODEL_WCSPH ? 0.5f * s : 0.0f;
    int rc = fill_lattice(sc, sa, seed, (size_t)want * 4 + 1000, margin, &pb, err, errlen);
    if (!rc && pb.n == 0) {
        snprintf(err, errlen, "scene %s: no fluid particle lies in the free part of the tank",
                 sc->name);
        rc = -EINVAL;
    }
    sph_params *pp = &def->params;
    sph_params_default(pp, s, sc->model);
    if (!rc)
        rc = apply_physics(sc, pp, err, errlen);
    if (!rc) {
        pp->sound_speed = sc->sound_speed > 0.0f ? sc->sound_speed : auto_sound_speed(sc, &pb, s);
        if (sc->model == SPH_MODEL_MULLER)
            pp->viscosity = !isnan(sc->viscosity) && sc->viscosity >= 0.0f
                                ? sc->viscosity
                                : sph_params_viscosity_from_alpha(
                                      pp, isnan(sc->viscosity_alpha) ? 0.08f : sc->viscosity_alpha);
        if (sph_params_check(pp)) {
            snprintf(err, errlen, "scene %s: derived physics parameters out of range", sc->name);
            rc = -EINVAL;
        }
    }
    if (!rc && sc->pack > 0 && sc->model != SPH_MODEL_WCSPH) {
        snprintf(err, errlen, "scene %s: pack applies to the wcsph model only (this is %s)",
                 sc->name, sph_model_name(sc->model));
        rc = -EINVAL;
    }
    if (!rc && sc->pack > 0 && sc->gravity_ramp > 0.0f) {
        /* The packing balances the full weight, which a ramped start does not have at t = 0;
         * packed weightless (gravity 0) the 2 k rest tank's top rose 0.58 % into the ghost
         * frame (docs/simulator-issue22.md, "Gravity's smooth start"). */
        snprintf(err, errlen,
                 "scene %s: pack and physics.gravity_ramp exclude each other (the packing "
                 "balances the full weight)",
                 sc->name);
        rc = -EINVAL;
    }
    if (!rc && sc->pack > 0) {
        sph_pack_stats st;
        rc = pack_blocks(sc, pp, sa, seed, def, &pb, &st);
        if (rc)
            snprintf(err, errlen, "scene %s: particle packing failed (%d)", sc->name, rc);
        else if (pst)
            *pst = st;
    }
    if (rc) {
        free(pb.x);
        free(pb.v);
        free(pb.block);
        return rc;
    }
    def->tank = sc->tank;
    def->gate = (sph_gate){0};
    if (sc->model == SPH_MODEL_WCSPH && sc->blocks[0].kind == SPH_BLOCK_BOX) {
        /* where a gate would stand (gate.c; off until a caller sets its speed): on the first
         * box block's +x face, as high as the block, its layers on the block's lattice */
        def->gate.x = sc->blocks[0].box.max[0];
        def->gate.top = sc->blocks[0].box.max[1];
        def->gate.dx = sa[0];
    }
    def->obstacles = sc->obstacles;
    def->obstacle_count = sc->obstacle_count;
    def->positions = pb.x;
    def->velocities = pb.v;
    def->densities = NULL;
    if (sc->model == SPH_MODEL_WCSPH)
        def->densities = *densities = hydrostatic_densities(sc, &pb, pp);
    def->count = (uint32_t)pb.n;
    if (def->threads < 1)
        def->threads = 1;
    *positions = pb.x;
    *velocities = pb.v;
    free(pb.block);
    return 0;
}

int sph_scene_build(const sph_scene *sc, uint32_t particles, uint64_t seed, sph_world_def *def,
                    float **positions, float **velocities, float **densities, char *err,
                    size_t errlen)
{
    return scene_build(sc, particles, seed, def, positions, velocities, densities, NULL, err,
                       errlen);
}

int sph_scene_world(const sph_scene *sc, const sph_scene_opts *o, sph_world **out, char *err,
                    size_t errlen)
{
    *out = NULL;
    sph_world_def def = {0};
    def.threads = o->threads;
    def.neighbors = o->neighbors;
    float *x, *v, *rho;
    int rc = scene_build(sc, o->particles, o->seed, &def, &x, &v, &rho, o->pack_stats, err, errlen);
    if (rc)
        return rc;
    if (o->tweak)
        o->tweak(&def, o->tweak_ctx);
    rc = sph_world_create(out, &def);
    if (rc)
        snprintf(err, errlen, "scene %s: cannot create the world: %s", sc->name, sph_strerror(rc));
    free(x);
    free(v);
    free(rho);
    return rc;
}
