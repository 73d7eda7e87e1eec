/* STAND-IN: delete this file when core/skel.c lands in main (branch foundation owns it).
 *
 * standin_skel.c - a minimal implementation of the core/skel.h table functions so that the
 * server can describe the skeleton in `hello` before the real table is merged. The joints and
 * offsets are the CMU subject-16 data skeleton (data/mocap/SOURCE.md section 3, cm -> m); the
 * 31-DOF reduction follows DESIGN.md section 2 (root 6, spine 3, neck 2, per side hip 3,
 * knee 1, ankle 2, shoulder 3, elbow 1). The real core/skel.c is the authority: nothing in the
 * server depends on these particular names or limits, only on skel.h.
 */
#if defined(__has_include)
#if __has_include("../core/skel.c")
#error "core/skel.c exists now: delete server/standin_skel.c"
#endif
#endif

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "skel.h"

#define PI_ 3.14159265358979323846

/* name, joint, kind, axis, lo, hi */
static const skel_dof_desc standin_dofs[SKEL_NDOF] = {
    {"root_x", SKEL_J_ROOT, SKEL_TRANSLATION, 0, -1000.0, 1000.0},
    {"root_y", SKEL_J_ROOT, SKEL_TRANSLATION, 1, -10.0, 10.0},
    {"root_z", SKEL_J_ROOT, SKEL_TRANSLATION, 2, -1000.0, 1000.0},
    {"root_yaw", SKEL_J_ROOT, SKEL_ROTATION, 1, -1e4, 1e4},
    {"root_pitch", SKEL_J_ROOT, SKEL_ROTATION, 0, -PI_ / 2, PI_ / 2},
    {"root_roll", SKEL_J_ROOT, SKEL_ROTATION, 2, -PI_ / 2, PI_ / 2},
    {"hip_l_flex", SKEL_J_FEMUR_L, SKEL_ROTATION, 0, -2.2, 1.2},
    {"hip_l_abd", SKEL_J_FEMUR_L, SKEL_ROTATION, 2, -1.0, 1.0},
    {"hip_l_rot", SKEL_J_FEMUR_L, SKEL_ROTATION, 1, -1.0, 1.0},
    {"knee_l_flex", SKEL_J_TIBIA_L, SKEL_ROTATION, 0, -0.1, 2.6},
    {"ankle_l_flex", SKEL_J_FOOT_L, SKEL_ROTATION, 0, -1.0, 1.0},
    {"ankle_l_inv", SKEL_J_FOOT_L, SKEL_ROTATION, 2, -0.6, 0.6},
    {"hip_r_flex", SKEL_J_FEMUR_R, SKEL_ROTATION, 0, -2.2, 1.2},
    {"hip_r_abd", SKEL_J_FEMUR_R, SKEL_ROTATION, 2, -1.0, 1.0},
    {"hip_r_rot", SKEL_J_FEMUR_R, SKEL_ROTATION, 1, -1.0, 1.0},
    {"knee_r_flex", SKEL_J_TIBIA_R, SKEL_ROTATION, 0, -0.1, 2.6},
    {"ankle_r_flex", SKEL_J_FOOT_R, SKEL_ROTATION, 0, -1.0, 1.0},
    {"ankle_r_inv", SKEL_J_FOOT_R, SKEL_ROTATION, 2, -0.6, 0.6},
    {"spine_flex", SKEL_J_SPINE, SKEL_ROTATION, 0, -1.0, 1.0},
    {"spine_bend", SKEL_J_SPINE, SKEL_ROTATION, 2, -0.8, 0.8},
    {"spine_twist", SKEL_J_SPINE, SKEL_ROTATION, 1, -1.0, 1.0},
    {"neck_flex", SKEL_J_HEAD, SKEL_ROTATION, 0, -1.0, 1.0},
    {"neck_twist", SKEL_J_HEAD, SKEL_ROTATION, 1, -1.2, 1.2},
    {"shoulder_l_flex", SKEL_J_UPPERARM_L, SKEL_ROTATION, 0, -3.2, 1.5},
    {"shoulder_l_abd", SKEL_J_UPPERARM_L, SKEL_ROTATION, 2, -1.6, 3.2},
    {"shoulder_l_rot", SKEL_J_UPPERARM_L, SKEL_ROTATION, 1, -1.6, 1.6},
    {"elbow_l_flex", SKEL_J_FOREARM_L, SKEL_ROTATION, 0, -2.7, 0.1},
    {"shoulder_r_flex", SKEL_J_UPPERARM_R, SKEL_ROTATION, 0, -3.2, 1.5},
    {"shoulder_r_abd", SKEL_J_UPPERARM_R, SKEL_ROTATION, 2, -3.2, 1.6},
    {"shoulder_r_rot", SKEL_J_UPPERARM_R, SKEL_ROTATION, 1, -1.6, 1.6},
    {"elbow_r_flex", SKEL_J_FOREARM_R, SKEL_ROTATION, 0, -2.7, 0.1},
};

