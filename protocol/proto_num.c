/* proto_num.c - "%.7g" by integer arithmetic where the digits are certain (see proto_num.h).
 *
 * In fixed notation (decimal exponents -4..5 here), %.7g prints the value rounded to 7
 * significant digits with trailing zeros removed. a * 10^(6 - e) is computed in double: both
 * factors are exact (a float32 value and a power of ten below 2^53), so the product is within
 * 1.2e-9 of the exact scaled value, and the rounding to an integer is certain unless the
 * fraction is that close to one half; such values, and every other range, go to snprintf.
 */
#include "proto_num.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static const double pow10_tab[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11};

static size_t by_printf(double v, char *out, size_t cap)
{
    int w = snprintf(out, cap, "%.7g", v);
    return w < 0 || (size_t)w >= cap ? 0 : (size_t)w;
}

size_t proto_num_g7(double v, char *out, size_t cap)
{
    double a = fabs(v);
    if (!(a >= 1e-4 && a < 1e5))
        return by_printf(v, out, cap);
    int e = -4; /* decimal exponent: 10^e <= a < 10^(e + 1), checked below */
    while (e < 4 && a >= pow10_tab[e + 5] * 1e-4)
        e++;
    int dec = 6 - e;
    double sc = a * pow10_tab[dec];
    if (sc < 1e6 && dec < 10) { /* the table's inexact small powers put a at the boundary */
        e--;
        dec++;
        sc = a * pow10_tab[dec];
    } else if (sc >= 1e7 && dec > 2) {
        e++;
        dec--;
        sc = a * pow10_tab[dec];
    }
    if (!(sc >= 1e6 && sc < 1e7))
        return by_printf(v, out, cap);
    double fl = floor(sc), frac = sc - fl;
    if (fabs(frac - 0.5) < 1e-6)
        return by_printf(v, out, cap);
    uint64_t n = (uint64_t)fl + (frac > 0.5);
    if (n >= 10000000u) { /* rounded up to the next power of ten */
        n /= 10;
        e++;
        dec--;
    }
    if (e < -4 || e > 5 || dec < 1)
        return by_printf(v, out, cap);
    char buf[32];
    size_t k = 0;
    if (signbit(v))
        buf[k++] = '-';
    uint64_t ip = n / (uint64_t)pow10_tab[dec], fp = n % (uint64_t)pow10_tab[dec];
    char digits[24];
    int nd = 0;
    do {
        digits[nd++] = (char)('0' + ip % 10);
        ip /= 10;
    } while (ip);
    while (nd)
        buf[k++] = digits[--nd];
    /* The fraction's dec digits, leading zeros kept, trailing zeros dropped. */
    char fr[16];
    for (int i = dec - 1; i >= 0; i--) {
        fr[i] = (char)('0' + fp % 10);
        fp /= 10;
    }
    int last = dec;
    while (last > 0 && fr[last - 1] == '0')
        last--;
    if (last > 0) {
        buf[k++] = '.';
        memcpy(buf + k, fr, (size_t)last);
        k += (size_t)last;
    }
    if (k + 1 > cap)
        return 0;
    memcpy(out, buf, k);
    out[k] = '\0';
    return k;
}
