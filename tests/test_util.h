/* test_util.h - small helpers several suites share: deterministic random numbers and waiting
 * for a child process with a deadline. */
#ifndef SCANSHADE_TESTS_TEST_UTIL_H
#define SCANSHADE_TESTS_TEST_UTIL_H

#include <stdint.h>
#include <sys/types.h>

/* xorshift64*: the next number of the sequence in *state (which must not be 0). */
uint64_t tu_rand64(uint64_t *state);

/* Waits up to `seconds` for pid: its exit status, 128 + the signal that ended it, or -1 after
 * killing a child that hung. */
int tu_wait_exit(pid_t pid, int seconds);

#endif
