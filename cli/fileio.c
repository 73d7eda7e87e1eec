/* fileio.c - whole-file reads and atomic writes. */
#include "fileio.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* A sanity cap: no input of ours is near this, and it keeps a wrong path (a device, a huge
 * file) from eating memory. */
enum { FILEIO_MAX_BYTES = 512 * 1024 * 1024 };

char *fileio_read_all(const char *path, size_t *len, char *why, size_t why_size)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(why, why_size, "%s: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) {
            if (ferror(f)) {
                snprintf(why, why_size, "%s: read error", path);
                free(buf);
                buf = NULL;
            }
            break;
        }
        if (cap >= FILEIO_MAX_BYTES) {
            snprintf(why, why_size, "%s: file larger than %d bytes", path, FILEIO_MAX_BYTES);
            free(buf);
            buf = NULL;
            break;
        }
        cap *= 2;
        char *grown = realloc(buf, cap + 1);
        if (!grown) {
            free(buf);
        }
        buf = grown;
    }
    fclose(f);
    if (!buf) {
        if (why[0] == '\0')
            snprintf(why, why_size, "%s: out of memory", path);
        return NULL;
    }
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

int fileio_make_parent_dirs(const char *path)
{
    char tmp[4096];
    size_t n = strlen(path);
    if (n >= sizeof tmp)
        return -1;
    memcpy(tmp, path, n + 1);
    for (size_t i = 1; i < n; i++) {
        if (tmp[i] != '/')
            continue;
        tmp[i] = '\0';
        if (mkdir(tmp, 0777) != 0 && errno != EEXIST)
            return -1;
        tmp[i] = '/';
    }
    return 0;
}

int fileio_write_all(const char *path, const void *data, size_t len, char *why, size_t why_size)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        snprintf(why, why_size, "%s: path too long", path);
        return -1;
    }
    fileio_make_parent_dirs(path);
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        snprintf(why, why_size, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    size_t put = fwrite(data, 1, len, f);
    int closed = fclose(f);
    if (put != len || closed != 0) {
        snprintf(why, why_size, "%s: write failed", tmp);
        remove(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        snprintf(why, why_size, "%s: %s", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}
