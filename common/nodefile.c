/* nodefile.c: the node-file reader's front (nodefile.h): format detection, the checks every
 * number passes, the node table, the text formats (CSV and XYZ) and the spacing estimate.
 * PLY is in nodefile_ply.c, legacy VTK in nodefile_vtk.c.
 *
 * Strictness: a text line is blank, a comment, a header, or a row with exactly the fields
 * the header (or the first row) established; anything else is an error that names
 * FILE:LINE. Lines are copied into a NUL-terminated buffer before any strtod, so the input
 * need not be terminated and may hold NULs. A number is checked after it is rounded to the
 * float it becomes: strtod's double may be finite where the float is inf (1e39) or 0
 * (1e-50), and either would reach the renderer's loops as inf or a zero radius.
 */
#include "nodefile_internal.h"

#include "frame.h"
#include "xalloc.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *nf_format_name(nf_format f)
{
    static const char *const n[] = {"auto", "CSV", "PLY", "VTK", "XYZ"};
    return (unsigned)f < sizeof n / sizeof n[0] ? n[f] : "?";
}

nf_opts nf_opts_default(void)
{
    return (nf_opts){.format = NF_FORMAT_AUTO, .frame = -1, .max_nodes = 0};
}

void nf_data_init(nf_data *d)
{
    memset(d, 0, sizeof *d);
    d->threshold = d->radius = d->strength = -1.0;
    d->field = -1;
    d->frame = d->frame_lo = d->frame_hi = -1;
}

void nf_data_free(nf_data *d)
{
    free(d->p);
    free(d->r);
    free(d->s);
    free(d->attr);
    nf_data_init(d);
}

int nf_fail(const nf_ctx *c, long line, const char *fmt, ...)
{
    if (c->err && c->errlen) {
        int k = line > 0 ? snprintf(c->err, c->errlen, "%s:%ld: ", c->name, line)
                         : snprintf(c->err, c->errlen, "%s: ", c->name);
        if (k >= 0 && (size_t)k < c->errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(c->err + k, c->errlen - (size_t)k, fmt, ap);
            va_end(ap);
        }
    }
    return -EINVAL;
}

int nf_check_value(int kind, const char *label, double v, float *out, char *what, size_t n)
{
    if (!isfinite(v)) {
        snprintf(what, n, "%s is not a finite number", label);
        return -1;
    }
    if (fabs(v) > FLT_MAX) {
        snprintf(what, n, "%s = %g is beyond float range", label, v);
        return -1;
    }
    float f = (float)v;
    double lim = kind == NF_ATTR ? FLT_MAX : NF_VALUE_MAX;
    if (fabs((double)f) > lim) {
        snprintf(what, n, "%s = %g is larger than %g in magnitude", label, v, lim);
        return -1;
    }
    if ((kind == NF_RADIUS || kind == NF_STRENGTH) && !(f > 0.0f)) {
        snprintf(what, n, "%s must be > 0, got %g%s", label, v, v > 0.0 ? " (0 as a float)" : "");
        return -1;
    }
    if (kind == NF_RADIUS && f < NF_RADIUS_MIN) {
        snprintf(what, n, "%s = %g is smaller than %g", label, v, NF_RADIUS_MIN);
        return -1;
    }
    *out = f;
    return 0;
}

int nf_push(nf_data *d, const nf_ctx *c, const float p[3], float r, float s, float attr)
{
    if (d->count >= c->max_nodes)
        return -E2BIG;
    if (d->count == d->cap) {
        uint32_t cap = d->cap ? (d->cap > UINT32_MAX / 2 ? UINT32_MAX : d->cap * 2) : 1024;
        d->p = xrealloc_array(d->p, cap, 3 * sizeof *d->p);
        d->r = xrealloc_array(d->r, cap, sizeof *d->r);
        d->s = xrealloc_array(d->s, cap, sizeof *d->s);
        d->attr = xrealloc_array(d->attr, cap, sizeof *d->attr);
        d->cap = cap;
    }
    uint32_t i = d->count++;
    memcpy(d->p + 3 * (size_t)i, p, 3 * sizeof *p);
    d->r[i] = r;
    d->s[i] = s;
    d->attr[i] = attr;
    return 0;
}

int nf_parse_number(const char *tok, double *v)
{
    if (!*tok)
        return -1;
    char *e;
    errno = 0;
    double x = strtod(tok, &e);
    if (e == tok || *e != '\0')
        return -1;
    /* ERANGE: overflow gives +-HUGE_VAL (rejected later as not finite); underflow gives a
     * tiny or zero value that the checks after conversion handle. */
    *v = x;
    return 0;
}

