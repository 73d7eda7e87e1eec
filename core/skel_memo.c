/* skel_memo.c - sines and cosines of joint angles kept for repeated forward kinematics (see
 * skel_memo.h). An angle is looked up by its bits, not by ==, so -0 and +0 (whose sines
 * differ in sign) and NaNs stay apart. */
#include "skel_memo.h"

#include <math.h>
#include <string.h>

#include "rot3.h"

void skel_memo_init(skel_memo *m)
{
    memset(m->used, 0, sizeof m->used);
    memset(m->next, 0, sizeof m->next);
    memset(m->rused, 0, sizeof m->rused);
    memset(m->rnext, 0, sizeof m->rnext);
}

/* The entry of angle bits on joint j's axis, or -1. */
static int find(const skel_memo *m, int j, int axis, uint64_t bits)
{
    for (int w = 0; w < m->used[j][axis]; w++)
        if (m->key[j][axis][w] == bits)
            return w;
    return -1;
}

/* cos a and sin a as one sincos call: kept out of line, because where the compiler copies the
 * miss path into several branches it emits separate cos and sin calls (same values, 1.6x the
 * time). */
__attribute__((noinline)) static void cos_sin(double a, double cs[2])
{
    double c = cos(a), s = sin(a);
    cs[0] = c;
    cs[1] = s;
}

/* Stores (c, s) for angle bits in the next entry of joint j's axis; returns the entry. */
static int insert(skel_memo *m, int j, int axis, uint64_t bits, double c, double s)
{
    int w = m->next[j][axis], n = m->used[j][axis];
    m->key[j][axis][w] = bits;
    m->c[j][axis][w] = c;
    m->s[j][axis][w] = s;
    m->next[j][axis] = (unsigned char)((w + 1) % SKEL_MEMO_WAYS);
    if (n < SKEL_MEMO_WAYS)
        m->used[j][axis] = (unsigned char)(n + 1);
    return w;
}

void skel_memo_cos_sin(skel_memo *m, int j, int axis, double a, double *c, double *s)
{
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    int w = find(m, j, axis, bits);
    if (w < 0) {
        double cs[2];
        cos_sin(a, cs);
        w = insert(m, j, axis, bits, cs[0], cs[1]);
    }
    *c = m->c[j][axis][w];
    *s = m->s[j][axis][w];
}

void skel_memo_put(skel_memo *m, int j, int axis, double a, double c, double s)
{
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    if (find(m, j, axis, bits) < 0)
        (void)insert(m, j, axis, bits, c, s);
}

void skel_memo_local_rotation(skel_memo *m, int j, const double dof[SKEL_NDOF], double R[9])
{
    double ang[3], c[3], s[3];
    uint64_t bits[3];
    skel_joint_angles(j, dof, ang);
    memcpy(bits, ang, sizeof bits);
    int n = m->rused[j];
    for (int w = 0; w < n; w++) {
        const uint64_t *k = m->rkey[j][w];
        if (k[0] == bits[0] && k[1] == bits[1] && k[2] == bits[2]) {
            memcpy(R, m->R[j][w], sizeof m->R[j][w]);
            return;
        }
    }
    for (int a = 0; a < 3; a++)
        skel_memo_cos_sin(m, j, a, ang[a], &c[a], &s[a]);
    rot3_from_euler_cs(skel_joint(j)->order, c, s, R);
    int w = m->rnext[j];
    memcpy(m->rkey[j][w], bits, sizeof bits);
    memcpy(m->R[j][w], R, sizeof m->R[j][w]);
    m->rnext[j] = (unsigned char)((w + 1) % SKEL_MEMO_WAYS);
    if (n < SKEL_MEMO_WAYS)
        m->rused[j] = (unsigned char)(n + 1);
}

void skel_memo_fk_chain(skel_memo *m, const double dof[SKEL_NDOF], int j, skel_pose *out)
{
    int chain[SKEL_NJOINTS], n = 0;
    for (int k = j; k >= 0 && n < SKEL_NJOINTS; k = skel_joint(k)->parent)
        chain[n++] = k;
    while (n-- > 0) {
        double L[9];
        skel_memo_local_rotation(m, chain[n], dof, L);
        skel_fk_joint(chain[n], dof, L, out);
    }
}
