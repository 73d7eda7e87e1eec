/* proto_skeleton.c - hello's skeleton description and forward kinematics from it. */
#include "proto_skeleton.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <jansson.h>

static int get_vec3(const json_t *a, double out[3])
{
    if (!json_is_array(a) || json_array_size(a) != 3)
        return -1;
    for (int i = 0; i < 3; i++) {
        const json_t *v = json_array_get(a, (size_t)i);
        if (!json_is_number(v) || !isfinite(json_number_value(v)))
            return -1;
        out[i] = json_number_value(v);
    }
    return 0;
}

static int valid_order(const char *o)
{
    return strlen(o) == 3 && strchr(o, 'X') && strchr(o, 'Y') && strchr(o, 'Z');
}

st_status proto_skeleton_from_hello(const char *text, size_t len, proto_skeleton *sk, st_error *err)
{
    json_error_t je;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!root)
        return st_fail(err, ST_EPARSE, je.line, "hello: %s", je.text);
    st_status rc = ST_OK;
    const json_t *skel = json_object_get(root, "skeleton");
    const json_t *joints = json_object_get(skel, "joints");
    const json_t *dofs = json_object_get(skel, "dofs");
    memset(sk, 0, sizeof *sk);
    if (!json_is_array(joints) || !json_is_array(dofs)) {
        rc = st_fail(err, ST_EFORMAT, 0, "hello: skeleton.joints / skeleton.dofs missing");
        goto out;
    }
    size_t nj = json_array_size(joints), nd = json_array_size(dofs);
    if (nj < 1 || nj > PROTO_SKEL_MAX_JOINTS || nd > PROTO_SKEL_MAX_DOFS) {
        rc = st_fail(err, ST_ERANGE, 0, "hello: %zu joints / %zu dofs not supported", nj, nd);
        goto out;
    }
    sk->njoints = (int)nj;
    sk->ndof = (int)nd;
    for (size_t j = 0; j < nj; j++) {
        const json_t *o = json_array_get(joints, j);
        proto_skel_joint *pj = &sk->joints[j];
        const char *name = json_string_value(json_object_get(o, "name"));
        const char *order = json_string_value(json_object_get(o, "order"));
        const json_t *parent = json_object_get(o, "parent");
        if (!name || !order || !valid_order(order) || !json_is_integer(parent) ||
            json_integer_value(parent) < -1 || json_integer_value(parent) >= (json_int_t)j ||
            (j == 0) != (json_integer_value(parent) == -1) ||
            get_vec3(json_object_get(o, "offset"), pj->offset) ||
            get_vec3(json_object_get(o, "fixed"), pj->fixed)) {
            rc = st_fail(err, ST_EFORMAT, 0, "hello: joint %zu is malformed", j);
            goto out;
        }
        snprintf(pj->name, sizeof pj->name, "%s", name);
        memcpy(pj->order, order, 4);
        pj->parent = (int)json_integer_value(parent);
        const json_t *end = json_object_get(o, "end");
        pj->has_end = end && get_vec3(end, pj->end) == 0;
    }
    for (size_t i = 0; i < nd; i++) {
        const json_t *o = json_array_get(dofs, i);
        proto_skel_dof *d = &sk->dofs[i];
        const char *name = json_string_value(json_object_get(o, "name"));
        const char *kind = json_string_value(json_object_get(o, "kind"));
        const char *axis = json_string_value(json_object_get(o, "axis"));
        const json_t *joint = json_object_get(o, "joint");
        if (!name || !kind || !axis || strlen(axis) != 1 || axis[0] < 'x' || axis[0] > 'z' ||
            !json_is_integer(joint) || json_integer_value(joint) < 0 ||
            json_integer_value(joint) >= (json_int_t)nj ||
            (strcmp(kind, "rotation") != 0 && strcmp(kind, "translation") != 0)) {
            rc = st_fail(err, ST_EFORMAT, 0, "hello: dof %zu is malformed", i);
            goto out;
        }
        snprintf(d->name, sizeof d->name, "%s", name);
        d->joint = (int)json_integer_value(joint);
        d->rotation = strcmp(kind, "rotation") == 0;
        d->axis = axis[0] - 'x';
        d->min = json_number_value(json_object_get(o, "min"));
        d->max = json_number_value(json_object_get(o, "max"));
        if (!d->rotation && d->joint != 0) {
            rc = st_fail(err, ST_EFORMAT, 0, "hello: translation dof %zu not on the root", i);
            goto out;
        }
    }
out:
    json_decref(root);
    return rc;
}

static void mul3(const double a[9], const double b[9], double out[9])
{
    double r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(out, r, sizeof r);
}

static void elementary(int axis, double a, double m[9])
{
    double c = cos(a), s = sin(a);
    static const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(m, id, sizeof id);
    int p = (axis + 1) % 3, q = (axis + 2) % 3; /* the plane the rotation turns */
    m[3 * p + p] = c;
    m[3 * p + q] = -s;
    m[3 * q + p] = s;
    m[3 * q + q] = c;
}

/* World rotations (row-major) and positions of all joints. */
static void fk_all(const proto_skeleton *sk, const float *q, double pos[][3], double rot[][9])
{
    double ang[PROTO_SKEL_MAX_JOINTS][3], trans[3] = {0, 0, 0};
    for (int j = 0; j < sk->njoints; j++)
        memcpy(ang[j], sk->joints[j].fixed, sizeof ang[j]);
    for (int i = 0; i < sk->ndof; i++) {
        const proto_skel_dof *d = &sk->dofs[i];
        if (d->rotation)
            ang[d->joint][d->axis] = (double)q[i];
        else
            trans[d->axis] = (double)q[i];
    }
    for (int j = 0; j < sk->njoints; j++) {
        const proto_skel_joint *pj = &sk->joints[j];
        double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, e[9];
        for (int k = 0; k < 3; k++) {
            int ax = pj->order[k] - 'X';
            elementary(ax, ang[j][ax], e);
            mul3(r, e, r);
        }
        if (pj->parent < 0) {
            for (int i = 0; i < 3; i++)
                pos[j][i] = trans[i] + pj->offset[i];
            memcpy(rot[j], r, sizeof r);
        } else {
            const double *pr = rot[pj->parent];
            for (int i = 0; i < 3; i++)
                pos[j][i] = pos[pj->parent][i] + pr[3 * i] * pj->offset[0] +
                            pr[3 * i + 1] * pj->offset[1] + pr[3 * i + 2] * pj->offset[2];
            mul3(pr, r, rot[j]);
        }
    }
}

void proto_skeleton_fk(const proto_skeleton *sk, const float *q, double pos[][3])
{
    double rot[PROTO_SKEL_MAX_JOINTS][9];
    fk_all(sk, q, pos, rot);
}

int proto_skeleton_end(const proto_skeleton *sk, const float *q, int j, double out[3])
{
    if (j < 0 || j >= sk->njoints || !sk->joints[j].has_end)
        return 0;
    double pos[PROTO_SKEL_MAX_JOINTS][3], rot[PROTO_SKEL_MAX_JOINTS][9];
    fk_all(sk, q, pos, rot);
    const double *r = rot[j], *e = sk->joints[j].end;
    for (int i = 0; i < 3; i++)
        out[i] = pos[j][i] + r[3 * i] * e[0] + r[3 * i + 1] * e[1] + r[3 * i + 2] * e[2];
    return 1;
}