int nf_parse_domain(const char *s, float b[6])
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    char *save = NULL, *t = strtok_r(buf, ",", &save);
    for (int k = 0; k < 6; k++, t = strtok_r(NULL, ",", &save)) {
        double v;
        char what[128];
        if (!t || nf_parse_number(t, &v) != 0 ||
            nf_check_value(NF_COORD, "domain", v, &b[k], what, sizeof what) != 0)
            return -1;
    }
    if (t)
        return -1;
    for (int k = 0; k < 3; k++)
        if (!(b[k] <= b[k + 3]))
            return -1;
    return 0;
}

void nf_scan_keywords(nf_data *d, const char *text, size_t len)
{
    char buf[512];
    if (len >= sizeof buf)
        len = sizeof buf - 1;
    memcpy(buf, text, len);
    buf[len] = '\0';
    char *save = NULL, *prev = NULL;
    for (char *w = strtok_r(buf, " \t\r\n", &save); w; w = strtok_r(NULL, " \t\r\n", &save)) {
        if (prev) {
            double v;
            if (nf_parse_number(w, &v) == 0 && isfinite(v)) {
                if (strcmp(prev, "threshold") == 0 && d->threshold <= 0.0 && v > 0.0)
                    d->threshold = v;
                else if (strcmp(prev, "radius") == 0 && d->radius <= 0.0 && v > 0.0)
                    d->radius = v;
                else if (strcmp(prev, "strength") == 0 && d->strength <= 0.0 && v > 0.0)
                    d->strength = v;
                else if (strcmp(prev, "attr_kind") == 0 && v >= 0 && v <= FRAME_ATTR_DENSITY &&
                         v == floor(v))
                    d->attr_kind = (int)v;
                else if (strcmp(prev, "time") == 0 && !d->has_time) {
                    d->time = v;
                    d->has_time = 1;
                }
            }
            float b[6];
            if (strcmp(prev, "domain") == 0 && !d->has_domain && nf_parse_domain(w, b) == 0) {
                memcpy(d->domain, b, sizeof b);
                d->has_domain = 1;
            }
        }
        prev = w;
    }
}

/* ---- lines of text ---- */

typedef struct nf_lines {
    const char *p, *end;
    long lineno;
    char *buf;
    size_t cap;
} nf_lines;

/* The next line into L->buf without its end of line. 1 = a line, 0 = end of input,
 * -1 = a line longer than the buffer. */
static int next_line(nf_lines *L)
{
    if (L->p >= L->end)
        return 0;
    const char *nl = memchr(L->p, '\n', (size_t)(L->end - L->p));
    const char *e = nl ? nl : L->end;
    L->lineno++;
    size_t n = (size_t)(e - L->p);
    if (n >= L->cap)
        return -1;
    memcpy(L->buf, L->p, n);
    if (n && L->buf[n - 1] == '\r')
        n--;
    L->buf[n] = '\0';
    L->p = nl ? nl + 1 : L->end;
    return 1;
}

static char *skip_blank(char *p)
{
    while (*p == ' ' || *p == '\t')
        p++;
    return p;
}

static void trim_end(char *p)
{
    size_t n = strlen(p);
    while (n && (p[n - 1] == ' ' || p[n - 1] == '\t'))
        p[--n] = '\0';
}

/* Splits line into fields at sep (' ' splits at runs of blanks), trims blanks; strips one
 * pair of double quotes. Returns the field count, or -1 past max. */
static int split_fields(char *line, char sep, char **f, int max)
{
    int n = 0;
    char *p = skip_blank(line);
    if (sep == ' ') {
        while (*p) {
            if (n == max)
                return -1;
            f[n++] = p;
            while (*p && *p != ' ' && *p != '\t')
                p++;
            if (*p)
                *p++ = '\0';
            p = skip_blank(p);
        }
    } else {
        for (;;) {
            if (n == max)
                return -1;
            char *q = strchr(p, sep);
            if (q)
                *q = '\0';
            p = skip_blank(p);
            trim_end(p);
            f[n++] = p;
            if (!q)
                break;
            p = q + 1;
        }
    }
    for (int i = 0; i < n; i++) {
        size_t m = strlen(f[i]);
        if (m >= 2 && f[i][0] == '"' && f[i][m - 1] == '"') {
            f[i][m - 1] = '\0';
            f[i]++;
        }
    }
    return n;
}

/* ---- CSV ---- */

enum csv_col { COL_IGNORE = 0, COL_X, COL_Y, COL_Z, COL_R, COL_S, COL_ATTR, COL_FRAME, COL_TIME };

