/* nodefile_ply.c: PLY node files (nodefile.h), as blobcast-ring export writes them and as
 * point-cloud tools do: ASCII, binary_little_endian or binary_big_endian 1.0.
 *
 * The vertex element's x, y, z (required) and radius, strength (optional) become nodes;
 * every other scalar property is an array under the name nf_name_map gives it (vx, vy, vz
 * together are velocity), list properties are read past. Elements before the vertex element are
 * skipped (in binary only when their size is fixed: a list there is an error, since its length is
 * known only by reading it); elements after it are ignored. Comments "threshold T radius R
 * strength S" and "... time t" (the exporter's) give the frame's parameters.
 */
#include "nodefile_internal.h"

#include "xalloc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PLY_MAX_PROPS 64
#define PLY_MAX_ELEMS 16

enum { PLY_ASCII, PLY_LE, PLY_BE };

typedef struct ply_prop {
    int type;      /* nf_scalar */
    int list_type; /* count type of a list property, NF_T_NONE otherwise */
    char name[64];
    nf_column col; /* the vertex element's: what the property becomes (nf_bind_columns) */
} ply_prop;

typedef struct ply_elem {
    char name[32];
    uint64_t count;
    int nprops;
    ply_prop props[PLY_MAX_PROPS];
} ply_elem;

static int ply_type(const char *s)
{
    static const struct {
        const char *name;
        int type;
    } t[] = {
        {"char", NF_T_I8},   {"int8", NF_T_I8},     {"uchar", NF_T_U8},   {"uint8", NF_T_U8},
        {"short", NF_T_I16}, {"int16", NF_T_I16},   {"ushort", NF_T_U16}, {"uint16", NF_T_U16},
        {"int", NF_T_I32},   {"int32", NF_T_I32},   {"uint", NF_T_U32},   {"uint32", NF_T_U32},
        {"float", NF_T_F32}, {"float32", NF_T_F32}, {"double", NF_T_F64}, {"float64", NF_T_F64}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(s, t[i].name) == 0)
            return t[i].type;
    return NF_T_NONE;
}

/* Next header line (without its end of line) into line; 0 or -1 at the end of input. */
static int header_line(const unsigned char **p, const unsigned char *end, char *line, size_t cap)
{
    if (*p >= end)
        return -1;
    const unsigned char *nl = memchr(*p, '\n', (size_t)(end - *p));
    if (!nl)
        return -1;
    size_t n = (size_t)(nl - *p);
    if (n >= cap)
        n = cap - 1;
    memcpy(line, *p, n);
    if (n && line[n - 1] == '\r')
        n--;
    line[n] = '\0';
    *p = nl + 1;
    return 0;
}

static int ply_node(nf_data *d, const nf_ctx *c, const ply_elem *v, const double *vals, uint64_t i,
                    long line)
{
    char what[192];
    float p[3] = {0, 0, 0}, r = -1.0f, s = -1.0f, av[PLY_MAX_PROPS];
    for (int k = 0; k < v->nprops; k++) {
        int role = v->props[k].col.role;
        if (role == NF_ROLE_IGNORE || v->props[k].list_type)
            continue;
        float f;
        if (role == NF_ROLE_ARRAY) {
            int rc = nf_array_value(c, line, v->props[k].name, (uint32_t)i, vals[k], &av[k]);
            if (rc)
                return rc;
            continue;
        }
        int kind = role == NF_ROLE_RADIUS     ? NF_RADIUS
                   : role == NF_ROLE_STRENGTH ? NF_STRENGTH
                                              : NF_COORD;
        if (nf_check_value(kind, nf_role_label(role), vals[k], &f, what, sizeof what) != 0)
            return line > 0 ? nf_fail(c, line, "%s", what)
                            : nf_fail(c, 0, "vertex %llu: %s", (unsigned long long)i, what);
        if (role <= NF_ROLE_Z)
            p[role - NF_ROLE_X] = f;
        else if (role == NF_ROLE_RADIUS)
            r = f;
        else if (role == NF_ROLE_STRENGTH)
            s = f;
    }
    if (nf_push(d, c, p, r, s) != 0)
        return nf_fail(c, 0, "more than %u nodes", c->max_nodes);
    for (int k = 0; k < v->nprops; k++)
        if (v->props[k].col.role == NF_ROLE_ARRAY && !v->props[k].list_type) {
            nf_array *ar = &d->arrays[v->props[k].col.array];
            ar->v[(size_t)(d->count - 1) * ar->components + (uint32_t)v->props[k].col.comp] = av[k];
        }
    return 0;
}

