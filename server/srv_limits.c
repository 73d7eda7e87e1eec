/* srv_limits.c - token bucket, per-address counts, Origin allowlist (see srv_limits.h). */
#include "srv_limits.h"

#include <stdlib.h>
#include <string.h>
#include <strings.h>

void srv_bucket_init(srv_bucket *b, double rate, double burst, uint64_t now_ns)
{
    b->rate = rate;
    b->burst = burst;
    b->tokens = burst;
    b->last_ns = now_ns;
}

int srv_bucket_take(srv_bucket *b, uint64_t now_ns)
{
    if (now_ns > b->last_ns) {
        b->tokens += (double)(now_ns - b->last_ns) * 1e-9 * b->rate;
        if (b->tokens > b->burst)
            b->tokens = b->burst;
        b->last_ns = now_ns;
    }
    if (b->tokens < 1.0)
        return 0;
    b->tokens -= 1.0;
    return 1;
}

int srv_ipmap_init(srv_ipmap *m, int max_sessions)
{
    size_t cap = 16;
    while (cap < (size_t)max_sessions * 2 + 16)
        cap <<= 1;
    m->slots = calloc(cap, sizeof *m->slots);
    m->cap = m->slots ? cap : 0;
    return m->slots ? 0 : -1;
}

void srv_ipmap_free(srv_ipmap *m)
{
    free(m->slots);
    m->slots = NULL;
    m->cap = 0;
}

static size_t hash_addr(const char *s)
{
    size_t h = 1469598103934665603ull; /* FNV-1a */
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

/* Slot holding addr, or NULL; *free_slot gets the first reusable slot seen. */
static struct srv_ipslot *find(const srv_ipmap *m, const char *addr, struct srv_ipslot **free_slot)
{
    size_t mask = m->cap - 1, i = hash_addr(addr) & mask;
    if (free_slot)
        *free_slot = NULL;
    for (size_t probe = 0; probe < m->cap; probe++, i = (i + 1) & mask) {
        struct srv_ipslot *s = &m->slots[i];
        if (s->count == 0) {
            if (free_slot && !*free_slot)
                *free_slot = s;
            return NULL;
        }
        if (s->count < 0) {
            if (free_slot && !*free_slot)
                *free_slot = s;
            continue;
        }
        if (strcmp(s->addr, addr) == 0)
            return s;
    }
    return NULL;
}

int srv_ipmap_count(const srv_ipmap *m, const char *addr)
{
    struct srv_ipslot *s = find(m, addr, NULL);
    return s ? s->count : 0;
}

void srv_ipmap_add(srv_ipmap *m, const char *addr, int delta)
{
    struct srv_ipslot *fs, *s = find(m, addr, &fs);
    if (!s) {
        if (delta <= 0 || !fs)
            return;
        s = fs;
        size_t n = strlen(addr);
        if (n >= sizeof s->addr)
            n = sizeof s->addr - 1;
        memcpy(s->addr, addr, n);
        s->addr[n] = '\0';
        s->count = 0;
    }
    s->count += delta;
    if (s->count <= 0)
        s->count = -1; /* tombstone keeps probe chains intact */
}

/* host:port part of an origin ("http://h:1" -> "h:1"), length in *len. */
static const char *origin_host(const char *origin, size_t *len)
{
    const char *p = strstr(origin, "://");
    p = p ? p + 3 : origin;
    size_t n = strcspn(p, "/");
    *len = n;
    return p;
}

int srv_origin_allowed(const char *list, const char *origin, const char *host)
{
    if (!origin || !*origin)
        return 1;
    if (!list) {
        size_t n;
        const char *h = origin_host(origin, &n);
        return host && strlen(host) == n && strncasecmp(h, host, n) == 0;
    }
    size_t olen = strlen(origin);
    const char *p = list;
    while (*p) {
        size_t n = strcspn(p, ",");
        while (n && (*p == ' ')) {
            p++;
            n--;
        }
        size_t m = n;
        while (m && p[m - 1] == ' ')
            m--;
        if ((m == 1 && *p == '*') || (m == olen && strncasecmp(p, origin, m) == 0))
            return 1;
        p += n;
        if (*p == ',')
            p++;
    }
    return 0;
}