#define CSV_MAX_FIELDS 256

/* Column names as the exporter, pandas, ParaView and DualSPHysics write them, compared
 * case-insensitively after dropping a unit in brackets ("Pos.x [m]"). */
static int csv_column(const char *name)
{
    char n[64];
    size_t k = 0;
    for (const char *p = name; *p && *p != '[' && *p != '(' && k + 1 < sizeof n; p++)
        n[k++] = (char)tolower((unsigned char)*p);
    while (k && (n[k - 1] == ' ' || n[k - 1] == '\t'))
        k--;
    n[k] = '\0';
    static const struct {
        const char *name;
        int col;
    } names[] = {
        {"x", COL_X},        {"y", COL_Y},         {"z", COL_Z},        {"points:0", COL_X},
        {"points:1", COL_Y}, {"points:2", COL_Z},  {"pos.x", COL_X},    {"pos.y", COL_Y},
        {"pos.z", COL_Z},    {"pos_x", COL_X},     {"pos_y", COL_Y},    {"pos_z", COL_Z},
        {"radius", COL_R},   {"r", COL_R},         {"strength", COL_S}, {"s", COL_S},
        {"attr", COL_ATTR},  {"frame", COL_FRAME}, {"time", COL_TIME},  {"t", COL_TIME},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(n, names[i].name) == 0)
            return names[i].col;
    return COL_IGNORE;
}

/* "# threshold=T radius=R [strength=S] [field=bounded|classic]". 1 = a header (into d),
 * 0 = a plain comment, -1 = a bad header (what says why). */
