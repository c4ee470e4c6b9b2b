/* nodeset.c: the node set the renderers draw (nodeset.h), built from a frame or a node file.
 *
 * Invariants kept by every mutator: count <= capacity, bounds_min/max enclose every node's
 * support ball B(p_i, R_i) (all zero for an empty scene) and attr_min/max bracket every
 * attribute. The node-file loader is strict: a line is either blank, a
 * comment, the one optional header line, or 3 to 5 finite numbers; anything else is an
 * error that names FILE:LINE, and a failed load leaves the scene empty (never half-loaded
 * with wrong defaults).
 */
#include "nodeset.h"

#include "field_spec.h"

#include "xalloc.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

rc_scene *rc_scene_create(void)
{
    rc_scene *s = xcalloc(1, sizeof *s);
    s->threshold = 0.5f;
    s->field = RC_FIELD_BOUNDED;
    return s;
}

void rc_scene_destroy(rc_scene *s)
{
    if (!s)
        return;
    free(s->nodes);
    free(s);
}

void rc_scene_clear(rc_scene *s)
{
    s->count = 0;
    rc_scene_update_bounds(s);
}

static void scene_reserve(rc_scene *s, uint32_t n)
{
    if (n <= s->capacity)
        return;
    uint32_t cap = s->capacity ? s->capacity : 64;
    while (cap < n)
        cap = cap > UINT32_MAX / 2 ? UINT32_MAX : cap * 2;
    s->nodes = xrealloc_array(s->nodes, cap, sizeof *s->nodes);
    s->capacity = cap;
}

static void scene_grow_bounds(rc_scene *s, const rc_node *n, int first)
{
    const float p[3] = {n->x, n->y, n->z};
    for (int k = 0; k < 3; k++) {
        float lo = p[k] - n->r, hi = p[k] + n->r;
        if (first || lo < s->bounds_min[k])
            s->bounds_min[k] = lo;
        if (first || hi > s->bounds_max[k])
            s->bounds_max[k] = hi;
    }
    if (first || n->attr < s->attr_min)
        s->attr_min = n->attr;
    if (first || n->attr > s->attr_max)
        s->attr_max = n->attr;
}

void rc_scene_update_bounds(rc_scene *s)
{
    for (int k = 0; k < 3; k++)
        s->bounds_min[k] = s->bounds_max[k] = 0.0f;
    s->attr_min = s->attr_max = 0.0f;
    for (uint32_t i = 0; i < s->count; i++)
        scene_grow_bounds(s, &s->nodes[i], i == 0);
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
}

void rc_scene_add(rc_scene *s, float x, float y, float z, float r, float strength, float attr)
{
    scene_reserve(s, s->count + 1);
    rc_node *n = &s->nodes[s->count];
    *n = (rc_node){.x = x, .y = y, .z = z, .r = r, .s = strength, .attr = attr};
    scene_grow_bounds(s, n, s->count == 0);
    s->count++;
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
}

void rc_scene_from_frame(rc_scene *s, const frame *f)
{
    uint32_t n = f->hdr.node_count;
    int has_attr = (f->hdr.flags & FRAME_FLAG_ATTR) != 0;
    scene_reserve(s, n);
    for (uint32_t i = 0; i < n; i++) {
        const frame_node *fn = &f->nodes[i];
        s->nodes[i] = (rc_node){.x = fn->x,
                                .y = fn->y,
                                .z = fn->z,
                                .r = fn->r,
                                .s = f->hdr.strength,
                                .attr = has_attr ? f->attr[i] : 0.0f};
    }
    s->count = n;
    s->threshold = f->hdr.threshold;
    rc_scene_update_bounds(s);
    int has_domain = 0;
    for (int k = 0; k < 3; k++)
        if (f->hdr.bounds_max[k] > f->hdr.bounds_min[k])
            has_domain = 1;
    if (has_domain)
        for (int k = 0; k < 3; k++) {
            s->domain_min[k] = f->hdr.bounds_min[k];
            s->domain_max[k] = f->hdr.bounds_max[k];
        }
}

