/* fixture.c - read test inputs through the CLI's file reader. */
#include "fixture.h"

#include <stdio.h>

#include "fileio.h"

static char *read_under(const char *root, const char *rel, size_t *len)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    char why[512];
    char *buf = fileio_read_all(path, len, why, sizeof why);
    if (!buf)
        fprintf(stderr, "fixture: %s\n", why);
    return buf;
}

char *fixture_read_data(const char *rel, size_t *len)
{
    return read_under(STRIDE_TEST_DATA, rel, len);
}

char *fixture_read_fixture(const char *rel, size_t *len)
{
    return read_under(STRIDE_TEST_FIXTURES, rel, len);
}
