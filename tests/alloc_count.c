/*
 * alloc_count.c - see alloc_count.h. free(NULL) is not counted (it is no
 * heap operation).
 */
#include <stddef.h>

#include "tests/alloc_count.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

volatile int alloc_counting;
volatile long alloc_n_malloc, alloc_n_calloc, alloc_n_realloc, alloc_n_free;

void *__wrap_malloc(size_t n)
{
	if (alloc_counting)
		alloc_n_malloc++;
	return __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t m)
{
	if (alloc_counting)
		alloc_n_calloc++;
	return __real_calloc(n, m);
}

void *__wrap_realloc(void *p, size_t n)
{
	if (alloc_counting)
		alloc_n_realloc++;
	return __real_realloc(p, n);
}

void __wrap_free(void *p)
{
	if (alloc_counting && p)
		alloc_n_free++;
	__real_free(p);
}

void alloc_count_zero(void)
{
	alloc_n_malloc = alloc_n_calloc = alloc_n_realloc = alloc_n_free = 0;
}

long alloc_count_total(void)
{
	return alloc_n_malloc + alloc_n_calloc + alloc_n_realloc + alloc_n_free;
}
