/* proto_terrain.c - terrain messages onto terrain values (see proto_terrain.h). */
#include "proto_terrain.h"

#include <stdio.h>

proto_code proto_terrain_apply(const terrain *cur, const proto_terrain_msg *msg, terrain *next,
                               proto_error *err)
{
    terrain t;
    if (msg->op == PROTO_TERRAIN_ADD && cur)
        t = *cur;
    else
        terrain_init_flat(&t);
    if (msg->op == PROTO_TERRAIN_ADD && t.count + msg->count > TERRAIN_MAX_FEATURES) {
        if (err)
            err->has_seq = 0;
        return proto_fail(err, PROTO_E_BAD_VALUE, "features",
                          "terrain would hold %d features, at most %d", t.count + msg->count,
                          TERRAIN_MAX_FEATURES);
    }
    for (int i = 0; i < msg->count; i++) {
        st_error e = {0, ""};
        st_status st = terrain_add(&t, &msg->features[i], &e);
        if (st != ST_OK) {
            char field[32];
            snprintf(field, sizeof field, "features/%d", i);
            if (err)
                err->has_seq = 0;
            /* A full terrain is a conflict between fields, not one field out of its range. */
            return proto_fail(err,
                              st == ST_ERANGE && t.count < TERRAIN_MAX_FEATURES
                                  ? PROTO_E_OUT_OF_RANGE
                                  : PROTO_E_BAD_VALUE,
                              field, "%s", e.msg);
        }
    }
    *next = t;
    return PROTO_OK;
}