static int csv_key_header(const char *line, nf_data *d, char *what, size_t whatlen)
{
    static const char *keys[] = {"threshold=", "radius=", "strength=", "field="};
    const char *p = line + 1;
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
    for (char *tok = strtok_r(buf, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        char *eq = strchr(tok, '=');
        if (!eq) {
            snprintf(what, whatlen, "header word '%s' is not key=value", tok);
            return -1;
        }
        *eq = '\0';
        const char *key = tok, *val = eq + 1;
        if (strcmp(key, "field") == 0) {
            if (strcmp(val, "bounded") == 0)
                d->field = 0;
            else if (strcmp(val, "classic") == 0)
                d->field = 1;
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
        double v;
        float f;
        char why[128];
        if (nf_parse_number(val, &v) != 0 || nf_check_value(dst == &d->threshold ? NF_STRENGTH
                                                            : dst == &d->radius  ? NF_RADIUS
                                                                                 : NF_STRENGTH,
                                                            key, v, &f, why, sizeof why) != 0) {
            snprintf(what, whatlen, "%s must be a positive number, got '%s'", key, val);
            return -1;
        }
        *dst = v;
    }
    return 1;
}

typedef struct csv_state {
    int ncols;
    int col[CSV_MAX_FIELDS];
    int named; /* a header row named the columns */
    char sep;
    int have_x, have_y, have_z;
} csv_state;

static int all_numbers(char **f, int n)
{
    for (int i = 0; i < n; i++) {
        double v;
        if (f[i][0] && nf_parse_number(f[i], &v) != 0)
            return 0;
    }
    return 1;
}

static char pick_sep(const char *line)
{
    if (strchr(line, ','))
        return ',';
    if (strchr(line, ';'))
        return ';';
    return ' ';
}

/* One data row of a headerless file: x,y,z[,radius[,strength]]. */
static int csv_row_plain(nf_data *d, const nf_ctx *c, long ln, char **f, int n)
{
    char what[192];
    if (n > 5)
        return nf_fail(c, ln, "more than 5 fields (x,y,z,radius,strength)");
    float v[5] = {0, 0, 0, -1.0f, -1.0f};
    static const char *labels[] = {"x", "y", "z", "radius", "strength"};
    static const int kinds[] = {NF_COORD, NF_COORD, NF_COORD, NF_RADIUS, NF_STRENGTH};
    for (int i = 0; i < n; i++) {
        double x;
        if (nf_parse_number(f[i], &x) != 0)
            return nf_fail(c, ln, "field %d is not a finite number ('%.40s')", i + 1, f[i]);
        if (nf_check_value(kinds[i], labels[i], x, &v[i], what, sizeof what) != 0)
            return nf_fail(c, ln, "field %d: %s", i + 1, what);
    }
    if (n < 3)
        return nf_fail(c, ln, "need at least x,y,z (got %d field%s)", n, n == 1 ? "" : "s");
    if (n >= 4)
        d->has_radius = 1;
    if (n >= 5)
        d->has_strength = 1;
    if (nf_push(d, c, v, v[3], v[4], 0.0f) != 0)
        return nf_fail(c, ln, "more than %u nodes", c->max_nodes);
    return 0;
}

/* One data row of a file with a header row. *skip is set when the row belongs to another
 * frame than the one loaded. */
static int csv_row_named(nf_data *d, const nf_ctx *c, const csv_state *st, long ln, char **f, int n,
                         int64_t *cur_frame)
{
    char what[192];
    if (n != st->ncols)
        return nf_fail(c, ln, "%d field%s, the header row has %d", n, n == 1 ? "" : "s", st->ncols);
    /* The frame column first: rows of other frames are counted and skipped unparsed. */
    for (int i = 0; i < n; i++) {
        if (st->col[i] != COL_FRAME)
            continue;
        double fv;
        if (nf_parse_number(f[i], &fv) != 0 || !(fv >= 0.0 && fv <= 9e15) || fv != floor(fv))
            return nf_fail(c, ln, "frame '%.40s' is not a whole number >= 0", f[i]);
        int64_t k = (int64_t)fv;
        if (d->frame_lo < 0 || k < d->frame_lo)
            d->frame_lo = k;
        if (k > d->frame_hi)
            d->frame_hi = k;
        if (*cur_frame != k) {
            d->frames++;
            *cur_frame = k;
        }
        if (d->frame < 0)
            d->frame = c->want_frame >= 0 ? c->want_frame : k;
        if (k != d->frame)
            return 1;
    }
    float p[3] = {0, 0, 0}, r = -1.0f, s = -1.0f, a = 0.0f;
    for (int i = 0; i < n; i++) {
        int col = st->col[i];
        if (col == COL_IGNORE || col == COL_FRAME)
            continue;
        static const char *labels[] = {"", "x", "y", "z", "radius", "strength", "attr", "", "time"};
        if (!f[i][0]) {
            if (col == COL_X || col == COL_Y || col == COL_Z)
                return nf_fail(c, ln, "%s is empty", labels[col]);
            continue; /* an empty radius, strength, attr or time: not given */
        }
        double v;
        if (nf_parse_number(f[i], &v) != 0)
            return nf_fail(c, ln, "%s '%.40s' is not a number", labels[col], f[i]);
        if (col == COL_TIME) {
            if (!isfinite(v))
                return nf_fail(c, ln, "time is not a finite number");
            if (!d->has_time) {
                d->time = v;
                d->has_time = 1;
            }
            continue;
        }
        static const int kinds[] = {0,         NF_COORD,    NF_COORD, NF_COORD,
                                    NF_RADIUS, NF_STRENGTH, NF_ATTR};
        float fv;
        if (nf_check_value(kinds[col], labels[col], v, &fv, what, sizeof what) != 0)
            return nf_fail(c, ln, "%s", what);
        if (col <= COL_Z)
            p[col - COL_X] = fv;
        else if (col == COL_R)
            r = fv, d->has_radius = 1;
        else if (col == COL_S)
            s = fv, d->has_strength = 1;
        else
            a = fv, d->has_attr = 1;
    }
    if (nf_push(d, c, p, r, s, a) != 0)
        return nf_fail(c, ln, "more than %u nodes", c->max_nodes);
    return 0;
}

static int csv_header_row(const nf_ctx *c, csv_state *st, long ln, char **f, int n)
{
    st->named = 1;
    st->ncols = n;
    int seen[COL_TIME + 1] = {0};
    for (int i = 0; i < n; i++) {
        int col = csv_column(f[i]);
        if (col != COL_IGNORE && seen[col]++)
            return nf_fail(c, ln, "column '%s' appears twice in the header row", f[i]);
        st->col[i] = col;
    }
    static const char *req[] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++)
        if (!seen[COL_X + k])
            return nf_fail(c, ln, "the header row names no '%s' column", req[k]);
    return 0;
}

int nf_parse_csv(nf_data *d, const nf_ctx *c, const char *buf, size_t len)
{
    nf_lines L = {buf, buf + len, 0, xmalloc(65536), 65536};
    char **f = xmalloc_array(CSV_MAX_FIELDS, sizeof *f);
    csv_state st = {0};
    int rc = 0, started = 0, seen_key_header = 0, r;
    int64_t cur_frame = -1;
    char what[256];
    while ((r = next_line(&L)) != 0) {
        long ln = L.lineno;
        if (r < 0) {
            rc = nf_fail(c, ln, "line longer than %zu bytes", L.cap - 1);
            break;
        }
        char *p = skip_blank(L.buf);
        if (!*p)
            continue;
        if (*p == '#') {
            int h = csv_key_header(p, d, what, sizeof what);
            if (h < 0) {
                rc = nf_fail(c, ln, "%s", what);
                break;
            }
            if (h > 0 && (seen_key_header || started)) {
                rc = nf_fail(c, ln,
                             seen_key_header ? "second header line"
                                             : "header line after the first node");
                break;
            }
            seen_key_header |= h;
            continue;
        }
        if (!started) {
            st.sep = pick_sep(p);
        } else if (st.sep != ' ') {
            /* a row must use the separator of the first: "1 2 3" in a comma file */
            char *q = p;
            while (*q && *q != st.sep)
                q++;
            if (!*q && (strchr(p, ' ') || strchr(p, '\t')) && (st.named ? st.ncols > 1 : 1)) {
                char *b = p;
                while (*b && *b != ' ' && *b != '\t')
                    b++;
                rc = nf_fail(c, ln, "unexpected '%c' after field 1 (the separator is '%c')",
                             *b == '\t' ? 't' : *b, st.sep);
                break;
            }
        }
        int n = split_fields(p, st.sep, f, CSV_MAX_FIELDS);
        if (n < 0) {
            rc = nf_fail(c, ln, "more than %d fields", CSV_MAX_FIELDS);
            break;
        }
        /* A comment after the last field ("1,2,3 # note") in the headerless form. */
        if (!st.named && n > 0) {
            char *h = strchr(f[n - 1], '#');
            if (h) {
                *h = '\0';
                trim_end(f[n - 1]);
            }
        }
        if (!started) {
            started = 1;
            if (!all_numbers(f, n)) {
                if (seen_key_header) {
                    rc = nf_fail(c, ln, "field 1 is not a finite number ('%.40s')", f[0]);
                    break;
                }
                if ((rc = csv_header_row(c, &st, ln, f, n)) != 0)
                    break;
                continue;
            }
        }
        if (st.named) {
            int k = csv_row_named(d, c, &st, ln, f, n, &cur_frame);
            if (k < 0) {
                rc = k;
                break;
            }
        } else if ((rc = csv_row_plain(d, c, ln, f, n)) != 0) {
            break;
        }
    }
    free(f);
    free(L.buf);
    if (rc)
        return rc;
    if (st.named && d->frame >= 0 && c->want_frame >= 0 && d->count == 0)
        return nf_fail(c, 0, "no frame %lld (the frame column holds %lld..%lld)",
                       (long long)c->want_frame, (long long)d->frame_lo, (long long)d->frame_hi);
    if (c->want_frame > 0 && d->frame < 0)
        return nf_fail(c, 0, "--frame %lld: the file has no frame column (one frame)",
                       (long long)c->want_frame);
    if (d->frames == 0)
        d->frames = 1;
    return 0;
}

/* ---- XYZ ---- */

/* A line holding one whole number and nothing else: the atom count of the chemists' XYZ. */
static int count_line(const char *s, long *n)
{
    char *e;
    errno = 0;
    long v = strtol(s, &e, 10);
    while (*e == ' ' || *e == '\t')
        e++;
    if (e == s || *e || errno || v < 0)
        return 0;
    *n = v;
    return 1;
}

static int xyz_point(nf_data *d, const nf_ctx *c, long ln, char **f, int n, int first)
{
    char what[192];
    if (n < first + 3)
        return nf_fail(c, ln, "need x y z (got %d number%s)", n - first, n - first == 1 ? "" : "s");
    float p[3];
    static const char *labels[] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++) {
        double v;
        if (nf_parse_number(f[first + k], &v) != 0)
            return nf_fail(c, ln, "%s '%.40s' is not a number", labels[k], f[first + k]);
        if (nf_check_value(NF_COORD, labels[k], v, &p[k], what, sizeof what) != 0)
            return nf_fail(c, ln, "%s", what);
    }
    if (nf_push(d, c, p, -1.0f, -1.0f, 0.0f) != 0)
        return nf_fail(c, ln, "more than %u nodes", c->max_nodes);
    return 0;
}

