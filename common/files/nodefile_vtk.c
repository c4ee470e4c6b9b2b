/* nodefile_vtk.c: legacy VTK node files (nodefile.h), ASCII or BINARY, as DualSPHysics'
 * PartVTK (POLYDATA with VERTICES), SPlisHSPlasH (UNSTRUCTURED_GRID with CELLS) and
 * blobcast-ring export --vtk write them.
 *
 * Layout: "# vtk DataFile Version V", a title line, ASCII or BINARY, "DATASET POLYDATA" or
 * "DATASET UNSTRUCTURED_GRID", then sections. POINTS n float|double are the node centres;
 * POINT_DATA arrays (SCALARS, VECTORS, NORMALS, TENSORS, FIELD arrays) named radius or
 * strength give those per node, every other one is an array under the name nf_name_map
 * gives it (Vel is velocity); every other section (cells, cell data, VTK 5's
 * OFFSETS/CONNECTIVITY, METADATA) is read past by its declared size.
 * Binary data is big-endian and follows its keyword line's newline. A dataset-level FIELD
 * array named TIME gives the frame's time; a title "blobcast ... threshold T radius R
 * strength S" the frame's parameters.
 */
#include "nodefile_internal.h"

#include "frame.h"
#include "xalloc.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct vtk_in {
    const unsigned char *p, *end;
    int binary;
} vtk_in;

/* The next blank-separated word into w (cap bytes); 0, or -1 at the end. */
static int word(vtk_in *in, char *w, size_t cap)
{
    while (in->p < in->end && isspace(*in->p))
        in->p++;
    if (in->p >= in->end)
        return -1;
    size_t n = 0;
    while (in->p < in->end && !isspace(*in->p)) {
        if (n + 1 < cap)
            w[n++] = (char)*in->p;
        in->p++;
    }
    w[n] = '\0';
    return 0;
}

/* Binary data starts after the newline that ends its keyword line. */
static void to_next_line(vtk_in *in)
{
    while (in->p < in->end && *in->p != '\n')
        in->p++;
    if (in->p < in->end)
        in->p++;
}

/* VTK 9's METADATA block (after an array or a section): up to its first empty line. */
static void skip_metadata(vtk_in *in)
{
    to_next_line(in);
    while (in->p < in->end) {
        const unsigned char *ls = in->p;
        to_next_line(in);
        int blank = 1;
        for (const unsigned char *q = ls; q < in->p; q++)
            blank &= isspace(*q) != 0;
        if (blank)
            break;
    }
}

/* VTK 9 may follow an array with a METADATA block. */
static void skip_array_metadata(vtk_in *in)
{
    char w[16];
    vtk_in save = *in;
    if (word(in, w, sizeof w) == 0 && strcmp(w, "METADATA") == 0)
        skip_metadata(in);
    else
        *in = save;
}

static int vtk_type(const char *s)
{
    static const struct {
        const char *name;
        int type;
    } t[] = {{"char", NF_T_I8},          {"unsigned_char", NF_T_U8},
             {"short", NF_T_I16},        {"unsigned_short", NF_T_U16},
             {"int", NF_T_I32},          {"unsigned_int", NF_T_U32},
             {"long", NF_T_I64},         {"unsigned_long", NF_T_U64},
             {"vtktypeint64", NF_T_I64}, {"vtktypeuint64", NF_T_U64},
             {"vtkidtype", NF_T_I64},    {"float", NF_T_F32},
             {"double", NF_T_F64}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcasecmp(s, t[i].name) == 0)
            return t[i].type;
    return NF_T_NONE;
}

/* Reads n values of type into out (NULL: read past them). 0, or -1 when the input ends or an
 * ASCII value is not a number. */
