/* test_rc_field_glsl: shaders/field.glsl against render/core/field_spec.h and field.h. A
 * compute shader (shaders/rc_field_check.comp) evaluates the GLSL field functions at random
 * points of a random scene (strengths and radii varied); the same points go through the C
 * functions in double precision, and the two must agree to float accuracy:
 *   - field values: |GLSL - C| <= 1e-5 (values here are O(1): float's 6e-8 relative error
 *     times ~30 terms, with margin);
 *   - gradients and slopes: |GLSL - C| <= 1e-5 (|grad C| + 1 / R_min), the same relative
 *     accuracy on a quantity of size |grad| ~ 1/R;
 *   - the 1-D functions (kernel, its slope, excess term, iso radius): 1e-6 absolute.
 * Points where sum K < 0.05 are left out of the gradient comparison: at the edge of the
 * supports 1 - r^2/R^2 cancels in float and the bounded field's quotient magnifies it,
 * an expected float effect the ray caster avoids by solving on g = A - T B instead. */
#include "aniso_test_util.h"
#include "check.h"
#include "field.h"
#include "field_spec.h"
#include "gl.h"
#include "rc_shader.h"
#include "rc_test_util.h"

#define NPTS 4096
#define NNODES 120

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double urand(void)
{
    return check_urand(&rng);
}

static double vdiff(const double *c, const float *g)
{
    double e = 0.0;
    for (int k = 0; k < 3; k++)
        e = fmax(e, fabs(c[k] - g[k]));
    return e;
}

/* One comparison: the isotropic kernels, or (aniso) random kernels up to kappa 16 through
 * the RC_ANISO variant, which also returns one node's fs_aniso_ray coefficients per point. */
