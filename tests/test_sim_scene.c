/* test_sim_scene.c: every built-in scene loads and builds, the files in sim/scenes are the
 * built-ins (one source), and a bad scene's error names the key and its line. */
#include "check.h"
#include "scene.h"

#include <stdlib.h>
#include <errno.h>
#include <string.h>

static void expect_error(const char *what, const char *json, const char *key, int line)
{
    sph_scene sc;
    char err[512];
    int rc = sph_scene_parse(&sc, json, strlen(json), "bad.json", err, sizeof err);
    CHECK(rc == -22, "%s: expected -EINVAL, got %d", what, rc);
    char want_key[128], want_line[64];
    snprintf(want_key, sizeof want_key, "key \"%s\"", key);
    snprintf(want_line, sizeof want_line, "bad.json:%d:", line);
    if (key[0])
        CHECK(strstr(err, want_key) != NULL, "%s: expected the message to name %s, got \"%s\"",
              what, want_key, err);
    CHECK(strncmp(err, want_line, strlen(want_line)) == 0,
          "%s: expected the message to start with %s, got \"%s\"", what, want_line, err);
    printf("%s -> %s\n", what, err);
}

/* A fluid box drawn past a wall is the same scene as the box cut at the wall: the same
 * particles, bit for bit. It used to get a spacing from the whole box's volume: 1300
 * particles where 4000 were asked, and none at all for a box far larger than the tank. */
static uint32_t build_count(const char *json, float **x)
{
    sph_scene sc;
    char err[512] = "";
    int rc = sph_scene_parse(&sc, json, strlen(json), "box.json", err, sizeof err);
    sph_world_def def = {0};
    def.threads = 1;
    float *v = NULL, *rho = NULL;
    *x = NULL;
    if (!rc)
        rc = sph_scene_build(&sc, 4000, 1, &def, x, &v, &rho, err, sizeof err);
    CHECK(rc == 0, "%s: expected to build, got %d: %s", json, rc, err);
    free(v);
    free(rho);
    return rc ? 0 : def.count;
}

static void test_box_past_the_tank(void)
{
    static const char *const fit = "{\"tank\": {\"min\": [0,0,0], \"max\": [1,0.6,0.3]}, "
                                   "\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": "
                                   "[0.4,0.3,0.3]}}]}";
    static const char *const past[] = {
        "{\"tank\": {\"min\": [0,0,0], \"max\": [1,0.6,0.3]}, \"fluid\": [{\"box\": "
        "{\"min\": [0,0,0], \"max\": [0.4,0.3,1.0]}}]}",
        "{\"tank\": {\"min\": [0,0,0], \"max\": [1,0.6,0.3]}, \"fluid\": [{\"box\": "
        "{\"min\": [-5,-1,-2], \"max\": [0.4,0.3,5]}}]}"};
    float *xf = NULL;
    uint32_t nf = build_count(fit, &xf);
    CHECK(nf > 3000 && nf < 5000, "the box in the tank: asked 4000, got %u", nf);
    for (int i = 0; i < 2; i++) {
        float *xp = NULL;
        uint32_t np = build_count(past[i], &xp);
        CHECK(np == nf && xp && xf && memcmp(xp, xf, (size_t)nf * 3 * sizeof *xf) == 0,
              "box %d past the walls: expected the %u particles of the box cut at them, got %u%s",
              i, nf, np, np == nf ? " at other places" : "");
        free(xp);
    }
    free(xf);
}