static int values(vtk_in *in, int type, uint64_t n, double *out)
{
    if (in->binary) {
        size_t sz = (size_t)nf_scalar_size(type);
        to_next_line(in);
        if (n > (uint64_t)(in->end - in->p) / sz)
            return -1;
        if (out)
            for (uint64_t i = 0; i < n; i++)
                out[i] = nf_read_scalar(in->p + i * sz, type, 1);
        in->p += n * sz;
        return 0;
    }
    char w[80];
    for (uint64_t i = 0; i < n; i++) {
        double v;
        if (word(in, w, sizeof w) != 0 || nf_parse_number(w, &v) != 0)
            return -1;
        if (out)
            out[i] = v;
    }
    return 0;
}

static int count_word(vtk_in *in, uint64_t *n, uint64_t max)
{
    char w[80];
    double v;
    if (word(in, w, sizeof w) != 0 || nf_parse_number(w, &v) != 0 || !(v >= 0) || v > (double)max ||
        v != floor(v))
        return -1;
    *n = (uint64_t)v;
    return 0;
}

#define VTK_MAX_COUNT 1e12

/* nodefile_internal.h; the VTK XML reader (nodefile_vtkxml.c) shares it. */
int nf_vtk_point_array(nf_data *d, const nf_ctx *c, const char *src, uint64_t ncomp,
                       const double *v)
{
    char name[NF_NAME_MAX], unit[NF_UNIT_MAX], what[192];
    int comp, role = nf_name_map(src, name, &comp, unit);
    if (role == NF_ROLE_RADIUS || role == NF_ROLE_STRENGTH) {
        if (ncomp != 1)
            return nf_fail(c, 0, "array '%s': %s has 1 component, this one %llu", src,
                           role == NF_ROLE_RADIUS ? "radius" : "strength",
                           (unsigned long long)ncomp);
        int kind = role == NF_ROLE_RADIUS ? NF_RADIUS : NF_STRENGTH;
        float *dst = role == NF_ROLE_RADIUS ? d->r : d->s;
        for (uint32_t i = 0; i < d->count; i++)
            if (nf_check_value(kind, src, v[i], &dst[i], what, sizeof what) != 0)
                return nf_fail(c, 0, "array '%s': node %u: %s", src, i, what);
        if (role == NF_ROLE_RADIUS)
            d->has_radius = 1;
        else
            d->has_strength = 1;
        return 0;
    }
    if (role != NF_ROLE_ARRAY) {
        nf_ignore(d, src, "a coordinate or frame name");
        return 0;
    }
    if (comp >= 0) { /* "Vel:0" as an array of its own: kept under its own name */
        char base[NF_NAME_MAX];
        memcpy(base, name, sizeof base);
        snprintf(name, sizeof name, "%.20s:%d", base, comp % 10);
    }
    int a = nf_array_add(d, c, name, unit, src, (uint32_t)ncomp);
    if (a < -1)
        return a;
    if (a < 0)
        return 0;
    float *dst = d->arrays[a].v;
    for (uint64_t i = 0; i < ncomp * d->count; i++) {
        int rc = nf_array_value(c, 0, src, (uint32_t)(i / ncomp), v[i], &dst[i]);
        if (rc)
            return rc;
    }
    return 0;
}

/* Reads past n strings of a string array (VTK's vtkStringArray: "name ncomp ntuples string").
 * ASCII: the rest of the header line, then one string a line (VTK percent-encodes blanks, so
 * an empty string is an empty line). Binary: each string is its length, big-endian, in 1, 2,
 * 4 or 8 bytes (the top two bits of the first: 11, 10, 01, 00) with those bits masked off,
 * then its bytes. 0, or -1 when the input ends first. */
static int skip_strings(vtk_in *in, uint64_t n)
{
    to_next_line(in);
    for (uint64_t i = 0; i < n; i++) {
        if (in->p >= in->end)
            return -1;
        if (!in->binary) {
            to_next_line(in);
            continue;
        }
        static const size_t width[4] = {8, 4, 2, 1};
        size_t w = width[*in->p >> 6];
        if ((size_t)(in->end - in->p) < w)
            return -1;
        uint64_t len = *in->p & 0x3f;
        for (size_t k = 1; k < w; k++)
            len = len << 8 | in->p[k];
        in->p += w;
        if (len > (uint64_t)(in->end - in->p))
            return -1;
        in->p += len;
    }
    return 0;
}