double rc_iso_radius(double R, double s, double T)
{
    return fs_iso_radius(R, s, T);
}

double rc_node_ball_radius(const rc_scene *s, const rc_node *n)
{
    if (s->field == RC_FIELD_CLASSIC)
        return n->r;
    return rc_iso_radius(n->r, n->s, s->threshold);
}

/* ---- node files ---- */

static int load_fail(char *err, size_t errlen, const char *path, int line, const char *fmt, ...)
{
    if (err && errlen) {
        int k = line > 0 ? snprintf(err, errlen, "%s:%d: ", path, line)
                         : snprintf(err, errlen, "%s: ", path);
        if (k >= 0 && (size_t)k < errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(err + k, errlen - (size_t)k, fmt, ap);
            va_end(ap);
        }
    }
    return -EINVAL;
}

/* Parses one finite number, skipping surrounding blanks; *end gets the rest. */
static int parse_num(const char *p, double *v, const char **end)
{
    while (*p == ' ' || *p == '\t')
        p++;
    char *e;
    errno = 0;
    double x = strtod(p, &e);
    if (e == p || errno == ERANGE || !isfinite(x))
        return -1;
    while (*e == ' ' || *e == '\t')
        e++;
    *v = x;
    *end = e;
    return 0;
}

typedef struct load_defaults {
    double threshold, radius, strength; /* < 0: not given */
    int field;                          /* -1: not given */
} load_defaults;

/* A header is a comment whose first word is key=value with a known key. Returns 1 when the
 * line is a header (parsed into d), 0 when it is a plain comment, -1 on a bad header. */
static int parse_header(const char *line, load_defaults *d, char *what, size_t whatlen)
{
    const char *p = line + 1;
    static const char *keys[] = {"threshold=", "radius=", "strength=", "field="};
    while (*p == ' ' || *p == '\t')
        p++;
    int known = 0;
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        if (strncmp(p, keys[k], strlen(keys[k])) == 0)
            known = 1;
    if (!known)
        return 0;
    char buf[512];
    snprintf(buf, sizeof buf, "%s", p);
    char *save = NULL;
    for (char *tok = strtok_r(buf, " \t\r\n", &save); tok; tok = strtok_r(NULL, " \t\r\n", &save)) {
        char *eq = strchr(tok, '=');
        if (!eq) {
            snprintf(what, whatlen, "header word '%s' is not key=value", tok);
            return -1;
        }
        *eq = '\0';
        const char *key = tok, *val = eq + 1;
        if (strcmp(key, "field") == 0) {
            if (strcmp(val, "bounded") == 0)
                d->field = RC_FIELD_BOUNDED;
            else if (strcmp(val, "classic") == 0)
                d->field = RC_FIELD_CLASSIC;
            else {
                snprintf(what, whatlen, "field must be bounded or classic, got '%s'", val);
                return -1;
            }
            continue;
        }
        double *dst = strcmp(key, "threshold") == 0  ? &d->threshold
                      : strcmp(key, "radius") == 0   ? &d->radius
                      : strcmp(key, "strength") == 0 ? &d->strength
                                                     : NULL;
        if (!dst) {
            snprintf(what, whatlen, "unknown header key '%s'", key);
            return -1;
        }
        const char *end;
        double v;
        if (parse_num(val, &v, &end) != 0 || *end != '\0' || !(v > 0.0)) {
            snprintf(what, whatlen, "%s must be a positive number, got '%s'", key, val);
            return -1;
        }
        *dst = v;
    }
    return 1;
}

