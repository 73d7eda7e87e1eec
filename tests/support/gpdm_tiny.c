/* gpdm_tiny.c - the 16-frame GPDM oracle dataset (see gpdm_tiny.h). */
#include "gpdm_tiny.h"

#include <math.h>
#include <string.h>

void tiny_make(tiny_set *t)
{
    memset(t, 0, sizeof *t);
    const double pi = 3.14159265358979323846;
    const int lens[TINY_NSEG] = {9, 7};
    size_t i = 0;
    for (int s = 0; s < TINY_NSEG; s++) {
        t->starts[s] = i;
        for (int f = 0; f < lens[s]; f++, i++) {
            double ph = 2.0 * pi * f / 8.0 + 0.3 * s;
            double row[TINY_D] = {sin(ph), cos(ph), 0.5 * sin(2.0 * ph),
                                  0.3 * cos(2.0 * ph) + 0.1 * s, 0.05 * f};
            for (int k = 0; k < TINY_D; k++)
                t->y[i + k * TINY_N] = row[k];
            t->x[i] = cos(ph) + 0.1 * s;
            t->x[i + TINY_N] = sin(ph) + 0.1 * f / 8.0;
        }
    }
    for (int k = 0; k < TINY_D; k++) {
        double m = 0.0;
        for (size_t r = 0; r < TINY_N; r++)
            m += t->y[r + k * TINY_N];
        m /= TINY_N;
        t->mean[k] = m;
        for (size_t r = 0; r < TINY_N; r++)
            t->y[r + k * TINY_N] -= m;
    }
    t->hyp.fy.gamma = 1.0;
    t->hyp.fy.beta = exp(1.0);
    t->hyp.fx.a_rbf = 0.1;
    t->hyp.fx.gamma = 1.0;
    t->hyp.fx.a_lin = 0.9;
    t->hyp.fx.beta = exp(1.0);
    t->data.y = t->y;
    t->data.n = TINY_N;
    t->data.d = TINY_D;
    t->data.ldy = TINY_N;
    t->data.starts = t->starts;
    t->data.nseg = TINY_NSEG;
}