/* A FIELD block: narrays of "name ncomp ntuples type" + data. point_n > 0 inside POINT_DATA. */
static int field_block(vtk_in *in, nf_data *d, const nf_ctx *c, uint64_t point_n)
{
    char w[256];
    uint64_t narr;
    if (word(in, w, sizeof w) != 0 || count_word(in, &narr, 4096) != 0)
        return nf_fail(c, 0, "bad FIELD line");
    for (uint64_t a = 0; a < narr; a++) {
        char name[256], tname[64];
        uint64_t ncomp, ntup;
        if (word(in, name, sizeof name) != 0 || count_word(in, &ncomp, 64) != 0 ||
            count_word(in, &ntup, (uint64_t)VTK_MAX_COUNT) != 0 ||
            word(in, tname, sizeof tname) != 0)
            return nf_fail(c, 0, "bad FIELD array header");
        int type = vtk_type(tname);
        int strings = strcasecmp(tname, "string") == 0 || strcasecmp(tname, "utf8_string") == 0;
        if (strings) {
            if (ncomp * ntup > (uint64_t)VTK_MAX_COUNT || skip_strings(in, ncomp * ntup) != 0)
                return nf_fail(c, 0, "FIELD array '%s': the file ends inside its data", name);
            if (point_n)
                nf_ignore(d, name, "not numbers");
            skip_array_metadata(in);
            continue;
        }
        if (!type)
            return nf_fail(c, 0, "FIELD array '%s': unknown type '%s'", name, tname);
        int is_time = !point_n && strcasecmp(name, "TIME") == 0 && ncomp == 1 && ntup >= 1;
        if (point_n && ntup != point_n)
            return nf_fail(c, 0, "array '%s': %llu values, POINTS has %llu", name,
                           (unsigned long long)ntup, (unsigned long long)point_n);
        double *buf = NULL;
        if (point_n && ncomp <= FRAME_ARRAY_MAX_COMPONENTS)
            buf = xmalloc_array(ntup ? ncomp * ntup : 1, sizeof *buf);
        else if (point_n)
            nf_ignore(d, name, "more than 9 components");
        else if (is_time)
            buf = xmalloc_array(ntup, sizeof *buf);
        if (ncomp * ntup > (uint64_t)VTK_MAX_COUNT || values(in, type, ncomp * ntup, buf) != 0) {
            free(buf);
            return nf_fail(c, 0, "FIELD array '%s': the file ends inside its data", name);
        }
        int rc = 0;
        if (buf && is_time) {
            if (isfinite(buf[0])) {
                d->time = buf[0];
                d->has_time = 1;
            }
        } else if (buf) {
            rc = nf_vtk_point_array(d, c, name, ncomp, buf);
        }
        free(buf);
        if (rc)
            return rc;
        skip_array_metadata(in);
    }
    return 0;
}

/* Cells of polydata or an unstructured grid: "KEY n size" + size ints, or (version 5)
 * "KEY n m" + OFFSETS type + n values + CONNECTIVITY type + m values. */
static int cells(vtk_in *in, const nf_ctx *c, const char *key)
{
    uint64_t n, size;
    char w[64];
    if (count_word(in, &n, (uint64_t)VTK_MAX_COUNT) != 0 ||
        count_word(in, &size, (uint64_t)VTK_MAX_COUNT) != 0)
        return nf_fail(c, 0, "bad %s line", key);
    vtk_in save = *in;
    if (word(in, w, sizeof w) == 0 && strcmp(w, "OFFSETS") == 0) {
        if (word(in, w, sizeof w) != 0 || !vtk_type(w) || values(in, vtk_type(w), n, NULL) != 0)
            return nf_fail(c, 0, "%s: bad OFFSETS", key);
        if (word(in, w, sizeof w) != 0 || strcmp(w, "CONNECTIVITY") != 0 ||
            word(in, w, sizeof w) != 0 || !vtk_type(w) || values(in, vtk_type(w), size, NULL) != 0)
            return nf_fail(c, 0, "%s: bad CONNECTIVITY", key);
        return 0;
    }
    *in = save;
    if (values(in, NF_T_I32, size, NULL) != 0)
        return nf_fail(c, 0, "%s: the file ends inside its data", key);
    return 0;
}

