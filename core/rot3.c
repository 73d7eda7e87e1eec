/*
 * rot3.c - Euler angles to and from rotation matrices, for any Tait-Bryan order.
 *
 * For an order (i, j, k) of distinct axes, R = R_i(a) R_j(b) R_k(c). With e = +1 when
 * (i, j, k) is a cyclic permutation of (x, y, z) and -1 otherwise, the entries give
 * sin b = e R[i][k] and tan a = -e R[j][k] / R[k][k]. The last angle is then read from
 * M = (R_i(a) R_j(b))^T R, which is the elementary rotation R_k(c); doing it this way stays
 * exact at gimbal lock, where a alone is arbitrary and c absorbs the rest.
 */
#include "rot3.h"

int rot3_order_valid(const char *order)
{
    if (!order)
        return 0;
    int a = rot3_axis_of(order[0]), b = a < 0 ? -1 : rot3_axis_of(order[1]),
        c = b < 0 ? -1 : rot3_axis_of(order[2]);
    return c >= 0 && order[3] == '\0' && a != b && b != c && a != c;
}

void rot3_from_euler(const char *order, const double angles[3], double R[9])
{
    double E[9];
    int ax = rot3_axis_of(order[0]);
    rot3_axis(ax, angles[ax], R);
    for (int n = 1; n < 3; n++) {
        ax = rot3_axis_of(order[n]);
        rot3_axis(ax, angles[ax], E);
        rot3_mul(R, E, R);
    }
}

double rot3_unwrap(double a, double ref)
{
    const double two_pi = 6.283185307179586476925;
    return a - two_pi * nearbyint((a - ref) / two_pi);
}

static void first_solution(int i, int j, int k, const double R[9], double out[3])
{
    double e = (j == (i + 1) % 3) ? 1.0 : -1.0;
    double sb = e * R[3 * i + k];
    sb = sb > 1.0 ? 1.0 : sb < -1.0 ? -1.0 : sb;
    double a = atan2(-e * R[3 * j + k], R[3 * k + k]);
    double b = asin(sb);
    double A[9], B[9], M[9];
    rot3_axis(i, a, A);
    rot3_axis(j, b, B);
    rot3_mul(A, B, A);
    /* M = A^T R */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            M[3 * r + c] = A[r] * R[c] + A[3 + r] * R[3 + c] + A[6 + r] * R[6 + c];
    int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    out[i] = a;
    out[j] = b;
    out[k] = atan2(M[3 * k2 + k1], M[3 * k1 + k1]);
}

void rot3_to_euler(const char *order, const double R[9], const double *ref, double angles[3])
{
    const double pi = 3.141592653589793238463;
    int i = rot3_axis_of(order[0]), j = rot3_axis_of(order[1]), k = rot3_axis_of(order[2]);
    double s1[3] = {0.0, 0.0, 0.0};
    first_solution(i, j, k, R, s1);
    if (!ref) {
        for (int n = 0; n < 3; n++)
            angles[n] = s1[n];
        return;
    }
    /* The other solution: (a + pi, pi - b, c + pi). Pick whichever lands nearer ref. */
    double s2[3] = {0.0, 0.0, 0.0};
    s2[i] = s1[i] + pi;
    s2[j] = pi - s1[j];
    s2[k] = s1[k] + pi;
    double d1 = 0.0, d2 = 0.0;
    for (int n = 0; n < 3; n++) {
        s1[n] = rot3_unwrap(s1[n], ref[n]);
        s2[n] = rot3_unwrap(s2[n], ref[n]);
        d1 += (s1[n] - ref[n]) * (s1[n] - ref[n]);
        d2 += (s2[n] - ref[n]) * (s2[n] - ref[n]);
    }
    for (int n = 0; n < 3; n++)
        angles[n] = d2 < d1 ? s2[n] : s1[n];
}
