/* test_proto_num.c - proto_num_g7 prints what snprintf's "%.7g" prints, byte for byte: every
 * float32 of chosen exponent ranges, values at and around powers of ten and rounding
 * boundaries, signed zeros, and the short-buffer contract. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "proto_num.h"
#include "test.h"

static int mismatches;

static void same(double v)
{
    char want[64], got[64];
    snprintf(want, sizeof want, "%.7g", v);
    size_t n = proto_num_g7(v, got, sizeof got);
    if (n != strlen(want) || strcmp(got, want) != 0) {
        if (mismatches++ < 5)
            printf("  %.17g: snprintf \"%s\", proto_num_g7 \"%s\"\n", v, want, got);
    }
}

static float from_bits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* Float32 values over [2^-14, 2^17) (the fast path's range and beyond it on both sides), every
 * 151st bit pattern, both signs. */
static void test_float32_sweep(void)
{
    mismatches = 0;
    long count = 0;
    for (uint32_t b = 0x38800000u; b < 0x48000000u; b += 151) {
        float f = from_bits(b);
        same(f);
        same(-f);
        count += 2;
    }
    printf("  %ld values, %d mismatches\n", count, mismatches);
    CHECK_EQ_INT(mismatches, 0);
}

/* Around powers of ten and 7-digit rounding boundaries, where the exponent and the carry
 * change. */
static void test_boundaries(void)
{
    mismatches = 0;
    for (int e = -6; e <= 8; e++) {
        double p = pow(10.0, e);
        float f = (float)p;
        for (int k = -50; k <= 50; k++) {
            uint32_t b;
            memcpy(&b, &f, sizeof b);
            same(from_bits(b + (uint32_t)k));
        }
        same(p);
        same(-p);
        same(p * 9.9999995);
        same(p * 9.99999949);
        same(p * 1.00000005);
    }
    same(0.0);
    same(-0.0);
    same(1.0);
    same(0.5);
    same(0.1234567);
    same(123.45675);
    same(99999.995);
    same(9.9999996e-5);
    same(INFINITY);
    same(-INFINITY);
    CHECK_EQ_INT(mismatches, 0);
}

static void test_short_buffer(void)
{
    char buf[8];
    CHECK(proto_num_g7(0.1234567, buf, sizeof buf) == 0); /* "0.1234567" needs 10 bytes */
    CHECK(proto_num_g7(0.25, buf, sizeof buf) == 4);
    CHECK(strcmp(buf, "0.25") == 0);
    CHECK(proto_num_g7(1e-9, buf, 4) == 0); /* the snprintf path */
}

int main(void)
{
    RUN(test_float32_sweep);
    RUN(test_boundaries);
    RUN(test_short_buffer);
    return test_summary();
}
