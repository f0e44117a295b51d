/*
 * rtd_alloc_count.c - linked into build/tests/rtloop-alloccount (rtloop
 * with this file): the heap functions are interposed (defined here, so every
 * caller in the process, the C library's own included, comes through them)
 * and each call is counted, separately for calls made on a real-time loop
 * thread (rt_thread_current()). At exit the counts are written to the file
 * named by $RTLOOP_ALLOC_REPORT as "rt_heap_calls=N all_heap_calls=M".
 *
 * Sanitizer builds bring their own allocator: there the file reports
 * "interposed=0" and the test that reads it skips.
 */
#include <fcntl.h>
#include <malloc.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rtloop/rt_thread.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define INTERPOSED 0
#else
#define INTERPOSED 1
#endif

static _Atomic unsigned long rt_calls, all_calls;

#if INTERPOSED
void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t m);
void *__libc_realloc(void *p, size_t n);
void *__libc_memalign(size_t a, size_t n);
void __libc_free(void *p);

static void count(void)
{
	/* relaxed: counters only, read at exit */
	atomic_fetch_add_explicit(&all_calls, 1, memory_order_relaxed);
	if (rt_thread_current())
		atomic_fetch_add_explicit(&rt_calls, 1, memory_order_relaxed);
}

void *malloc(size_t n)
{
	count();
	return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
	count();
	return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
	count();
	return __libc_realloc(p, n);
}

void free(void *p)
{
	if (p)
		count();
	__libc_free(p);
}

void *aligned_alloc(size_t a, size_t n)
{
	count();
	return __libc_memalign(a, n);
}

void *memalign(size_t a, size_t n)
{
	count();
	return __libc_memalign(a, n);
}

int posix_memalign(void **out, size_t a, size_t n)
{
	count();
	void *p = __libc_memalign(a, n);
	if (!p)
		return 12; /* ENOMEM */
	*out = p;
	return 0;
}
#endif

__attribute__((destructor)) static void report(void)
{
	const char *path = getenv("RTLOOP_ALLOC_REPORT");
	if (!path)
		return;
	char line[128];
	int n = snprintf(line, sizeof line, "interposed=%d rt_heap_calls=%lu all_heap_calls=%lu\n",
			 INTERPOSED, atomic_load(&rt_calls), atomic_load(&all_calls));
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
	if (fd < 0 || write(fd, line, (size_t)n) != n)
		perror("rtd_alloc_count: writing the report");
	if (fd >= 0)
		close(fd);
}
