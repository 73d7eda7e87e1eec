/* srv_limits.h - admission and abuse limits the daemon enforces itself (Debian's lws 4.1.6
 * has no peer limits and no Origin check): a token bucket per client, a per-address session
 * counter and the Origin allowlist. Service-thread only; no locking.
 */
#ifndef SERVER_SRV_LIMITS_H
#define SERVER_SRV_LIMITS_H

#include <stddef.h>
#include <stdint.h>

/* Token bucket: `rate` tokens per second, at most `burst`. */
typedef struct srv_bucket {
    double tokens, rate, burst;
    uint64_t last_ns;
} srv_bucket;

void srv_bucket_init(srv_bucket *b, double rate, double burst, uint64_t now_ns);
/* Takes one token if available: 1 on success, 0 when empty. */
int srv_bucket_take(srv_bucket *b, uint64_t now_ns);

/* Open-addressing table address -> open sessions. Capacity is fixed at init (a power of two
 * at least twice the session cap), so it never fills. */
typedef struct srv_ipmap {
    struct srv_ipslot {
        char addr[64];
        int count; /* 0 = free; -1 = tombstone */
    } * slots;
    size_t cap;
} srv_ipmap;

int srv_ipmap_init(srv_ipmap *m, int max_sessions); /* 0 or -1 (no memory) */
void srv_ipmap_free(srv_ipmap *m);
int srv_ipmap_count(const srv_ipmap *m, const char *addr);
void srv_ipmap_add(srv_ipmap *m, const char *addr, int delta);

/* Origin allowlist. list: NULL = same host only (origin's host:port equal to the Host header),
 * "*" = any, else comma-separated exact origins ("http://a.example:8080,https://b.example").
 * A request without Origin (non-browser client) is always allowed: returns 1 for origin NULL
 * or "". Comparison is case-insensitive. */
int srv_origin_allowed(const char *list, const char *origin, const char *host);

#endif
