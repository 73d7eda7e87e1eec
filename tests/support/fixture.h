/* fixture.h - test helpers that touch files: read a fixture or data file into memory. */
#ifndef TESTS_FIXTURE_H
#define TESTS_FIXTURE_H

#include <stddef.h>

/* Reads data/<rel> (the project's data folder). Returns a NUL-terminated malloc'd buffer the
 * caller frees, or NULL (and prints why). *len gets the size without the NUL. */
char *fixture_read_data(const char *rel, size_t *len);

/* Same for tests/fixtures/<rel>. */
char *fixture_read_fixture(const char *rel, size_t *len);

#endif
