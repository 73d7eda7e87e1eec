/* test_harness.c - counters behind tests/test.h. */
#include "test.h"

int test_failures_in_current;
int test_passed;
int test_failed;

int test_summary(void)
{
    printf("%d passed, %d failed\n", test_passed, test_failed);
    return test_failed == 0 ? 0 : 1;
}