int nf_parse_xyz(nf_data *d, const nf_ctx *c, const char *buf, size_t len)
{
    nf_lines L = {buf, buf + len, 0, xmalloc(65536), 65536};
    char **f = xmalloc_array(CSV_MAX_FIELDS, sizeof *f);
    int rc = 0, r, mode = -1; /* -1 undecided, 0 plain, 1 chemists' blocks */
    long block_left = 0, want = c->want_frame >= 0 ? c->want_frame : 0;
    int64_t block = -1;
    int expect_comment = 0;
    while ((r = next_line(&L)) != 0) {
        long ln = L.lineno;
        if (r < 0) {
            rc = nf_fail(c, ln, "line longer than %zu bytes", L.cap - 1);
            break;
        }
        char *p = skip_blank(L.buf);
        if (mode == 1 && expect_comment) {
            expect_comment = 0;
            if (block == want)
                nf_scan_keywords(d, p, strlen(p));
            continue;
        }
        if (!*p || (mode != 1 && *p == '#'))
            continue;
        long cnt;
        if (mode == -1)
            mode = count_line(p, &cnt) ? 1 : 0;
        if (mode == 1 && block_left == 0) {
            if (!count_line(p, &cnt)) {
                rc = nf_fail(c, ln, "expected the atom count of the next frame");
                break;
            }
            block++;
            d->frames++;
            block_left = cnt;
            expect_comment = 1;
            if (cnt > (long)c->max_nodes) {
                rc = nf_fail(c, ln, "more than %u nodes", c->max_nodes);
                break;
            }
            continue;
        }
        int n = split_fields(p, ' ', f, CSV_MAX_FIELDS);
        if (n < 0) {
            rc = nf_fail(c, ln, "more than %d fields", CSV_MAX_FIELDS);
            break;
        }
        if (mode == 1) {
            block_left--;
            if (block != want)
                continue;
            /* "name x y z": the name is a word, not a number */
            if ((rc = xyz_point(d, c, ln, f, n, 1)) != 0)
                break;
        } else if ((rc = xyz_point(d, c, ln, f, n, 0)) != 0) {
            break;
        }
    }
    free(f);
    free(L.buf);
    if (rc)
        return rc;
    if (mode == 1) {
        if (block_left > 0 || expect_comment)
            return nf_fail(c, L.lineno, "the file ends inside frame %lld", (long long)block);
        if (want > block)
            return nf_fail(c, 0, "no frame %ld (the file holds %lld)", want, (long long)block + 1);
        d->frame = want;
        d->frame_lo = 0;
        d->frame_hi = block;
    } else {
        if (c->want_frame > 0)
            return nf_fail(c, 0, "--frame %lld: the file holds one frame",
                           (long long)c->want_frame);
        d->frames = 1;
    }
    return 0;
}

