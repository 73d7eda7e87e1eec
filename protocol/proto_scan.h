/* proto_scan.h - a pre-pass over raw message bytes before the JSON parser sees them: strict
 * UTF-8 (RFC 3629: no overlongs, no surrogates, nothing above U+10FFFF) and the nesting depth
 * of objects and arrays outside strings, so that hostile documents are rejected in one linear
 * pass with a precise error code instead of a parser message.
 */
#ifndef PROTOCOL_PROTO_SCAN_H
#define PROTOCOL_PROTO_SCAN_H

#include <stddef.h>

typedef struct proto_scan_result {
    int utf8_ok;         /* 1 when the whole buffer is valid UTF-8 */
    size_t utf8_bad_at;  /* byte offset of the first invalid sequence */
    int max_depth;       /* deepest nesting of { and [ outside strings */
    int nonfinite_token; /* a NaN / Infinity literal appears outside strings */
} proto_scan_result;

/* Scans all of buf (stops at the first invalid UTF-8 sequence). */
void proto_scan(const unsigned char *buf, size_t len, proto_scan_result *out);

/* Length of the longest prefix of s (at most max bytes) that ends on a UTF-8 boundary. */
size_t proto_utf8_prefix(const char *s, size_t max);

#endif