/* The header as read: the elements in order, the body's format, and the header's line count
 * (an ASCII body's error lines count on from it). */
typedef struct ply_header {
    ply_elem *el;
    int nel;
    int format;
    long ln;
} ply_header;

static int ply_format_line(const nf_ctx *c, ply_header *h, const char *a1, const char *a2)
{
    if (!a1 || !a2 || strcmp(a2, "1.0") != 0)
        return nf_fail(c, h->ln, "unsupported PLY format line");
    h->format = strcmp(a1, "ascii") == 0                  ? PLY_ASCII
                : strcmp(a1, "binary_little_endian") == 0 ? PLY_LE
                : strcmp(a1, "binary_big_endian") == 0    ? PLY_BE
                                                          : -1;
    if (h->format < 0)
        return nf_fail(c, h->ln, "unknown PLY format '%s'", a1);
    return 0;
}

static int ply_element_line(const nf_ctx *c, ply_header *h, const char *a1, const char *a2)
{
    double n;
    if (!a1 || !a2 || nf_parse_number(a2, &n) != 0 || !(n >= 0 && n < 1e15) ||
        h->nel == PLY_MAX_ELEMS)
        return nf_fail(c, h->ln, "bad element line");
    snprintf(h->el[h->nel].name, sizeof h->el[h->nel].name, "%s", a1);
    h->el[h->nel].count = (uint64_t)n;
    h->nel++;
    return 0;
}

/* A property of the latest element; a list's item type and name follow in *save. */
static int ply_property_line(const nf_ctx *c, ply_header *h, const char *a1, const char *a2,
                             char **save)
{
    if (h->nel == 0 || !a1 || !a2 || h->el[h->nel - 1].nprops == PLY_MAX_PROPS)
        return nf_fail(c, h->ln, "bad property line");
    ply_elem *e = &h->el[h->nel - 1];
    ply_prop pr = {0};
    if (strcmp(a1, "list") == 0) {
        char *a3 = strtok_r(NULL, " \t", save), *a4 = strtok_r(NULL, " \t", save);
        pr.list_type = ply_type(a2);
        pr.type = a3 ? ply_type(a3) : NF_T_NONE;
        snprintf(pr.name, sizeof pr.name, "%s", a4 ? a4 : "");
        /* a float count cannot say how many items follow */
        if (!pr.list_type || !pr.type || !a4 || pr.list_type == NF_T_F32 ||
            pr.list_type == NF_T_F64)
            return nf_fail(c, h->ln, "bad list property");
    } else {
        pr.type = ply_type(a1);
        if (!pr.type)
            return nf_fail(c, h->ln, "unknown property type '%s'", a1);
        snprintf(pr.name, sizeof pr.name, "%s", a2);
    }
    e->props[e->nprops++] = pr;
    return 0;
}

/* Reads the header through end_header, leaving *p at the body. */
static int ply_read_header(nf_data *d, const nf_ctx *c, const unsigned char **p,
                           const unsigned char *end, ply_header *h)
{
    char line[1024];
    for (;;) {
        if (header_line(p, end, line, sizeof line) != 0)
            return nf_fail(c, 0, "the PLY header has no end_header");
        h->ln++;
        char *save = NULL, *w = strtok_r(line, " \t", &save);
        if (h->ln == 1) {
            if (!w || strcmp(w, "ply") != 0)
                return nf_fail(c, 1, "not a PLY file");
            continue;
        }
        if (!w)
            continue;
        if (strcmp(w, "end_header") == 0)
            break;
        if (strcmp(w, "comment") == 0 || strcmp(w, "obj_info") == 0) {
            const char *rest = save ? save : "";
            nf_scan_keywords(d, rest, strlen(rest));
            continue;
        }
        char *a1 = strtok_r(NULL, " \t", &save), *a2 = strtok_r(NULL, " \t", &save);
        int rc;
        if (strcmp(w, "format") == 0)
            rc = ply_format_line(c, h, a1, a2);
        else if (strcmp(w, "element") == 0)
            rc = ply_element_line(c, h, a1, a2);
        else if (strcmp(w, "property") == 0)
            rc = ply_property_line(c, h, a1, a2, &save);
        else
            rc = nf_fail(c, h->ln, "unknown PLY header keyword '%s'", w);
        if (rc)
            return rc;
    }
    if (h->format < 0)
        return nf_fail(c, 0, "the PLY header has no format line");
    return 0;
}

