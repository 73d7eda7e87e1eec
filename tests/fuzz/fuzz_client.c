/* fuzz_client.c - libFuzzer target for the client-side decoders of pose.v1: the binary frame
 * (proto_frame_decode_binary) and hello's skeleton (proto_skeleton_from_hello) followed by
 * forward kinematics from it. A game client runs them on whatever the network delivers, so
 * they must fail cleanly on anything.
 *
 * Build and run: tests/sh/fuzz.sh; seeds: a real hello and binary frame (tests/fuzz/seeds/).
 * Checks: no sanitizer report; a decoded frame keeps its header fields; an accepted skeleton
 * satisfies what the FK loop indexes by (parents before children, DOFs on existing joints,
 * axes 0..2, orders a permutation of XYZ).
 */
#include <stdint.h>
#include <string.h>

#include "proto_frame.h"
#include "proto_skeleton.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define REQUIRE(cond)                                                                              \
    do {                                                                                           \
        if (!(cond))                                                                               \
            __builtin_trap();                                                                      \
    } while (0)

static proto_skeleton sk; /* large: keep it off the stack */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    proto_frame f;
    st_error err;
    float q[PROTO_SKEL_MAX_DOFS];
    memset(q, 0, sizeof q);
    if (proto_frame_decode_binary(data, size, &f, &err) == ST_OK) {
        REQUIRE(size >= PROTO_FRAME_HEADER_BYTES + 4u * (size_t)f.ndof);
        REQUIRE(data[0] == 'P' && data[1] == 'F' && data[2] == 1 && data[3] == 1);
        memcpy(q, f.q, sizeof f.q);
    } else {
        REQUIRE(err.msg[0] != '\0');
    }

    if (proto_skeleton_from_hello((const char *)data, size, &sk, &err) != ST_OK) {
        REQUIRE(err.msg[0] != '\0');
        return 0;
    }
    REQUIRE(sk.njoints >= 1 && sk.njoints <= PROTO_SKEL_MAX_JOINTS);
    REQUIRE(sk.ndof >= 0 && sk.ndof <= PROTO_SKEL_MAX_DOFS);
    for (int j = 0; j < sk.njoints; j++) {
        const proto_skel_joint *pj = &sk.joints[j];
        REQUIRE(pj->parent >= -1 && pj->parent < j && (j == 0) == (pj->parent == -1));
        REQUIRE(strlen(pj->order) == 3 && strchr(pj->order, 'X') && strchr(pj->order, 'Y') &&
                strchr(pj->order, 'Z'));
        REQUIRE(memchr(pj->name, '\0', sizeof pj->name));
    }
    for (int i = 0; i < sk.ndof; i++) {
        const proto_skel_dof *d = &sk.dofs[i];
        REQUIRE(d->joint >= 0 && d->joint < sk.njoints && d->axis >= 0 && d->axis <= 2);
        REQUIRE(d->rotation || d->joint == 0);
    }
    double pos[PROTO_SKEL_MAX_JOINTS][3], end[3];
    proto_skeleton_fk(&sk, q, pos);
    for (int j = 0; j < sk.njoints; j++)
        (void)proto_skeleton_end(&sk, q, j, end);
    REQUIRE(proto_skeleton_end(&sk, q, -1, end) == 0 &&
            proto_skeleton_end(&sk, q, sk.njoints, end) == 0);
    return 0;
}