/* ---- binary helpers ---- */

int nf_scalar_size(int type)
{
    static const int sz[] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
    return (unsigned)type < sizeof sz / sizeof sz[0] ? sz[type] : 0;
}

double nf_read_scalar(const unsigned char *p, int type, int big_endian)
{
    unsigned char b[8];
    int n = nf_scalar_size(type);
    for (int i = 0; i < n; i++)
        b[i] = big_endian ? p[n - 1 - i] : p[i];
    union {
        int8_t i8;
        uint8_t u8;
        int16_t i16;
        uint16_t u16;
        int32_t i32;
        uint32_t u32;
        int64_t i64;
        uint64_t u64;
        float f32;
        double f64;
        unsigned char raw[8];
    } u;
    memset(&u, 0, sizeof u);
    memcpy(u.raw, b, (size_t)n); /* the host is little-endian (frame.h's wire form too) */
    switch (type) {
    case NF_T_I8:
        return u.i8;
    case NF_T_U8:
        return u.u8;
    case NF_T_I16:
        return u.i16;
    case NF_T_U16:
        return u.u16;
    case NF_T_I32:
        return u.i32;
    case NF_T_U32:
        return u.u32;
    case NF_T_I64:
        return (double)u.i64;
    case NF_T_U64:
        return (double)u.u64;
    case NF_T_F32:
        return u.f32;
    case NF_T_F64:
        return u.f64;
    default:
        return NAN;
    }
}

/* ---- the front ---- */

static nf_format detect(const char *name, const unsigned char *buf, size_t len)
{
    if (len >= 4 && memcmp(buf, "ply", 3) == 0 && (buf[3] == '\n' || buf[3] == '\r'))
        return NF_FORMAT_PLY;
    if (len >= 5 && memcmp(buf, "# vtk", 5) == 0)
        return NF_FORMAT_VTK;
    size_t n = strlen(name);
    if (n >= 4 && (strcmp(name + n - 4, ".xyz") == 0 || strcmp(name + n - 4, ".XYZ") == 0))
        return NF_FORMAT_XYZ;
    return NF_FORMAT_CSV;
}

