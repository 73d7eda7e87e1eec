/* test_proto_terrain.c - terrain messages applied to terrain values: set, add, clear, the
 * feature limit and a bad feature leaving the terrain as it was. */
#include <string.h>

#include "proto_terrain.h"
#include "test.h"

static terrain_feature box(double h)
{
    terrain_feature f = {.kind = TERRAIN_BOX};
    f.u.box = (terrain_box){0.0, 0.0, 0.0, 1.0, 1.0, h};
    return f;
}

static void test_ops(void)
{
    terrain cur, next;
    terrain_init_flat(&cur);
    proto_terrain_msg m = {PROTO_TERRAIN_SET, 2, {box(0.1), box(0.2)}};
    proto_error e;
    CHECK_EQ_INT(proto_terrain_apply(&cur, &m, &next, &e), PROTO_OK);
    CHECK_EQ_INT(next.count, 2);
    CHECK_NEAR(terrain_height(&next, 0.0, 0.0), 0.2, 0);
    cur = next;
    m.op = PROTO_TERRAIN_ADD;
    m.count = 1;
    m.features[0] = box(0.3);
    CHECK_EQ_INT(proto_terrain_apply(&cur, &m, &next, &e), PROTO_OK);
    CHECK_EQ_INT(next.count, 3);
    CHECK_NEAR(terrain_height(&next, 0.0, 0.0), 0.3, 0);
    /* set replaces */
    m.op = PROTO_TERRAIN_SET;
    m.features[0] = box(0.05);
    CHECK_EQ_INT(proto_terrain_apply(&next, &m, &next, &e), PROTO_OK);
    CHECK_EQ_INT(next.count, 1);
    m.op = PROTO_TERRAIN_CLEAR;
    m.count = 0;
    CHECK_EQ_INT(proto_terrain_apply(&next, &m, &next, &e), PROTO_OK);
    CHECK_EQ_INT(next.count, 0);
    /* add to a NULL (flat) terrain */
    m.op = PROTO_TERRAIN_ADD;
    m.count = 1;
    CHECK_EQ_INT(proto_terrain_apply(NULL, &m, &next, &e), PROTO_OK);
    CHECK_EQ_INT(next.count, 1);
}

static void test_errors_change_nothing(void)
{
    terrain cur, next;
    terrain_init_flat(&cur);
    proto_terrain_msg m = {PROTO_TERRAIN_SET, 2, {box(0.1), box(5.0)}};
    CHECK_EQ_INT(terrain_add(&cur, &m.features[0], NULL), ST_OK);
    next = cur;
    proto_error e;
    CHECK_EQ_INT(proto_terrain_apply(&cur, &m, &next, &e), PROTO_E_OUT_OF_RANGE);
    CHECK(strcmp(e.field, "features/1") == 0);
    CHECK(strstr(e.msg, "box.height") != NULL);
    CHECK_EQ_INT(next.count, 1);
    /* More than 32 in total: bad_value on "features", before any is looked at. */
    for (int i = 0; i < TERRAIN_MAX_FEATURES - 1; i++)
        CHECK_EQ_INT(terrain_add(&cur, &m.features[0], NULL), ST_OK);
    CHECK_EQ_INT(cur.count, TERRAIN_MAX_FEATURES);
    m.op = PROTO_TERRAIN_ADD;
    m.count = 1;
    m.features[0] = box(0.1);
    CHECK_EQ_INT(proto_terrain_apply(&cur, &m, &next, &e), PROTO_E_BAD_VALUE);
    CHECK(strcmp(e.field, "features") == 0);
    CHECK(strstr(e.msg, "33 features") != NULL);
}

int main(void)
{
    RUN(test_ops);
    RUN(test_errors_change_nothing);
    return test_summary();
}
