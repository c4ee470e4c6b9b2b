/* rc_shader.c: the ray caster's GLSL programs from the sources embedded at build time
 * (rc_internal.h).
 *
 * Includes. A line `#include "name"` in an embedded source is replaced by that embedded
 * source (GLSL has no includes of its own), so the field math lives once, in
 * shaders/field.glsl, for every stage. Each included text is framed by `#line` directives
 * with its own source-string number, so a compile log's "N:LINE" points into the right
 * file: N is the position of the file in the "sources:" list the error message carries.
 *
 * Errors. A failed compile or link returns 0 and puts the driver's whole log (as much as
 * errlen holds) behind a one-line prefix into err: the caller passes it through.
 */
#include "rc_internal.h"

#include "gl.h"
#include "xalloc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *rc_shader_source(const char *name); /* generated: rc_shaders.c */

#define RC_MAX_SOURCES 8

typedef struct rc_src {
    char *text;
    size_t len, cap;
    char names[RC_MAX_SOURCES][64];
    int count;
} rc_src;

static void src_put(rc_src *s, const char *p, size_t n)
{
    if (s->len + n + 1 > s->cap) {
        s->cap = (s->len + n + 1) * 2;
        s->text = xrealloc(s->text, s->cap);
    }
    memcpy(s->text + s->len, p, n);
    s->len += n;
    s->text[s->len] = 0;
}

static void src_printf(rc_src *s, const char *fmt, int a, int b)
{
    char line[64];
    int n = snprintf(line, sizeof line, fmt, a, b);
    src_put(s, line, (size_t)n);
}

/* Appends the embedded file name with its includes expanded (one level deep: included
 * files include nothing). Returns 0 or -1 with the reason in err. */
static int src_expand(rc_src *s, const char *name, int depth, char *err, size_t errlen)
{
    const char *body = rc_shader_source(name);
    if (!body || s->count == RC_MAX_SOURCES || depth > 1) {
        snprintf(err, errlen, "raycast: shader %s %s", name,
                 !body ? "is not embedded" : "nests includes too deep");
        return -1;
    }
    int id = s->count;
    snprintf(s->names[s->count++], sizeof s->names[0], "%s", name);
    src_printf(s, "#line %d %d\n", 1, id);
    int line = 1;
    for (const char *p = body; *p;) {
        size_t n = strcspn(p, "\n");
        const char *inc = "#include \"";
        if (!strncmp(p, inc, strlen(inc))) {
            char file[64];
            const char *q = p + strlen(inc);
            size_t fl = strcspn(q, "\"\n");
            if (fl >= sizeof file || q[fl] != '"') {
                snprintf(err, errlen, "raycast: %s:%d: bad #include", name, line);
                return -1;
            }
            memcpy(file, q, fl);
            file[fl] = 0;
            if (src_expand(s, file, depth + 1, err, errlen) < 0)
                return -1;
            src_printf(s, "#line %d %d\n", line + 1, id);
        } else {
            src_put(s, p, n);
            src_put(s, "\n", 1);
        }
        p += n;
        if (*p == '\n')
            p++;
        line++;
    }
    return 0;
}

/* "what: log" into err, the log's newlines kept, cut at errlen. */
static void log_err(char *err, size_t errlen, const char *what, const rc_src *s, const char *log)
{
    char names[256] = "";
    for (int i = 0; i < s->count; i++) {
        size_t l = strlen(names);
        snprintf(names + l, sizeof names - l, "%s%d %s", i ? ", " : "", i, s->names[i]);
    }
    snprintf(err, errlen, "%s (sources: %s):\n%s", what, names, log);
    size_t l = strlen(err);
    while (l && (err[l - 1] == '\n' || err[l - 1] == ' '))
        err[--l] = 0;
}

static GLuint compile(GLenum type, const char *defines, const char *file, char *err, size_t errlen)
{
    rc_src s = {0};
    if (src_expand(&s, file, 0, err, errlen) < 0) {
        free(s.text);
        return 0;
    }
    const char *src[3] = {"#version 450 core\n", defines, s.text};
    GLuint sh = glCreateShader(type);
    glShaderSource(sh, 3, src, NULL);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[8192] = "";
        glGetShaderInfoLog(sh, sizeof log, NULL, log);
        char what[128];
        snprintf(what, sizeof what, "raycast: %s does not compile", file);
        log_err(err, errlen, what, &s, log);
        glDeleteShader(sh);
        sh = 0;
    }
    free(s.text);
    return sh;
}

unsigned rc_shader_program(const char *vs, const char *fs, const char *cs, const char *defines,
                           char *err, size_t errlen)
{
    const char *files[3] = {vs, fs, cs};
    const GLenum types[3] = {GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER};
    GLuint sh[3] = {0, 0, 0};
    GLuint p = glCreateProgram();
    int ok = 1;
    for (int i = 0; i < 3 && ok; i++) {
        if (!files[i])
            continue;
        sh[i] = compile(types[i], defines, files[i], err, errlen);
        if (sh[i])
            glAttachShader(p, sh[i]);
        else
            ok = 0;
    }
    if (ok) {
        glLinkProgram(p);
        GLint linked = 0;
        glGetProgramiv(p, GL_LINK_STATUS, &linked);
        if (!linked) {
            char log[8192] = "";
            glGetProgramInfoLog(p, sizeof log, NULL, log);
            rc_src none = {0};
            char what[160];
            snprintf(what, sizeof what, "raycast: program %s%s%s does not link", vs ? vs : cs,
                     fs ? " + " : "", fs ? fs : "");
            log_err(err, errlen, what, &none, log);
            ok = 0;
        }
    }
    for (int i = 0; i < 3; i++)
        if (sh[i])
            glDeleteShader(sh[i]);
    if (!ok) {
        glDeleteProgram(p);
        return 0;
    }
    return p;
}