int nf_parse(nf_data *d, const char *name, const void *buf, size_t len, const nf_opts *o, char *err,
             size_t errlen)
{
    nf_opts op = o ? *o : nf_opts_default();
    nf_ctx c = {.name = name,
                .err = err,
                .errlen = errlen,
                .max_nodes =
                    op.max_nodes && op.max_nodes < FRAME_MAX_NODES ? op.max_nodes : FRAME_MAX_NODES,
                .want_frame = op.frame};
    nf_data_free(d);
    if (err && errlen)
        err[0] = '\0';
    nf_format fmt = op.format != NF_FORMAT_AUTO ? op.format : detect(name, buf, len);
    d->format = fmt;
    int rc;
    switch (fmt) {
    case NF_FORMAT_PLY:
        rc = nf_parse_ply(d, &c, buf, len);
        break;
    case NF_FORMAT_VTK:
        rc = nf_parse_vtk(d, &c, buf, len);
        break;
    case NF_FORMAT_XYZ:
        rc = nf_parse_xyz(d, &c, buf, len);
        break;
    default:
        rc = nf_parse_csv(d, &c, buf, len);
        break;
    }
    if (rc) {
        nf_data_free(d);
        d->format = fmt;
    }
    return rc;
}

int nf_load(nf_data *d, const char *path, const nf_opts *o, char *err, size_t errlen)
{
    nf_ctx c = {.name = path, .err = err, .errlen = errlen};
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        int e = errno;
        nf_fail(&c, 0, "%s", strerror(e));
        return e ? -e : -EIO;
    }
    struct stat st;
    if (fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(fp);
        nf_fail(&c, 0, "not a regular file");
        return -EINVAL;
    }
    /* Read what is there rather than trusting st_size (a file may grow or shrink). */
    size_t cap = st.st_size > 0 ? (size_t)st.st_size + 1 : 4096, n = 0;
    unsigned char *buf = xmalloc(cap);
    for (;;) {
        if (n + 1 >= cap) {
            if (cap > ((size_t)1 << 33)) {
                free(buf);
                fclose(fp);
                nf_fail(&c, 0, "larger than 8 GiB");
                return -EFBIG;
            }
            cap *= 2;
            buf = xrealloc(buf, cap);
        }
        size_t got = fread(buf + n, 1, cap - n - 1, fp);
        n += got;
        if (got == 0)
            break;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        free(buf);
        nf_fail(&c, 0, "read error");
        return -EIO;
    }
    buf[n] = '\0';
    int rc = nf_parse(d, path, buf, n, o, err, errlen);
    free(buf);
    return rc;
}

/* ---- file-sequence names ---- */

/* Parses the conversion at p (just after '%'): flags '0', a width, then d/u/i. Returns the
 * length after the '%' or 0 when it is not one. */
static size_t conversion(const char *p, int *zero, int *width)
{
    size_t i = 0;
    *zero = 0;
    *width = 0;
    if (p[i] == '0') {
        *zero = 1;
        i++;
    }
    while (p[i] >= '0' && p[i] <= '9' && *width < 100)
        *width = *width * 10 + (p[i++] - '0');
    if (*width >= 100)
        return 0;
    return p[i] == 'd' || p[i] == 'u' || p[i] == 'i' ? i + 1 : 0;
}

int nf_name_pattern(const char *name)
{
    int convs = 0, zero, width;
    for (const char *p = name; *p; p++) {
        if (*p != '%')
            continue;
        if (p[1] == '%') {
            p++;
            continue;
        }
        size_t n = conversion(p + 1, &zero, &width);
        if (!n)
            return -1;
        p += n;
        convs++;
    }
    return convs == 1 ? 1 : convs == 0 ? 0 : -1;
}

int nf_name_expand(const char *pattern, uint64_t k, char *buf, size_t cap)
{
    size_t o = 0;
    int zero, width;
    for (const char *p = pattern; *p; p++) {
        char num[128];
        const char *src = p;
        size_t len = 1;
        if (*p == '%' && p[1] == '%') {
            p++;
        } else if (*p == '%') {
            size_t n = conversion(p + 1, &zero, &width);
            if (!n)
                return -1;
            int d = snprintf(num, sizeof num, "%llu", (unsigned long long)k);
            size_t pad = width > d ? (size_t)(width - d) : 0;
            if (o + pad + (size_t)d >= cap)
                return -1;
            memset(buf + o, zero ? '0' : ' ', pad);
            o += pad;
            src = num;
            len = (size_t)d;
            p += n;
        }
        if (o + len >= cap)
            return -1;
        memcpy(buf + o, src, len);
        o += len;
    }
    if (o >= cap)
        return -1;
    buf[o] = '\0';
    return 0;
}

