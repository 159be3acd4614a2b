/* Assertions for the C tests: a failed check prints where and why (with
 * the library's last error) and makes the test function return its line. */
#ifndef SPHGAS_CHECK_H
#define SPHGAS_CHECK_H
#include <stdio.h>
#include <string.h>
#include "sphgas.h"

#define CHECK(cond)                                                              \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "%s:%d: check failed: %s (last error: \"%s\")\n",   \
                    __FILE__, __LINE__, #cond, sphgas_last_error_message());     \
            return __LINE__;                                                     \
        }                                                                        \
    } while (0)

/* A call that must return `expected`. */
#define CHECK_STATUS(call, expected)                                             \
    do {                                                                         \
        SphgasStatus s_ = (call);                                                \
        if (s_ != (expected)) {                                                  \
            fprintf(stderr, "%s:%d: %s returned %d (%s), expected %d (last error: \"%s\")\n", \
                    __FILE__, __LINE__, #call, (int)s_, sphgas_status_string(s_), \
                    (int)(expected), sphgas_last_error_message());               \
            return __LINE__;                                                     \
        }                                                                        \
    } while (0)

#define CHECK_OK(call) CHECK_STATUS(call, SPHGAS_OK)

/* The last error contains `text`. */
#define CHECK_MESSAGE(text)                                                      \
    do {                                                                         \
        if (strstr(sphgas_last_error_message(), (text)) == NULL) {               \
            fprintf(stderr, "%s:%d: last error \"%s\" does not contain \"%s\"\n", \
                    __FILE__, __LINE__, sphgas_last_error_message(), (text));    \
            return __LINE__;                                                     \
        }                                                                        \
    } while (0)

/* Run a sub-check returning 0 on success. */
#define CHECK_SUB(call)                                                          \
    do {                                                                         \
        int r_ = (call);                                                         \
        if (r_ != 0) {                                                           \
            fprintf(stderr, "%s:%d: %s failed (line %d)\n", __FILE__, __LINE__, #call, r_); \
            return r_;                                                           \
        }                                                                        \
    } while (0)

#endif
