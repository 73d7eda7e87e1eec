/* ctl_gen.c - one GPDM walking step (see ctl_gen.h). */
#include "ctl_gen.h"

#include <math.h>
#include <string.h>

#include "skel.h"

static void heights(const double f[FEAT_DIM], double toe[2], double ankle[2], double hz[2][2])
{
    double dof[SKEL_NDOF];
    feat_frame_to_dof(f, 0.0, 0.0, 0.0, dof);
    skel_pose p;
    skel_fk_chain(dof, SKEL_J_TOES_L, &p);
    skel_fk_chain(dof, SKEL_J_TOES_R, &p);
    for (int side = 0; side < 2; side++) {
        skel_foot sf;
        skel_foot_points(&p, side, &sf);
        toe[side] = sf.toe[1];
        ankle[side] = sf.heel[1];
        if (hz) {
            hz[side][0] = sf.ankle[0];
            hz[side][1] = sf.ankle[2];
        }
    }
}

void gen_foot_heights(const double f[FEAT_DIM], double *hl, double *hr)
{
    double dof[SKEL_NDOF];
    feat_frame_to_dof(f, 0.0, 0.0, 0.0, dof); /* heights do not depend on x, z or yaw */
    skel_pose p;
    skel_fk_chain(dof, SKEL_J_TOES_L, &p);
    skel_fk_chain(dof, SKEL_J_TOES_R, &p);
    skel_foot sf;
    skel_foot_points(&p, SKEL_LEFT, &sf);
    *hl = sf.toe[1];
    skel_foot_points(&p, SKEL_RIGHT, &sf);
    *hr = sf.toe[1];
}

int gen_lower_foot(const double f[FEAT_DIM])
{
    double hl, hr;
    gen_foot_heights(f, &hl, &hr);
    return hl <= hr ? SKEL_LEFT : SKEL_RIGHT;
}

st_status gen_step_make(const gpdm_model *m, gpdm_ws *ws, const double start[FEAT_DIM], int stance,
                        double fps, gen_step *out)
{
    if (m->q != 4 || m->d != FEAT_DIM)
        return ST_EINVAL;
    out->stance = stance;
    out->seed_frame = gpdm_nearest_frame(m, start);
    st_status st = gpdm_latent_for_pose(m, start, 0, out->x[0], NULL, ws);
    if (st != ST_OK)
        return st;
    double xn[4];
    if ((st = gpdm_g(m, out->x[0], xn, &out->var, ws)) != ST_OK)
        return st;
    if ((st = gpdm_f(m, out->x[0], out->feat[0], NULL, ws)) != ST_OK)
        return st;
    double h[GEN_MAX_FRAMES + 1][2], heel[GEN_MAX_FRAMES + 1][2];
    double hz[GEN_MAX_FRAMES + 1][2][2]; /* ankle x, z relative to the root */
    heights(out->feat[0], h[0], heel[0], hz[0]);
    int rise = 0, k = 0;
    out->forced = 1;
    for (int t = 1; t <= GEN_MAX_FRAMES; t++) {
        if ((st = gpdm_g(m, out->x[t - 1], out->x[t], NULL, ws)) != ST_OK)
            return st;
        if ((st = gpdm_f(m, out->x[t], out->feat[t], NULL, ws)) != ST_OK)
            return st;
        heights(out->feat[t], h[t], heel[t], hz[t]);
        rise = h[t][stance] > h[t - 1][stance] + GEN_RISE ? rise + 1 : 0;
        k = t;
        if (rise >= 3 && t >= GEN_MIN_FRAMES) {
            out->forced = 0;
            break;
        }
    }
    out->k = k;
    /* Landing of the swing foot (a few frames before the other foot's toe-off): the first
     * frame of the step's later part with its heel down and the foot all but still in the
     * world (its motion relative to the root cancels the root's). */
    int sw = 1 - stance, land = k, peak = 0;
    for (int t = 1; t <= k; t++)
        if (heel[t][sw] > heel[peak][sw])
            peak = t; /* landing comes after the swing's highest point */
    for (int t = peak > k / 3 ? peak : k / 3; t < k; t++) {
        const double *f = out->feat[t];
        double vx = (hz[t + 1][sw][0] - hz[t][sw][0]) * fps + f[FEAT_VEL_LAT];
        double vz = (hz[t + 1][sw][1] - hz[t][sw][1]) * fps + f[FEAT_VEL_FWD];
        if (heel[t][sw] <= GEN_LAND && vx * vx + vz * vz <= GEN_LAND_SPEED * GEN_LAND_SPEED) {
            land = t;
            break;
        }
    }
    out->land = land < 1 ? 1 : land;
    return ST_OK;
}