int main(void)
{
    const char *names[] = {"dambreak", "drop", "double-dambreak", "poster", "spheric2"};
    int found = 0;
    for (const sph_scene_embedded *e = sph_scene_builtins; e->name; e++)
        found++;
    CHECK(found == 5, "expected 5 built-in scenes, got %d", found);
    const char *src = getenv("BLOBCAST_SRC");
    for (unsigned k = 0; k < sizeof names / sizeof names[0]; k++) {
        sph_scene sc;
        char err[512] = "";
        int rc = sph_scene_load(&sc, names[k], err, sizeof err);
        CHECK(rc == 0, "built-in %s: expected to load, got %d: %s", names[k], rc, err);
        CHECK(!strcmp(sc.name, names[k]), "built-in %s: name inside is %s", names[k], sc.name);
        sph_world_def def = {0};
        def.threads = 1;
        float *x = NULL, *v = NULL, *rho = NULL;
        rc = sph_scene_build(&sc, 0, 1, &def, &x, &v, &rho, err, sizeof err);
        CHECK(rc == 0, "built-in %s: expected to build, got %d: %s", names[k], rc, err);
        if (!rc) {
            /* The lattice count is near the scene's wish (within lattice rounding). */
            double ratio = (double)def.count / sc.particles;
            CHECK(ratio > 0.7 && ratio < 1.3, "%s: asked %u particles, got %u", names[k],
                  sc.particles, def.count);
            sph_world *w = NULL;
            rc = sph_world_create(&w, &def);
            CHECK(rc == 0, "%s: world: %d", names[k], rc);
            CHECK(w && sph_world_check(w, NULL) == 0, "%s: initial state not valid", names[k]);
            sph_world_destroy(w);
        }
        free(x);
        free(v);
        free(rho);
        /* The file on disk is the same scene (it is what was embedded). */
        if (src) {
            char path[4096];
            snprintf(path, sizeof path, "%s/sim/scenes/%s.json", src, names[k]);
            sph_scene fs;
            rc = sph_scene_load(&fs, path, err, sizeof err);
            CHECK(rc == 0, "file %s: %s", path, err);
            CHECK(rc || !memcmp(&fs, &sc, sizeof fs), "file %s differs from the built-in %s", path,
                  names[k]);
        }
    }

    expect_error("unknown key",
                 "{\n  \"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "  \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}],\n"
                 "  \"physics\": {\n    \"rest_density\": 1000,\n    \"viscosty\": 0.1\n  }\n}\n",
                 "physics.viscosty", 6);
    expect_error("wrong type",
                 "{\n  \"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "  \"fluid\": [\n    {\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}},\n"
                 "    {\"sphere\": {\"center\": [0.5,0.5,0.5],\n"
                 "                \"radius\": \"big\"}}\n  ]\n}\n",
                 "fluid[1].sphere.radius", 6);
    expect_error("bad eos",
                 "{\"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}],\n"
                 "\"physics\": {\"eos\": \"stiff\"}}\n",
                 "physics.eos", 3);
    expect_error("duplicate key",
                 "{\"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}],\n"
                 "\"physics\": {\"eos\": \"tait\",\n \"eos\": \"ideal\"}}\n",
                 "physics.eos", 3);
    expect_error("model's knob on the other model",
                 "{\"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}],\n"
                 "\"physics\": {\"model\": \"sph\"}}\n",
                 "physics.model", 3);
    expect_error("min above max",
                 "{\n\"tank\": {\n\"min\": [0,0,0],\n\"max\": [1,-1,1]},\n"
                 "\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}]}\n",
                 "tank.max", 4);
    expect_error("missing tank",
                 "{\n\"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}}]}\n", "", 1);
    expect_error("syntax error",
                 "{\n  \"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n"
                 "  \"fluid\": [{\"box\": {\"min\": [0,0,0] \"max\": [0.5,0.5,0.5]}}]\n}\n",
                 "", 3);
    expect_error("a box wholly outside the tank",
                 "{\n\"tank\": {\"min\": [0,0,0], \"max\": [1,1,1]},\n\"fluid\": [\n"
                 "{\"box\": {\"min\": [0,0,0], \"max\": [0.5,0.5,0.5]}},\n"
                 "{\"box\": {\"min\": [2,0,0], \"max\": [3,0.5,0.5]}}]}\n",
                 "fluid[1]", 5);
    test_box_past_the_tank();
    /* A folder given as --scene says so; it used to be "DIR: read error". */
    {
        sph_scene ds;
        char err[512] = "";
        int rc = sph_scene_load(&ds, "/tmp", err, sizeof err);
        CHECK(rc == -EISDIR && strstr(err, "/tmp: a directory, not a scene file"),
              "--scene /tmp: expected -EISDIR and '/tmp: a directory, not a scene file', got %d "
              "'%s'",
              rc, err);
    }
    return test_finish("test_sim_scene");
}
