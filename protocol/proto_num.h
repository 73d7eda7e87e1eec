/* proto_num.h - printing numbers for JSON frames (prefix proto_num_).
 *
 * A JSON frame prints 31 float32 values with "%.7g"; snprintf made that 6 us per frame, the
 * whole cost of a JSON frame. proto_num_g7 prints the same characters by integer arithmetic
 * where it can be sure of them, and leaves the rest to snprintf.
 */
#ifndef PROTOCOL_PROTO_NUM_H
#define PROTOCOL_PROTO_NUM_H

#include <stddef.h>

/* Writes v as snprintf(out, cap, "%.7g", v) does, byte for byte, with a terminating NUL;
 * returns the length, or 0 when cap is too small (out is then unspecified). */
size_t proto_num_g7(double v, char *out, size_t cap);

#endif