/* The three header lines and the DATASET line; sets in->binary and leaves in at the first
 * section. */
static int vtk_header(vtk_in *in, nf_data *d, const nf_ctx *c)
{
    char line[512], w[256];
    const unsigned char *lines[3];
    for (int i = 0; i < 3; i++) {
        lines[i] = in->p;
        if (in->p >= in->end)
            return nf_fail(c, i + 1, "the VTK header is cut short");
        to_next_line(in);
    }
    size_t n0 = (size_t)(lines[1] - lines[0]);
    snprintf(line, sizeof line, "%.*s", (int)(n0 < sizeof line ? n0 : sizeof line - 1),
             (const char *)lines[0]);
    if (strncmp(line, "# vtk DataFile Version", 22) != 0)
        return nf_fail(c, 1, "not a legacy VTK file");
    size_t n1 = (size_t)(lines[2] - lines[1]);
    if (n1 >= 9 && memcmp(lines[1], "blobcast ", 9) == 0)
        nf_scan_keywords(d, (const char *)lines[1], n1);
    vtk_in h = {lines[2], in->end, 0};
    if (word(&h, w, sizeof w) != 0)
        return nf_fail(c, 3, "expected ASCII or BINARY");
    if (strcasecmp(w, "BINARY") == 0)
        in->binary = 1;
    else if (strcasecmp(w, "ASCII") != 0)
        return nf_fail(c, 3, "expected ASCII or BINARY, got '%s'", w);
    if (word(in, w, sizeof w) != 0 || strcmp(w, "DATASET") != 0 || word(in, w, sizeof w) != 0)
        return nf_fail(c, 4, "expected DATASET POLYDATA or DATASET UNSTRUCTURED_GRID");
    if (strcmp(w, "POLYDATA") != 0 && strcmp(w, "UNSTRUCTURED_GRID") != 0)
        return nf_fail(c, 4, "DATASET %s: only POLYDATA and UNSTRUCTURED_GRID hold particles", w);
    return 0;
}

/* "POINTS n float|double" + 3n coordinates: the nodes (only one such section). */
static int points_section(vtk_in *in, nf_data *d, const nf_ctx *c, int *have_points)
{
    uint64_t n;
    char t[64];
    if (*have_points || count_word(in, &n, c->max_nodes) != 0 || word(in, t, sizeof t) != 0)
        return nf_fail(c, 0,
                       *have_points ? "a second POINTS section"
                                    : "bad POINTS line (or more than the node limit)");
    int type = vtk_type(t);
    if (type != NF_T_F32 && type != NF_T_F64)
        return nf_fail(c, 0, "POINTS %s: expected float or double", t);
    double *v = xmalloc_array(n ? 3 * n : 1, sizeof *v);
    if (values(in, type, 3 * n, v) != 0) {
        free(v);
        return nf_fail(c, 0, "the file ends inside POINTS (%llu points)", (unsigned long long)n);
    }
    char what[192];
    static const char *labels[] = {"x", "y", "z"};
    for (uint64_t i = 0; i < n; i++) {
        float p[3];
        for (int k = 0; k < 3; k++)
            if (nf_check_value(NF_COORD, labels[k], v[3 * i + k], &p[k], what, sizeof what) != 0) {
                free(v);
                return nf_fail(c, 0, "point %llu: %s", (unsigned long long)i, what);
            }
        /* cannot fail: n is at most the node limit and there is one POINTS section */
        nf_push(d, c, p, -1.0f, -1.0f);
    }
    free(v);
    *have_points = 1;
    return 0;
}