/* name, parent, offset (m), order, fixed, first_dof, ndof, has_end, end (m) */
static const skel_joint_desc standin_joints[SKEL_NJOINTS] = {
    {"torso", -1, {0, 0, 0}, "YXZ", {0, 0, 0}, 0, 6, 0, {0, 0, 0}},
    {"femurl", 0, {0.11446, 0, 0}, "ZXY", {0, 0, 0}, 6, 3, 0, {0, 0, 0}},
    {"tibial", 1, {0, -0.420304, 0}, "ZXY", {0, 0, 0}, 9, 1, 0, {0, 0, 0}},
    {"footl", 2, {0, -0.399302, 0}, "ZXY", {0, 0, 0}, 10, 2, 0, {0, 0, 0}},
    {"toesl", 3, {0, 0, 0.117758}, "ZXY", {0, 0, 0}, 12, 0, 1, {0, 0, 0.05}},
    {"femurr", 0, {-0.11446, 0, 0}, "ZXY", {0, 0, 0}, 12, 3, 0, {0, 0, 0}},
    {"tibiar", 5, {0, -0.420304, 0}, "ZXY", {0, 0, 0}, 15, 1, 0, {0, 0, 0}},
    {"footr", 6, {0, -0.399302, 0}, "ZXY", {0, 0, 0}, 16, 2, 0, {0, 0, 0}},
    {"toesr", 7, {0, 0, 0.117758}, "ZXY", {0, 0, 0}, 18, 0, 1, {0, 0, 0.05}},
    {"shoulder", 0, {0, 0.112556, -0.05}, "ZXY", {0, 0, 0}, 18, 3, 0, {0, 0, 0}},
    {"head", 9, {0, 0.437993, 0}, "ZXY", {0, 0, 0}, 21, 2, 1, {0, 0.05, 0}},
    {"lclavicle", 9, {0, 0.39863, 0}, "ZXY", {0, 0, 0}, 23, 0, 0, {0, 0, 0}},
    {"upperarml", 11, {0.173806, 0.049583, 0}, "ZXY", {0, 0, 0}, 23, 3, 0, {0, 0, 0}},
    {"forearml", 12, {0, -0.275613, 0}, "ZXY", {0, 0, 0}, 26, 1, 0, {0, 0, 0}},
    {"handl", 13, {0, -0.26933, 0}, "ZXY", {0, 0, 0}, 27, 0, 1, {0, -0.05, 0}},
    {"rclavicle", 9, {0, 0.39863, 0}, "ZXY", {0, 0, 0}, 27, 0, 0, {0, 0, 0}},
    {"upperarmr", 15, {-0.173806, 0.049583, 0}, "ZXY", {0, 0, 0}, 27, 3, 0, {0, 0, 0}},
    {"forearmr", 16, {0, -0.275613, 0}, "ZXY", {0, 0, 0}, 30, 1, 0, {0, 0, 0}},
    {"handr", 17, {0, -0.26933, 0}, "ZXY", {0, 0, 0}, 31, 0, 1, {0, -0.05, 0}},
};

const skel_dof_desc *skel_dof(int i)
{
    return (i >= 0 && i < SKEL_NDOF) ? &standin_dofs[i] : NULL;
}

const skel_joint_desc *skel_joint(int j)
{
    return (j >= 0 && j < SKEL_NJOINTS) ? &standin_joints[j] : NULL;
}

int skel_joint_index(const char *name)
{
    for (int j = 0; j < SKEL_NJOINTS; j++)
        if (strcmp(standin_joints[j].name, name) == 0)
            return j;
    return -1;
}

int skel_dof_index(const char *name)
{
    for (int i = 0; i < SKEL_NDOF; i++)
        if (strcmp(standin_dofs[i].name, name) == 0)
            return i;
    return -1;
}

static void mat_mul(const double a[9], const double b[9], double out[9])
{
    double r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(out, r, sizeof r);
}

static void axis_rot(int axis, double a, double m[9])
{
    double c = cos(a), s = sin(a);
    memset(m, 0, 9 * sizeof m[0]);
    if (axis == 0) {
        m[0] = 1, m[4] = c, m[5] = -s, m[7] = s, m[8] = c;
    } else if (axis == 1) {
        m[4] = 1, m[0] = c, m[2] = s, m[6] = -s, m[8] = c;
    } else {
        m[8] = 1, m[0] = c, m[1] = -s, m[3] = s, m[4] = c;
    }
}

void skel_fk(const double dof[SKEL_NDOF], skel_pose *out)
{
    for (int j = 0; j < SKEL_NJOINTS; j++) {
        const skel_joint_desc *jd = &standin_joints[j];
        double ang[3] = {jd->fixed[0], jd->fixed[1], jd->fixed[2]};
        for (int k = 0; k < jd->ndof; k++) {
            const skel_dof_desc *d = &standin_dofs[jd->first_dof + k];
            if (d->kind == SKEL_ROTATION)
                ang[d->axis] = dof[jd->first_dof + k];
        }
        double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int k = 0; k < 3; k++) {
            double e[9];
            axis_rot(jd->order[k] - 'X', ang[jd->order[k] - 'X'], e);
            mat_mul(r, e, r);
        }
        if (jd->parent < 0) {
            out->pos[j][0] = dof[SKEL_ROOT_X] + jd->offset[0];
            out->pos[j][1] = dof[SKEL_ROOT_Y] + jd->offset[1];
            out->pos[j][2] = dof[SKEL_ROOT_Z] + jd->offset[2];
            memcpy(out->rot[j], r, sizeof r);
        } else {
            const double *pr = out->rot[jd->parent];
            const double *o = jd->offset;
            for (int i = 0; i < 3; i++)
                out->pos[j][i] = out->pos[jd->parent][i] + pr[3 * i] * o[0] + pr[3 * i + 1] * o[1] +
                                 pr[3 * i + 2] * o[2];
            mat_mul(pr, r, out->rot[j]);
        }
    }
}