/* ---- spacing ---- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest-neighbour distances through a uniform grid whose cell holds ~2 nodes on average
 * over the bounding box; each query searches shells of cells outwards until the shell's
 * nearest face is farther than the best distance found. */
double nf_median_spacing(const float *p, uint32_t n)
{
    if (n < 2)
        return 0.0;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = p[k];
    for (uint32_t i = 1; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double v = p[3 * (size_t)i + k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
    double ext = 0.0;
    for (int k = 0; k < 3; k++)
        ext = hi[k] - lo[k] > ext ? hi[k] - lo[k] : ext;
    if (!(ext > 0.0))
        return 0.0;
    /* cell from the box volume (flat boxes: treat missing extents as one cell) */
    int dims = 0;
    double vol = 1.0;
    for (int k = 0; k < 3; k++)
        if (hi[k] - lo[k] > ext * 1e-6) {
            vol *= hi[k] - lo[k];
            dims++;
        }
    double cell = pow(vol * 2.0 / n, 1.0 / dims);
    if (!(cell > ext / 256.0))
        cell = ext / 256.0; /* at most 256 cells per axis: 16 M cells, bounded memory */
    int dim[3];
    size_t total = 1;
    for (int k = 0; k < 3; k++) {
        dim[k] = (int)((hi[k] - lo[k]) / cell) + 1;
        total *= (size_t)dim[k];
    }
    uint32_t *start = xcalloc(total + 1, sizeof *start), *idx = xmalloc_array(n, sizeof *idx);
    uint32_t *cellof = xmalloc_array(n, sizeof *cellof);
    for (uint32_t i = 0; i < n; i++) {
        size_t ci = 0;
        for (int k = 2; k >= 0; k--) {
            int c = (int)((p[3 * (size_t)i + k] - lo[k]) / cell);
            c = c < 0 ? 0 : c >= dim[k] ? dim[k] - 1 : c;
            ci = ci * (size_t)dim[k] + (size_t)c;
        }
        cellof[i] = (uint32_t)ci;
        start[ci + 1]++;
    }
    for (size_t c = 0; c < total; c++)
        start[c + 1] += start[c];
    uint32_t *fill = xmalloc_array(total, sizeof *fill);
    memcpy(fill, start, total * sizeof *fill);
    for (uint32_t i = 0; i < n; i++)
        idx[fill[cellof[i]]++] = i;
    free(fill);
    double *nn = xmalloc_array(n, sizeof *nn);
    int maxdim = dim[0] > dim[1] ? dim[0] : dim[1];
    maxdim = dim[2] > maxdim ? dim[2] : maxdim;
    for (uint32_t i = 0; i < n; i++) {
        const float *q = p + 3 * (size_t)i;
        int c0[3];
        for (int k = 0; k < 3; k++) {
            int c = (int)((q[k] - lo[k]) / cell);
            c0[k] = c < 0 ? 0 : c >= dim[k] ? dim[k] - 1 : c;
        }
        double best = INFINITY;
        for (int s = 0; s <= maxdim; s++) {
            /* every cell of shell s is at least (s - 1) cells away */
            if (s > 0 && (double)(s - 1) * cell > sqrt(best))
                break;
            for (int dz = -s; dz <= s; dz++)
                for (int dy = -s; dy <= s; dy++)
                    for (int dx = -s; dx <= s; dx++) {
                        if (abs(dx) != s && abs(dy) != s && abs(dz) != s)
                            continue;
                        int cx = c0[0] + dx, cy = c0[1] + dy, cz = c0[2] + dz;
                        if (cx < 0 || cy < 0 || cz < 0 || cx >= dim[0] || cy >= dim[1] ||
                            cz >= dim[2])
                            continue;
                        size_t ci = ((size_t)cz * dim[1] + cy) * dim[0] + cx;
                        for (uint32_t t = start[ci]; t < start[ci + 1]; t++) {
                            uint32_t j = idx[t];
                            if (j == i)
                                continue;
                            const float *o = p + 3 * (size_t)j;
                            double ddx = (double)o[0] - q[0], ddy = (double)o[1] - q[1],
                                   ddz = (double)o[2] - q[2];
                            double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
                            if (d2 < best)
                                best = d2;
                        }
                    }
        }
        nn[i] = sqrt(best);
    }
    qsort(nn, n, sizeof *nn, cmp_double);
    double med = nn[n / 2];
    free(nn);
    free(start);
    free(idx);
    free(cellof);
    return isfinite(med) ? med : 0.0;
}