/* "SCALARS name type [ncomp] [LOOKUP_TABLE lut]" + block_n tuples; a one-component array
 * named radius, strength or attr is kept when points (inside POINT_DATA). */
static int scalars_array(vtk_in *in, nf_data *d, const nf_ctx *c, int points, uint64_t block_n)
{
    char name[256], t[64], lut[256];
    if (word(in, name, sizeof name) != 0 || word(in, t, sizeof t) != 0)
        return nf_fail(c, 0, "bad SCALARS line");
    uint64_t ncomp = 1;
    vtk_in s2 = *in;
    char maybe[64];
    if (word(in, maybe, sizeof maybe) == 0 && strcmp(maybe, "LOOKUP_TABLE") != 0) {
        double v;
        if (nf_parse_number(maybe, &v) != 0 || !(v >= 1 && v <= 4))
            return nf_fail(c, 0, "SCALARS %s: bad component count", name);
        ncomp = (uint64_t)v;
        s2 = *in;
        if (word(in, maybe, sizeof maybe) != 0)
            return nf_fail(c, 0, "SCALARS %s: no LOOKUP_TABLE", name);
    }
    if (strcmp(maybe, "LOOKUP_TABLE") != 0) {
        /* LOOKUP_TABLE is optional in some writers' output */
        *in = s2;
    } else if (word(in, lut, sizeof lut) != 0) {
        return nf_fail(c, 0, "SCALARS %s: bad LOOKUP_TABLE", name);
    }
    int type = vtk_type(t);
    if (!type)
        return nf_fail(c, 0, "SCALARS %s: unknown type '%s'", name, t);
    double *v = points ? xmalloc_array(block_n ? ncomp * block_n : 1, sizeof *v) : NULL;
    if (ncomp * block_n > (uint64_t)VTK_MAX_COUNT || values(in, type, ncomp * block_n, v) != 0) {
        free(v);
        return nf_fail(c, 0, "SCALARS %s: the file ends inside its data", name);
    }
    if (!points)
        nf_ignore(d, name, "cell data");
    int rc = v ? nf_vtk_point_array(d, c, name, ncomp, v) : 0;
    free(v);
    return rc;
}

/* "VECTORS|NORMALS name type" (3 components) or "TENSORS name type" (9) + block_n tuples:
 * an array when points (inside POINT_DATA). */
static int vector_array(vtk_in *in, nf_data *d, const nf_ctx *c, const char *k, int points,
                        uint64_t block_n)
{
    char name[256], t[64];
    if (word(in, name, sizeof name) != 0 || word(in, t, sizeof t) != 0 || !vtk_type(t))
        return nf_fail(c, 0, "bad %s line", k);
    uint64_t ncomp = k[0] == 'T' ? 9 : 3;
    double *v = points ? xmalloc_array(block_n ? ncomp * block_n : 1, sizeof *v) : NULL;
    if (values(in, vtk_type(t), ncomp * block_n, v) != 0) {
        free(v);
        return nf_fail(c, 0, "%s %s: the file ends inside its data", k, name);
    }
    if (!points)
        nf_ignore(d, name, "cell data");
    int rc = v ? nf_vtk_point_array(d, c, name, ncomp, v) : 0;
    free(v);
    return rc;
}

/* The data arrays that are read past by their declared size (key k, block_n tuples);
 * 1 when k is none of them. */
