/* test_srv_limits.c - token bucket, per-address counts, Origin allowlist. */
#include <stdio.h>
#include <string.h>

#include "srv_limits.h"
#include "test.h"

static void test_bucket(void)
{
    srv_bucket b;
    srv_bucket_init(&b, 10.0, 5.0, 0);
    int took = 0;
    for (int i = 0; i < 20; i++)
        took += srv_bucket_take(&b, 0);
    CHECK_EQ_INT(took, 5);                              /* the burst */
    CHECK_EQ_INT(srv_bucket_take(&b, 50000000ull), 0);  /* 0.05 s: half a token */
    CHECK_EQ_INT(srv_bucket_take(&b, 100000000ull), 1); /* 0.1 s: one token */
    /* Refill caps at the burst. */
    took = 0;
    for (int i = 0; i < 20; i++)
        took += srv_bucket_take(&b, 100000000000ull);
    CHECK_EQ_INT(took, 5);
    /* Sustained: over 10 s at 10/s, about 100 + burst. */
    srv_bucket_init(&b, 10.0, 5.0, 0);
    took = 0;
    for (unsigned long long t = 0; t <= 10000000000ull; t += 1000000ull)
        took += srv_bucket_take(&b, t);
    CHECK(took >= 104 && took <= 106);
}

static void test_ipmap(void)
{
    srv_ipmap m;
    CHECK_EQ_INT(srv_ipmap_init(&m, 8), 0);
    CHECK_EQ_INT(srv_ipmap_count(&m, "127.0.0.1"), 0);
    srv_ipmap_add(&m, "127.0.0.1", 1);
    srv_ipmap_add(&m, "127.0.0.1", 1);
    srv_ipmap_add(&m, "10.0.0.2", 1);
    CHECK_EQ_INT(srv_ipmap_count(&m, "127.0.0.1"), 2);
    CHECK_EQ_INT(srv_ipmap_count(&m, "10.0.0.2"), 1);
    srv_ipmap_add(&m, "127.0.0.1", -1);
    srv_ipmap_add(&m, "127.0.0.1", -1);
    CHECK_EQ_INT(srv_ipmap_count(&m, "127.0.0.1"), 0);
    CHECK_EQ_INT(srv_ipmap_count(&m, "10.0.0.2"), 1);
    /* Churn through many addresses: tombstones are reused, counts stay right. */
    char a[32];
    for (int round = 0; round < 50; round++) {
        for (int i = 0; i < 8; i++) {
            snprintf(a, sizeof a, "192.168.%d.%d", round, i);
            srv_ipmap_add(&m, a, 1);
        }
        for (int i = 0; i < 8; i++) {
            snprintf(a, sizeof a, "192.168.%d.%d", round, i);
            CHECK_EQ_INT(srv_ipmap_count(&m, a), 1);
            srv_ipmap_add(&m, a, -1);
        }
    }
    CHECK_EQ_INT(srv_ipmap_count(&m, "10.0.0.2"), 1);
    srv_ipmap_add(&m, "never", -1); /* removing an absent address is harmless */
    CHECK_EQ_INT(srv_ipmap_count(&m, "never"), 0);
    srv_ipmap_free(&m);
}

static void test_origin(void)
{
    /* Default: same host only; no Origin (non-browser) always allowed. */
    CHECK(srv_origin_allowed(NULL, NULL, "127.0.0.1:8080"));
    CHECK(srv_origin_allowed(NULL, "", "127.0.0.1:8080"));
    CHECK(srv_origin_allowed(NULL, "http://127.0.0.1:8080", "127.0.0.1:8080"));
    CHECK(srv_origin_allowed(NULL, "http://LOCALHOST:8080", "localhost:8080"));
    CHECK(!srv_origin_allowed(NULL, "http://evil.example", "127.0.0.1:8080"));
    CHECK(!srv_origin_allowed(NULL, "http://127.0.0.1:9999", "127.0.0.1:8080"));
    CHECK(!srv_origin_allowed(NULL, "http://127.0.0.1:8080", NULL));
    CHECK(srv_origin_allowed("*", "http://evil.example", "x"));
    const char *list = "http://a.example:8080, https://b.example";
    CHECK(srv_origin_allowed(list, "http://a.example:8080", "x"));
    CHECK(srv_origin_allowed(list, "https://B.example", "x"));
    CHECK(!srv_origin_allowed(list, "https://b.example.evil", "x"));
    CHECK(!srv_origin_allowed(list, "http://a.example", "x"));
    CHECK(!srv_origin_allowed(list, "null", "x"));
}

int main(void)
{
    RUN(test_bucket);
    RUN(test_ipmap);
    RUN(test_origin);
    return test_summary();
}
