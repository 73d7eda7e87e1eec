/* ctl_foot.c - footsteps on terrain (see ctl_foot.h). */
#include "ctl_foot.h"

#include <math.h>
#include <string.h>

#include "skel.h"

enum { FOOT_SCAN = 81 }; /* samples over +-0.4 m, 1 cm apart */

void foot_place(const terrain *t, double dir, double next[3])
{
    double ux = sin(dir), uz = cos(dir), h[FOOT_SCAN];
    for (int i = 0; i < FOOT_SCAN; i++) {
        double s = -0.4 + 0.01 * i;
        h[i] = terrain_height(t, next[0] + s * ux, next[2] + s * uz);
    }
    /* Level run containing the ankle sample (index 40) or, if the ankle sits on an edge, the
     * one the sole covers most. */
    int best_lo = 40, best_hi = 40, best_cover = -1;
    for (int i = 0; i < FOOT_SCAN;) {
        int j = i;
        while (j + 1 < FOOT_SCAN && fabs(h[j + 1] - h[i]) < 1e-3)
            j++;
        int lo_s = 40 - (int)lround(FOOT_HEEL_BACK * 100),
            hi_s = 40 + (int)lround(FOOT_TOE_AHEAD * 100);
        int cover = (j < hi_s ? j : hi_s) - (i > lo_s ? i : lo_s);
        if (cover > best_cover) {
            best_cover = cover;
            best_lo = i;
            best_hi = j;
        }
        i = j + 1;
    }
    double lo = -0.4 + 0.01 * best_lo, hi = -0.4 + 0.01 * best_hi; /* run, relative to ankle */
    double shift = 0.0;
    if (hi - lo >= FOOT_HEEL_BACK + FOOT_TOE_AHEAD) {
        if (-FOOT_HEEL_BACK < lo)
            shift = lo + FOOT_HEEL_BACK + 0.01;
        else if (FOOT_TOE_AHEAD > hi)
            shift = hi - FOOT_TOE_AHEAD - 0.01;
    } else {
        shift = 0.5 * (lo + hi) - 0.5 * (FOOT_TOE_AHEAD - FOOT_HEEL_BACK);
    }
    next[0] += shift * ux;
    next[2] += shift * uz;
    next[1] = terrain_height(t, next[0] + 0.5 * (FOOT_TOE_AHEAD - FOOT_HEEL_BACK) * ux,
                             next[2] + 0.5 * (FOOT_TOE_AHEAD - FOOT_HEEL_BACK) * uz);
}

void foot_place_keep(const terrain *t, double p[3])
{
    p[1] = terrain_height(t, p[0], p[2]);
}

double foot_swept_height(const terrain *t, const double p[3], double dir)
{
    static const double ahead[] = {-FOOT_HEEL_BACK, 0.0, 0.07, 0.14, FOOT_TOE_AHEAD, 0.27};
    double ux = sin(dir), uz = cos(dir), hmax = -INFINITY;
    for (size_t i = 0; i < sizeof ahead / sizeof ahead[0]; i++)
        hmax = fmax(hmax, terrain_height(t, p[0] + ahead[i] * ux, p[2] + ahead[i] * uz));
    return hmax;
}

double foot_toe_reach(void)
{
    double dof[SKEL_NDOF] = {0};
    skel_pose p;
    skel_fk(dof, &p);
    skel_foot f;
    skel_foot_points(&p, SKEL_LEFT, &f);
    double d2 = 0.0;
    for (int k = 0; k < 3; k++)
        d2 += (f.toe[k] - f.ankle[k]) * (f.toe[k] - f.ankle[k]);
    double ah = skel_ankle_height();
    return sqrt(fmax(d2 - ah * ah, 0.0));
}

void foot_neutral_features(double f[FEAT_DIM])
{
    memset(f, 0, FEAT_DIM * sizeof f[0]);
    f[FEAT_ROOT_Y] = 0.87;
    f[FEAT_JOINTS + (skel_dof_index("knee_l_flex") - 6)] = 0.15;
    f[FEAT_JOINTS + (skel_dof_index("knee_r_flex") - 6)] = 0.15;
    f[FEAT_JOINTS + (skel_dof_index("elbow_l_flex") - 6)] = -0.2;
    f[FEAT_JOINTS + (skel_dof_index("elbow_r_flex") - 6)] = -0.2;
}