static int skipped_array(vtk_in *in, const nf_ctx *c, const char *k, uint64_t block_n)
{
    char name[256], t[64];
    uint64_t m;
    if (strcmp(k, "TEXTURE_COORDINATES") == 0) {
        if (word(in, name, sizeof name) != 0 || count_word(in, &m, 3) != 0 ||
            word(in, t, sizeof t) != 0 || !vtk_type(t) ||
            values(in, vtk_type(t), m * block_n, NULL) != 0)
            return nf_fail(c, 0, "bad TEXTURE_COORDINATES");
    } else if (strcmp(k, "COLOR_SCALARS") == 0) {
        if (word(in, name, sizeof name) != 0 || count_word(in, &m, 4) != 0 ||
            values(in, in->binary ? NF_T_U8 : NF_T_F32, m * block_n, NULL) != 0)
            return nf_fail(c, 0, "bad COLOR_SCALARS");
    } else if (strcmp(k, "LOOKUP_TABLE") == 0) {
        if (word(in, name, sizeof name) != 0 || count_word(in, &m, (uint64_t)VTK_MAX_COUNT) != 0 ||
            values(in, in->binary ? NF_T_U8 : NF_T_F32, 4 * m, NULL) != 0)
            return nf_fail(c, 0, "bad LOOKUP_TABLE");
    } else {
        return 1;
    }
    return 0;
}

/* "POINT_DATA n" or "CELL_DATA n" (key) and its arrays, up to the next section keyword. */
static int data_block(vtk_in *in, nf_data *d, const nf_ctx *c, const char *key, int have_points)
{
    uint64_t n;
    if (count_word(in, &n, (uint64_t)VTK_MAX_COUNT) != 0)
        return nf_fail(c, 0, "bad %s line", key);
    int points = strcmp(key, "POINT_DATA") == 0;
    if (points && (!have_points || n != d->count))
        return nf_fail(c, 0, "POINT_DATA %llu does not match POINTS %u", (unsigned long long)n,
                       d->count);
    uint64_t block_n = n; /* CELL_DATA arrays are read past with their own count */
    for (;;) {
        vtk_in save = *in;
        char k[64];
        if (word(in, k, sizeof k) != 0)
            break;
        int rc;
        if (strcmp(k, "SCALARS") == 0)
            rc = scalars_array(in, d, c, points, block_n);
        else if (strcmp(k, "VECTORS") == 0 || strcmp(k, "NORMALS") == 0 ||
                 strcmp(k, "TENSORS") == 0)
            rc = vector_array(in, d, c, k, points, block_n);
        else if (strcmp(k, "FIELD") == 0)
            rc = field_block(in, d, c, points ? block_n : 0);
        else if ((rc = skipped_array(in, c, k, block_n)) > 0) {
            *in = save; /* METADATA or the next section: the caller reads it */
            break;
        }
        if (rc)
            return rc;
    }
    return 0;
}

int nf_parse_vtk(nf_data *d, const nf_ctx *c, const unsigned char *buf, size_t len)
{
    vtk_in in = {buf, buf + len, 0};
    char w[256];
    int rc = vtk_header(&in, d, c);
    if (rc)
        return rc;
    int have_points = 0;
    while (word(&in, w, sizeof w) == 0) {
        if (strcmp(w, "POINTS") == 0) {
            rc = points_section(&in, d, c, &have_points);
        } else if (strcmp(w, "VERTICES") == 0 || strcmp(w, "LINES") == 0 ||
                   strcmp(w, "POLYGONS") == 0 || strcmp(w, "TRIANGLE_STRIPS") == 0 ||
                   strcmp(w, "CELLS") == 0) {
            rc = cells(&in, c, w);
        } else if (strcmp(w, "CELL_TYPES") == 0) {
            uint64_t n;
            if (count_word(&in, &n, (uint64_t)VTK_MAX_COUNT) != 0 ||
                values(&in, NF_T_I32, n, NULL) != 0)
                rc = nf_fail(c, 0, "bad CELL_TYPES");
        } else if (strcmp(w, "POINT_DATA") == 0 || strcmp(w, "CELL_DATA") == 0) {
            rc = data_block(&in, d, c, w, have_points);
        } else if (strcmp(w, "FIELD") == 0) {
            rc = field_block(&in, d, c, 0);
        } else if (strcmp(w, "METADATA") == 0) {
            skip_metadata(&in);
        } else {
            rc = nf_fail(c, 0, "unknown VTK section '%.40s'", w);
        }
        if (rc)
            return rc;
    }
    if (!have_points)
        return nf_fail(c, 0, "no POINTS section");
    d->frames = 1;
    return 0;
}
