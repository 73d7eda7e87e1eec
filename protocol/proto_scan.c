/* proto_scan.c - UTF-8 and depth pre-pass (see proto_scan.h). */
#include "proto_scan.h"

#include <string.h>

/* Length of the valid UTF-8 sequence at p (1..4), or 0 when invalid. */
static size_t utf8_seq(const unsigned char *p, size_t left)
{
    unsigned char c = p[0];
    if (c < 0x80)
        return 1;
    size_t n;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0)
            lo = 0xA0; /* no overlongs */
        else if (c == 0xED)
            hi = 0x9F; /* no UTF-16 surrogates */
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0)
            lo = 0x90;
        else if (c == 0xF4)
            hi = 0x8F; /* nothing above U+10FFFF */
    } else {
        return 0;
    }
    if (left < n)
        return 0;
    if (p[1] < lo || p[1] > hi)
        return 0;
    for (size_t i = 2; i < n; i++)
        if (p[i] < 0x80 || p[i] > 0xBF)
            return 0;
    return n;
}

static int starts_with(const unsigned char *p, size_t left, const char *word)
{
    size_t n = strlen(word);
    return left >= n && memcmp(p, word, n) == 0;
}

void proto_scan(const unsigned char *buf, size_t len, proto_scan_result *out)
{
    out->utf8_ok = 1;
    out->utf8_bad_at = 0;
    out->max_depth = 0;
    out->nonfinite_token = 0;
    int depth = 0, in_string = 0, escape = 0;
    size_t i = 0;
    while (i < len) {
        size_t n = utf8_seq(buf + i, len - i);
        if (n == 0) {
            out->utf8_ok = 0;
            out->utf8_bad_at = i;
            return;
        }
        unsigned char c = buf[i];
        if (n == 1) {
            if (in_string) {
                if (escape)
                    escape = 0;
                else if (c == '\\')
                    escape = 1;
                else if (c == '"')
                    in_string = 0;
            } else if (c == '"') {
                in_string = 1;
            } else if (c == '{' || c == '[') {
                if (++depth > out->max_depth)
                    out->max_depth = depth;
            } else if (c == '}' || c == ']') {
                if (depth > 0)
                    depth--;
            } else if (c == 'N' || c == 'I') {
                if (starts_with(buf + i, len - i, "NaN") ||
                    starts_with(buf + i, len - i, "Infinity"))
                    out->nonfinite_token = 1;
            }
        }
        i += n;
    }
}

size_t proto_utf8_prefix(const char *s, size_t max)
{
    const unsigned char *p = (const unsigned char *)s;
    size_t i = 0;
    while (i < max && p[i]) {
        size_t n = utf8_seq(p + i, max - i);
        if (n == 0)
            break;
        i += n;
    }
    return i;
}
