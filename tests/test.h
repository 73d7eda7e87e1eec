/* test.h - the tiny test harness: CHECK*, RUN, and the closing "N passed, N failed" line.
 *
 * A test function is `static void test_x(void)`; RUN(test_x) runs it and records whether any
 * CHECK inside failed. main() ends with `return test_summary();`.
 */
#ifndef TESTS_TEST_H
#define TESTS_TEST_H

#include <math.h>
#include <stdio.h>

extern int test_failures_in_current;
extern int test_passed;
extern int test_failed;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond);             \
            test_failures_in_current++;                                                            \
        }                                                                                          \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                                         \
    do {                                                                                           \
        long long check_a_ = (long long)(a), check_b_ = (long long)(b);                            \
        if (check_a_ != check_b_) {                                                                \
            fprintf(stderr, "  %s:%d: %s == %s failed: %lld != %lld\n", __FILE__, __LINE__, #a,    \
                    #b, check_a_, check_b_);                                                       \
            test_failures_in_current++;                                                            \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double check_a_ = (a), check_b_ = (b);                                                     \
        if (!(fabs(check_a_ - check_b_) <= (tol))) {                                               \
            fprintf(stderr, "  %s:%d: |%s - %s| <= %g failed: %.17g vs %.17g (diff %.3g)\n",       \
                    __FILE__, __LINE__, #a, #b, (double)(tol), check_a_, check_b_,                 \
                    check_a_ - check_b_);                                                          \
            test_failures_in_current++;                                                            \
        }                                                                                          \
    } while (0)

/* Relative tolerance: |a-b| <= tol * max(1, |b|). */
#define CHECK_REL(a, b, tol) CHECK_NEAR((a), (b), (tol)*fmax(1.0, fabs((double)(b))))

#define RUN(fn)                                                                                    \
    do {                                                                                           \
        test_failures_in_current = 0;                                                              \
        fn();                                                                                      \
        if (test_failures_in_current == 0) {                                                       \
            printf("ok   %s\n", #fn);                                                              \
            test_passed++;                                                                         \
        } else {                                                                                   \
            printf("FAIL %s\n", #fn);                                                              \
            test_failed++;                                                                         \
        }                                                                                          \
        fflush(stdout);                                                                            \
    } while (0)

/* Prints "N passed, N failed" and returns the process exit status. */
int test_summary(void);

#endif