/* Finds the vertex element (*vi) and checks its properties and size; sets d's has_* flags. */
static int ply_vertex_element(nf_data *d, const nf_ctx *c, ply_header *h, int *vi)
{
    *vi = -1;
    for (int i = 0; i < h->nel && *vi < 0; i++)
        if (strcmp(h->el[i].name, "vertex") == 0)
            *vi = i;
    if (*vi < 0)
        return nf_fail(c, 0, "no vertex element");
    ply_elem *v = &h->el[*vi];
    const char *names[PLY_MAX_PROPS];
    for (int k = 0; k < v->nprops; k++) {
        names[k] = v->props[k].list_type ? "" : v->props[k].name;
        if (v->props[k].list_type)
            nf_ignore(d, v->props[k].name, "a list");
    }
    nf_column cols[PLY_MAX_PROPS];
    int rc = nf_bind_columns(d, c, 0, names, v->nprops, 0, cols);
    if (rc)
        return rc;
    for (int k = 0; k < v->nprops; k++)
        v->props[k].col = cols[k];
    if (v->count > c->max_nodes)
        return nf_fail(c, 0, "%llu vertices: more than %u nodes", (unsigned long long)v->count,
                       c->max_nodes);
    for (int k = 0; k < v->nprops; k++) {
        d->has_radius |= v->props[k].col.role == NF_ROLE_RADIUS;
        d->has_strength |= v->props[k].col.role == NF_ROLE_STRENGTH;
    }
    return 0;
}

/* 1 when v is a value of the declared scalar type: integer types hold whole numbers in
 * their range (a uchar of 300 or 1.5 is a broken file, not a value to convert). */
static int ply_value_fits(int type, double v)
{
    static const struct {
        int type;
        double lo, hi;
    } lim[] = {{NF_T_I8, -128.0, 127.0},
               {NF_T_U8, 0.0, 255.0},
               {NF_T_I16, -32768.0, 32767.0},
               {NF_T_U16, 0.0, 65535.0},
               {NF_T_I32, -2147483648.0, 2147483647.0},
               {NF_T_U32, 0.0, 4294967295.0},
               {NF_T_I64, -9223372036854775808.0, 9223372036854775807.0},
               {NF_T_U64, 0.0, 18446744073709551615.0}};
    for (size_t i = 0; i < sizeof lim / sizeof lim[0]; i++)
        if (lim[i].type == type)
            return v >= lim[i].lo && v <= lim[i].hi && v == floor(v);
    return 1; /* float, double: checked as values later */
}

static const char *ply_type_name(int type)
{
    static const char *names[] = {"?",    "char",  "uchar",  "short", "ushort", "int",
                                  "uint", "int64", "uint64", "float", "double"};
    return type >= 0 && type <= NF_T_F64 ? names[type] : "?";
}

/* One ASCII vertex line (row, file line ln) into vals; a list keeps only its last item. */
static int ply_ascii_row(const nf_ctx *c, const ply_elem *v, char *row, long ln, double *vals)
{
    char *save = NULL, *tok = strtok_r(row, " \t\r", &save);
    for (int k = 0; k < v->nprops; k++) {
        int count = 1;
        if (v->props[k].list_type) {
            double cnt;
            if (!tok || nf_parse_number(tok, &cnt) != 0 || !(cnt >= 0 && cnt <= 1e6))
                return nf_fail(c, ln, "bad list count");
            count = (int)cnt;
            tok = strtok_r(NULL, " \t\r", &save);
        }
        for (int m = 0; m < count; m++) {
            if (!tok || nf_parse_number(tok, &vals[k]) != 0)
                return nf_fail(c, ln, "expected %d value%s per vertex", v->nprops,
                               v->nprops == 1 ? "" : "s");
            if (!ply_value_fits(v->props[k].type, vals[k]))
                return nf_fail(c, ln, "property %d: '%.40s' is not a %s", k + 1, tok,
                               ply_type_name(v->props[k].type));
            tok = strtok_r(NULL, " \t\r", &save);
        }
    }
    if (tok)
        return nf_fail(c, ln, "more values than the vertex element's properties");
    return 0;
}

