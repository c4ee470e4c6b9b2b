/* scene_locate.c: where in a JSON text a value lives, so errors can name the line.
 *
 * cJSON keeps no positions. Given a path of keys and array indices, this walks the raw text
 * with a minimal tokenizer (strings with escapes, numbers and literals, nested objects and
 * arrays skipped by bracket depth) and returns the byte offset of the key that holds the
 * value (or of the array element), falling back to the deepest part of the path it found.
 * It only ever runs on text cJSON accepted, but stays in bounds on any input. */
#include "scene.h"

#include <stdlib.h>
#include <string.h>

int sph_text_line(const char *text, size_t len, size_t off)
{
    int line = 1;
    for (size_t i = 0; i < off && i < len; i++)
        if (text[i] == '\n')
            line++;
    return line;
}

static size_t skip_ws(const char *t, size_t len, size_t i)
{
    while (i < len && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r'))
        i++;
    return i;
}

static size_t skip_string(const char *t, size_t len, size_t i)
{
    /* t[i] == '"' */
    for (i++; i < len; i++) {
        if (t[i] == '\\')
            i++;
        else if (t[i] == '"')
            return i + 1;
    }
    return len;
}

static size_t skip_value(const char *t, size_t len, size_t i)
{
    i = skip_ws(t, len, i);
    if (i >= len)
        return len;
    if (t[i] == '"')
        return skip_string(t, len, i);
    if (t[i] == '{' || t[i] == '[') {
        int depth = 0;
        while (i < len) {
            char c = t[i];
            if (c == '"') {
                i = skip_string(t, len, i);
                continue;
            }
            if (c == '{' || c == '[')
                depth++;
            else if (c == '}' || c == ']') {
                depth--;
                if (depth == 0)
                    return i + 1;
            }
            i++;
        }
        return len;
    }
    while (i < len && t[i] != ',' && t[i] != '}' && t[i] != ']' && t[i] != ' ' && t[i] != '\n' &&
           t[i] != '\t' && t[i] != '\r')
        i++;
    return i;
}

long sph_json_locate(const char *text, size_t len, const char *const *path, int depth)
{
    size_t i = skip_ws(text, len, 0);
    long found = i < len ? (long)i : -1;
    for (int d = 0; d < depth; d++) {
        i = skip_ws(text, len, i);
        if (i >= len)
            return found;
        const char *part = path[d];
        if (part[0] == '[') {
            if (text[i] != '[')
                return found;
            long want = strtol(part + 1, NULL, 10);
            i++;
            for (long k = 0;; k++) {
                i = skip_ws(text, len, i);
                if (i >= len || text[i] == ']')
                    return found;
                if (k == want)
                    break;
                i = skip_ws(text, len, skip_value(text, len, i));
                if (i < len && text[i] == ',')
                    i++;
            }
            found = (long)i;
            continue;
        }
        if (text[i] != '{')
            return found;
        i++;
        size_t plen = strlen(part);
        for (;;) {
            i = skip_ws(text, len, i);
            if (i >= len || text[i] != '"')
                return found;
            size_t key_at = i;
            size_t end = skip_string(text, len, i);
            int match = end - key_at == plen + 2 && !memcmp(text + key_at + 1, part, plen);
            i = skip_ws(text, len, end);
            if (i < len && text[i] == ':')
                i++;
            if (match) {
                found = (long)key_at;
                break;
            }
            i = skip_ws(text, len, skip_value(text, len, i));
            if (i < len && text[i] == ',')
                i++;
        }
    }
    return found;
}