int rc_scene_load_nodes(rc_scene *s, const char *path, float threshold, float radius, char *err,
                        size_t errlen)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        int e = errno;
        load_fail(err, errlen, path, 0, "%s", strerror(e));
        return e ? -e : -EIO;
    }
    rc_scene_clear(s);
    load_defaults hdr = {-1.0, -1.0, -1.0, -1};
    int rc = 0, lineno = 0, seen_header = 0;
    char line[4096];
    char what[256];
    /* Nodes are parsed with the raw per-line values; defaults are applied at the end, once
     * the header (which may follow a few comments) is known. -1 marks "not on the line". */
    while (fgets(line, sizeof line, fp)) {
        lineno++;
        size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n' && !feof(fp)) {
            rc =
                load_fail(err, errlen, path, lineno, "line longer than %zu bytes", sizeof line - 2);
            break;
        }
        const char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\0' || *p == '\n' || *p == '\r')
            continue;
        if (*p == '#') {
            int h = parse_header(p, &hdr, what, sizeof what);
            if (h < 0) {
                rc = load_fail(err, errlen, path, lineno, "%s", what);
                break;
            }
            if (h > 0) {
                if (seen_header || s->count > 0) {
                    rc = load_fail(err, errlen, path, lineno,
                                   seen_header ? "second header line"
                                               : "header line after the first node");
                    break;
                }
                seen_header = 1;
            }
            continue;
        }
        double v[5] = {0, 0, 0, -1.0, -1.0};
        int nv = 0;
        const char *q = p;
        for (;;) {
            const char *end;
            if (nv == 5) {
                rc = load_fail(err, errlen, path, lineno,
                               "more than 5 fields (x,y,z,radius,strength)");
                break;
            }
            if (parse_num(q, &v[nv], &end) != 0) {
                rc =
                    load_fail(err, errlen, path, lineno, "field %d is not a finite number", nv + 1);
                break;
            }
            nv++;
            if (*end == ',') {
                q = end + 1;
                continue;
            }
            if (*end == '\0' || *end == '\n' || *end == '\r' || *end == '#')
                break;
            rc = load_fail(err, errlen, path, lineno, "unexpected '%c' after field %d", *end, nv);
            break;
        }
        if (rc)
            break;
        if (nv < 3) {
            rc = load_fail(err, errlen, path, lineno, "need at least x,y,z (got %d field%s)", nv,
                           nv == 1 ? "" : "s");
            break;
        }
        if (nv >= 4 && !(v[3] > 0.0)) {
            rc = load_fail(err, errlen, path, lineno, "radius must be > 0, got %g", v[3]);
            break;
        }
        if (nv >= 5 && !(v[4] > 0.0)) {
            rc = load_fail(err, errlen, path, lineno, "strength must be > 0, got %g", v[4]);
            break;
        }
        if (s->count == FRAME_MAX_NODES) {
            rc = load_fail(err, errlen, path, lineno, "more than %u nodes", FRAME_MAX_NODES);
            break;
        }
        rc_scene_add(s, (float)v[0], (float)v[1], (float)v[2], (float)v[3], (float)v[4], 0.0f);
    }
    if (!rc && ferror(fp))
        rc = load_fail(err, errlen, path, lineno, "read error");
    fclose(fp);
    if (rc) {
        rc_scene_clear(s);
        return rc;
    }
    /* The caller's values override the header's; the header overrides the built-in 1. */
    double R = radius >= 0.0f ? radius : hdr.radius > 0.0 ? hdr.radius : 1.0;
    double S = hdr.strength > 0.0 ? hdr.strength : 1.0;
    if (threshold >= 0.0f)
        s->threshold = threshold;
    else if (hdr.threshold > 0.0)
        s->threshold = (float)hdr.threshold;
    if (hdr.field >= 0)
        s->field = (rc_field)hdr.field;
    if (!(R > 0.0)) {
        rc_scene_clear(s);
        return load_fail(err, errlen, path, 0, "radius must be > 0, got %g", R);
    }
    for (uint32_t i = 0; i < s->count; i++) {
        rc_node *n = &s->nodes[i];
        if (n->r < 0.0f)
            n->r = (float)R;
        if (n->s < 0.0f)
            n->s = (float)S;
    }
    if (!(s->threshold > 0.0f)) {
        rc_scene_clear(s);
        return load_fail(err, errlen, path, 0, "threshold must be > 0, got %g", s->threshold);
    }
    rc_scene_update_bounds(s);
    return 0;
}
