/*
 * alloc_count.h - counts the heap calls a test program makes while counting
 * is on: a program linked with $(ALLOC_WRAP) (-Wl,--wrap=malloc,calloc,
 * realloc,free) sends every malloc/calloc/realloc/free of its own objects
 * and static libraries through the counters in alloc_count.c.
 */
#ifndef RTRIG_TESTS_ALLOC_COUNT_H
#define RTRIG_TESTS_ALLOC_COUNT_H

/* volatile: the compiler assumes malloc() and free() leave globals alone */
extern volatile int alloc_counting;
extern volatile long alloc_n_malloc, alloc_n_calloc, alloc_n_realloc, alloc_n_free;

void alloc_count_zero(void);
long alloc_count_total(void);

#endif
