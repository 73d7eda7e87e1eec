/* fileio.h - whole-file reading and writing for the edge (core/ never touches files). */
#ifndef CLI_FILEIO_H
#define CLI_FILEIO_H

#include <stddef.h>

/* Reads the whole file into a NUL-terminated malloc'd buffer (caller frees); *len gets the
 * size without the NUL. On failure returns NULL and writes "path: reason" into why. */
char *fileio_read_all(const char *path, size_t *len, char *why, size_t why_size);

/* Writes len bytes atomically (temp file + rename). Returns 0, or -1 with why filled. */
int fileio_write_all(const char *path, const void *data, size_t len, char *why, size_t why_size);

/* Creates the parent directories of path (like mkdir -p dirname). Returns 0 or -1. */
int fileio_make_parent_dirs(const char *path);

#endif
