/* test_rot3.c - rotation matrices and Euler angles in every order. */
#include "rot3.h"
#include "test.h"

static const char *const orders[6] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

static void test_axis_matrices(void)
{
    /* Right-hand rule: +90 deg about z takes x to y, about x takes y to z, about y z to x. */
    double R[9], v[3];
    rot3_axis(2, 1.5707963267948966, R);
    rot3_apply(R, (double[3]){1, 0, 0}, v);
    CHECK_NEAR(v[0], 0, 1e-15);
    CHECK_NEAR(v[1], 1, 1e-15);
    rot3_axis(0, 1.5707963267948966, R);
    rot3_apply(R, (double[3]){0, 1, 0}, v);
    CHECK_NEAR(v[2], 1, 1e-15);
    rot3_axis(1, 1.5707963267948966, R);
    rot3_apply(R, (double[3]){0, 0, 1}, v);
    CHECK_NEAR(v[0], 1, 1e-15);
    rot3_apply_t(R, v, v);
    CHECK_NEAR(v[2], 1, 1e-15);
}

static void test_order_is_intrinsic_left_to_right(void)
{
    /* "ZXY" means Rz * Rx * Ry. */
    double a[3] = {0.3, -0.7, 1.1}, R[9], Z[9], X[9], Y[9], P[9];
    rot3_from_euler("ZXY", a, R);
    rot3_axis(2, a[2], Z);
    rot3_axis(0, a[0], X);
    rot3_axis(1, a[1], Y);
    rot3_mul(Z, X, P);
    rot3_mul(P, Y, P);
    for (int n = 0; n < 9; n++)
        CHECK_NEAR(R[n], P[n], 1e-15);
    CHECK(rot3_order_valid("YXZ") && !rot3_order_valid("XXZ") && !rot3_order_valid("XY") &&
          !rot3_order_valid("XYZW"));
}

static void test_roundtrip_all_orders(void)
{
    for (int o = 0; o < 6; o++) {
        for (int t = 0; t < 200; t++) {
            /* A deterministic spread of angles, middle angle inside (-pi/2, pi/2). */
            double a[3], R[9], back[3], R2[9];
            for (int k = 0; k < 3; k++)
                a[k] = 3.0 * sin(0.37 * t + 1.3 * k + o);
            a[rot3_axis_of(orders[o][1])] *= 0.5;
            rot3_from_euler(orders[o], a, R);
            rot3_to_euler(orders[o], R, NULL, back);
            for (int k = 0; k < 3; k++)
                CHECK_NEAR(back[k], a[k], 1e-9);
            /* With a reference 2*pi away, the result follows the reference. */
            double ref[3] = {a[0] + 6.283185307179586, a[1] - 6.283185307179586, a[2]};
            rot3_to_euler(orders[o], R, ref, back);
            for (int k = 0; k < 3; k++)
                CHECK_NEAR(back[k], ref[k], 1e-9);
            rot3_from_euler(orders[o], back, R2);
            for (int n = 0; n < 9; n++)
                CHECK_NEAR(R2[n], R[n], 1e-12);
        }
    }
}

static void test_second_branch_and_gimbal(void)
{
    /* A middle angle past 90 deg comes back on the other branch without a reference and on
     * the original one with it. */
    double a[3] = {0.2, 0.1, 0}, R[9], back[3], R2[9];
    a[0] = 2.0; /* ZXY: x is the middle angle */
    rot3_from_euler("ZXY", a, R);
    rot3_to_euler("ZXY", R, NULL, back);
    CHECK(fabs(back[0]) <= 1.5707963267948966);
    rot3_from_euler("ZXY", back, R2);
    for (int n = 0; n < 9; n++)
        CHECK_NEAR(R2[n], R[n], 1e-12);
    rot3_to_euler("ZXY", R, a, back);
    for (int k = 0; k < 3; k++)
        CHECK_NEAR(back[k], a[k], 1e-9);
    /* Gimbal lock: the matrix is still reproduced exactly. */
    double g[3] = {0.4, 1.5707963267948966, -0.9};
    rot3_from_euler("XYZ", g, R);
    rot3_to_euler("XYZ", R, NULL, back);
    rot3_from_euler("XYZ", back, R2);
    for (int n = 0; n < 9; n++)
        CHECK_NEAR(R2[n], R[n], 1e-7);
}

static void test_unwrap(void)
{
    CHECK_NEAR(rot3_unwrap(3.1, -3.1), 3.1 - 6.283185307179586, 1e-15);
    CHECK_NEAR(rot3_unwrap(0.5, 20.0), 0.5 + 3 * 6.283185307179586, 1e-12);
    CHECK_NEAR(rot3_unwrap(-1.0, -1.2), -1.0, 0);
}

int main(void)
{
    RUN(test_axis_matrices);
    RUN(test_order_is_intrinsic_left_to_right);
    RUN(test_roundtrip_all_orders);
    RUN(test_second_branch_and_gimbal);
    RUN(test_unwrap);
    return test_summary();
}