static void run(int aniso)
{
    char err[2048];
    GLuint prog = rc_shader_program(NULL, NULL, "rc_field_check.comp",
                                    aniso ? "#define RC_ANISO 1\n" : "", err, sizeof err);
    CHECK(prog != 0, "rc_field_check.comp (aniso %d) should build: %s", aniso, err);
    if (!prog)
        return;
    core_nodeset *s = core_nodeset_create();
    const float T = 0.35f;
    double rmin = 1e9;
    for (int i = 0; i < NNODES; i++) {
        double R = 0.25 + 0.4 * urand(), st = 0.5 + urand();
        rmin = fmin(rmin, R);
        core_nodeset_add(s, (float)(2 * urand() - 1), (float)(2 * urand() - 1),
                         (float)(2 * urand() - 1), (float)R, (float)st, 0.0f);
    }
    float *pts = xmalloc_array(NPTS, 4 * sizeof *pts);
    for (int i = 0; i < NPTS; i++) {
        for (int k = 0; k < 3; k++)
            pts[4 * i + k] = (float)(2.4 * urand() - 1.2);
        pts[4 * i + 3] = (float)(1.2 * urand()); /* u for the 1-D functions, past 1 too */
    }
    const float dir[3] = {0.48f, -0.6f, 0.64f}; /* unit */

    GLuint buf[3];
    glGenBuffers(3, buf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[0]);
    glBufferData(GL_SHADER_STORAGE_BUFFER, NNODES * sizeof(core_node), s->nodes, GL_STATIC_DRAW);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[1]);
    glBufferData(GL_SHADER_STORAGE_BUFFER, NPTS * 4 * sizeof(float), pts, GL_STATIC_DRAW);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[2]);
    glBufferData(GL_SHADER_STORAGE_BUFFER, NPTS * 20 * sizeof(float), NULL, GL_DYNAMIC_READ);
    for (int k = 0; k < 3; k++)
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, (GLuint)k, buf[k]);
    GLuint gbuf = 0;
    float *gpu = NULL;
    if (aniso) {
        float *g = xmalloc_array(NNODES, 6 * sizeof *g);
        for (int i = 0; i < NNODES; i++)
            aniso_random_matrix(&rng, s->nodes[i].r, 1.0 + 15.0 * urand(), i % 3, g + 6 * i);
        aniso_scene_attach(s, g);
        gpu = xmalloc_array(NNODES, 8 * sizeof *gpu);
        rmin = 1e9;
        for (int i = 0; i < NNODES; i++) {
            memcpy(gpu + 8 * i, g + 6 * i, 6 * sizeof *gpu);
            gpu[8 * i + 6] = gpu[8 * i + 7] = 0.0f;
            double fro = 0.0;
            for (int k = 0; k < 6; k++)
                fro +=
                    (k == 0 || k == 3 || k == 5 ? 1.0 : 2.0) * (double)g[6 * i + k] * g[6 * i + k];
            rmin = fmin(rmin, 1.0 / sqrt(fro)); /* the gradients' scale: sigma_max <= |G|_F */
        }
        free(g);
        glGenBuffers(1, &gbuf);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, gbuf);
        glBufferData(GL_SHADER_STORAGE_BUFFER, NNODES * 8 * sizeof(float), gpu, GL_STATIC_DRAW);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, gbuf);
    }
    glUseProgram(prog);
    glUniform1ui(glGetUniformLocation(prog, "u_count"), NPTS);
    glUniform1ui(glGetUniformLocation(prog, "u_nodes"), NNODES);
    glUniform1f(glGetUniformLocation(prog, "u_threshold"), T);
    glUniform3fv(glGetUniformLocation(prog, "u_dir"), 1, dir);
    glDispatchCompute((NPTS + 63) / 64, 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    float *out = xmalloc_array(NPTS, 20 * sizeof *out);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[2]);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, NPTS * 20 * sizeof(float), out);
    CHECK(glGetError() == GL_NO_ERROR, "GL calls should succeed");

    double ev = 0, eg = 0, es = 0, e1 = 0, eq = 0;
    long compared = 0, bad_v = 0, bad_g = 0, bad_1 = 0, bad_q = 0;
    for (int i = 0; i < NPTS; i++) {
        const float *o = out + 20 * i;
        double x[3] = {pts[4 * i], pts[4 * i + 1], pts[4 * i + 2]};
        for (int classic = 0; classic < 2; classic++) {
            double g[3];
            core_field kind = classic ? CORE_FIELD_CLASSIC : CORE_FIELD_BOUNDED;
            s->field = kind;
            double v = core_field_eval_scene(s, x, g);
            double dv = fabs(v - o[4 * classic]);
            ev = fmax(ev, dv);
            bad_v += dv > 3e-6; /* achieved 7.2e-7 */
            core_field_acc acc;
            core_field_acc_init(&acc);
            for (uint32_t k = 0; k < s->count; k++)
                core_field_acc_add_g(&acc, &s->nodes[k], core_nodeset_matrix(s, k), x, 1);
            if (acc.b < 0.05)
                continue;
            double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            double tol = 2.5e-6 * (gl + 1.0 / rmin); /* achieved 0.22 of it */
            double dg = vdiff(g, o + 4 * classic + 1);
            double slope = g[0] * dir[0] + g[1] * dir[1] + g[2] * dir[2];
            double ds = fabs(slope - o[8 + classic]);
            eg = fmax(eg, dg / tol);
            es = fmax(es, ds / tol);
            bad_g += dg > tol || ds > tol;
            compared++;
        }
        double u = pts[4 * i + 3];
        const core_node *n = &s->nodes[i % NNODES];
        double k1 = fs_kernel(u, n->s);
        double d1 = fmax(fmax(fabs(k1 - o[12]), fabs(fs_kernel_slope(u, n->s) - o[13])),
                         fmax(fabs(fs_excess_term(0, k1, T) - o[14]),
                              fabs(fs_iso_radius(n->r, n->s, T) - o[15])));
        e1 = fmax(e1, d1);
        bad_1 += d1 > 1e-6;
        if (aniso) { /* the quadratic along x + t dir against field_spec.h's */
            const float *gm = core_nodeset_matrix(s, (uint32_t)(i % NNODES));
            double v[3] = {x[0] - n->x, x[1] - n->y, x[2] - n->z}, dd[3] = {dir[0], dir[1], dir[2]};
            double gd[3], gv[3];
            double A = fs_aniso_u(gm, dd, gd);
            fs_aniso_apply(gm, v, gv);
            double tc = -(gd[0] * gv[0] + gd[1] * gv[1] + gd[2] * gv[2]) / A;
            double w3[3] = {gv[0] + tc * gd[0], gv[1] + tc * gd[1], gv[2] + tc * gd[2]};
            double um = w3[0] * w3[0] + w3[1] * w3[1] + w3[2] * w3[2];
            /* float rounds w = G v - c G d to about eps |G v| per operation, so u_min
             * and c |G d| to eps (1 + |G v|^2): 8 roundings allowed (8 2^-23 = 9.5e-7) */
            double gv2 = gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2];
            double dq = fmax(fmax(fabs(tc - o[16]) * sqrt(A), fabs(um - o[17])) / (1.0 + gv2),
                             fabs(A - o[18]) / A);
            eq = fmax(eq, dq);
            bad_q += dq > 8.0 * FLT_EPSILON;
        }
    }
    printf("%s: max |GLSL - C|: value %.3g, gradient %.3g tol, slope %.3g tol, 1-D %.3g, ray "
           "quadratic %.3g; %ld gradients compared\n",
           aniso ? "anisotropic" : "isotropic", ev, eg, es, e1, eq, compared);
    CHECK(bad_q == 0, "fs_aniso_ray's c, u_min, a within 8 float eps: %ld beyond (max %.3g)", bad_q,
          eq);
    CHECK(compared > NPTS / 4, "enough points inside the fluid: %ld", compared);
    CHECK(bad_v == 0, "field values within 3e-6: %ld points beyond (max %.3g)", bad_v, ev);
    CHECK(bad_g == 0, "gradients and slopes within tolerance: %ld beyond (max %.3g tol)", bad_g,
          fmax(eg, es));
    CHECK(bad_1 == 0, "kernel, slope, excess, iso radius within 1e-6: %ld beyond (max %.3g)", bad_1,
          e1);

    glDeleteBuffers(3, buf);
    if (gbuf)
        glDeleteBuffers(1, &gbuf);
    glDeleteProgram(prog);
    free(gpu);
    free(out);
    free(pts);
    core_nodeset_destroy(s);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--help") == 0) {
        printf("usage: test_rc_field_glsl\n"
               "Compares shaders/field.glsl with the C field spec at random points.\n");
        return 0;
    }
    glctx *ctx = NULL;
    char err[2048];
    if (rct_context(&ctx, 16, 16, err, sizeof err) != 0)
        test_gl_unavailable(err);
    GLuint prog = rc_program_build(RC_PROGRAM_FIELD_CHECK, "", err, sizeof err);
    CHECK(prog != 0, "rc_field_check.comp should build: %s", err);
    if (!prog)
        return test_finish("test_rc_field_glsl");

    /* a failing compile passes the driver's log through (the #error text), and a missing
     * source says which */
    GLuint bad = rc_shader_program(NULL, NULL, "rc_field_check.comp", "#error probe_4711\n", err,
                                   sizeof err);
    CHECK(bad == 0 && strstr(err, "rc_field_check.comp does not compile") &&
              strstr(err, "probe_4711"),
          "a compile error's message should carry the file and the log, got: %s", err);
    bad = rc_shader_program(NULL, NULL, "no_such.comp", "", err, sizeof err);
    CHECK(bad == 0 && strstr(err, "no_such.comp"), "a missing shader should be named, got: %s",
          err);

    run(0);
    run(1);
    glDeleteProgram(prog);
    glctx_destroy(ctx);
    return test_finish("test_rc_field_glsl");
}