/* ASCII body from p: the lines of earlier elements are skipped, then one line per vertex. */
static int ply_read_ascii(nf_data *d, const nf_ctx *c, const ply_header *h, int vi,
                          const unsigned char *p, const unsigned char *end)
{
    const ply_elem *v = &h->el[vi];
    double vals[PLY_MAX_PROPS];
    long ln = h->ln;
    uint64_t skip = 0;
    for (int i = 0; i < vi; i++)
        skip += h->el[i].count;
    char *row = xmalloc(65536);
    int rc = 0;
    for (uint64_t i = 0; i < skip + v->count && !rc && !nf_stopped(c, i + 1, &rc); i++) {
        const unsigned char *nl = p < end ? memchr(p, '\n', (size_t)(end - p)) : NULL;
        const unsigned char *e = nl ? nl : end;
        ln++;
        if (p >= end) {
            rc = nf_fail(c, 0, "the file ends after %llu of %llu vertices",
                         (unsigned long long)(i < skip ? 0 : i - skip),
                         (unsigned long long)v->count);
            break;
        }
        size_t n = (size_t)(e - p);
        if (n >= 65536) {
            rc = nf_fail(c, ln, "line longer than 65535 bytes");
            break;
        }
        if (memchr(p, '\0', n)) {
            rc = nf_fail(c, ln, "a NUL byte in the line");
            break;
        }
        memcpy(row, p, n);
        row[n] = '\0';
        p = nl ? nl + 1 : end;
        if (i < skip)
            continue;
        rc = ply_ascii_row(c, v, row, ln, vals);
        if (!rc)
            rc = ply_node(d, c, v, vals, i - skip, ln);
    }
    free(row);
    return rc;
}

/* Steps *p past the binary elements before the vertex element (vi), whose rows must have a
 * fixed size. */
static int ply_skip_binary(const nf_ctx *c, const ply_header *h, int vi, const unsigned char **p,
                           const unsigned char *end)
{
    for (int i = 0; i < vi; i++) {
        const ply_elem *e = &h->el[i];
        size_t stride = 0;
        for (int k = 0; k < e->nprops; k++) {
            if (e->props[k].list_type)
                return nf_fail(c, 0, "element '%s' before the vertices has a list property",
                               e->name);
            stride += (size_t)nf_scalar_size(e->props[k].type);
        }
        if (stride && e->count > (uint64_t)(end - *p) / stride)
            return nf_fail(c, 0, "the file ends inside element '%s'", e->name);
        *p += stride * e->count;
    }
    return 0;
}

/* Binary vertex i at *p into vals, *p moved past it; list properties are read past. */
static int ply_binary_vertex(const nf_ctx *c, const ply_elem *v, int be, uint64_t i,
                             const unsigned char **p, const unsigned char *end, double *vals)
{
    for (int k = 0; k < v->nprops; k++) {
        const ply_prop *pr = &v->props[k];
        uint64_t count = 1;
        if (pr->list_type) {
            int ls = nf_scalar_size(pr->list_type);
            if ((size_t)(end - *p) < (size_t)ls)
                return nf_fail(c, 0, "the file ends after %llu of %llu vertices",
                               (unsigned long long)i, (unsigned long long)v->count);
            double cnt = nf_read_scalar(*p, pr->list_type, be);
            *p += ls;
            if (!(cnt >= 0))
                cnt = 0;
            count = (uint64_t)cnt;
        }
        size_t sz = (size_t)nf_scalar_size(pr->type);
        if (count > (uint64_t)(end - *p) / sz)
            return nf_fail(c, 0, "the file ends after %llu of %llu vertices", (unsigned long long)i,
                           (unsigned long long)v->count);
        if (!pr->list_type)
            vals[k] = nf_read_scalar(*p, pr->type, be);
        *p += sz * count;
    }
    return 0;
}

static int ply_read_binary(nf_data *d, const nf_ctx *c, const ply_header *h, int vi,
                           const unsigned char *p, const unsigned char *end)
{
    const ply_elem *v = &h->el[vi];
    int be = h->format == PLY_BE;
    double vals[PLY_MAX_PROPS];
    int rc = ply_skip_binary(c, h, vi, &p, end);
    for (uint64_t i = 0; i < v->count && !rc && !nf_stopped(c, i + 1, &rc); i++) {
        rc = ply_binary_vertex(c, v, be, i, &p, end, vals);
        if (!rc)
            rc = ply_node(d, c, v, vals, i, 0);
    }
    return rc;
}

int nf_parse_ply(nf_data *d, const nf_ctx *c, const unsigned char *buf, size_t len)
{
    const unsigned char *p = buf, *end = buf + len;
    ply_header h = {xcalloc(PLY_MAX_ELEMS, sizeof *h.el), 0, -1, 0};
    int vi = -1;
    int rc = ply_read_header(d, c, &p, end, &h);
    if (!rc)
        rc = ply_vertex_element(d, c, &h, &vi);
    if (!rc)
        rc = h.format == PLY_ASCII ? ply_read_ascii(d, c, &h, vi, p, end)
                                   : ply_read_binary(d, c, &h, vi, p, end);
    free(h.el);
    if (!rc)
        d->frames = 1;
    return rc;
}
