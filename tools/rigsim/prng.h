/*
 * prng.h - rigsim's reproducible pseudo-random numbers: xoshiro256** (Blackman
 * and Vigna) seeded through splitmix64, with the 2^128-step jump for
 * independent streams, and Gaussian deviates by the Box-Muller transform.
 *
 * Invariants
 *  - The sequence depends only on the seed and the calls made: no global
 *    state, no libc rand(), no time. Same seed, same calls: same numbers.
 *  - Streams made with prng_jump() from one seed never overlap in practice
 *    (2^128 outputs apart), so each sensor channel can own one and changing
 *    one channel's rate does not change another channel's noise.
 *  - The state is never all zero (splitmix64 cannot produce four zeros).
 */
#ifndef RTRIG_RIGSIM_PRNG_H
#define RTRIG_RIGSIM_PRNG_H

#include <stdbool.h>
#include <stdint.h>

struct prng {
	uint64_t s[4];
	double spare;   /* second Box-Muller deviate, valid when has_spare */
	bool has_spare;
};

/* Seeds the four words from splitmix64(seed). */
void prng_seed(struct prng *g, uint64_t seed);
/* Sets the raw state (tests against the reference vectors); not all zero. */
void prng_set_state(struct prng *g, const uint64_t s[4]);
/* Next 64-bit output of xoshiro256**. */
uint64_t prng_next(struct prng *g);
/* Advances the state as 2^128 calls of prng_next() would (a new stream). */
void prng_jump(struct prng *g);
/* Uniform on (0, 1]: never 0, so log() of it is finite. */
double prng_uniform_pos(struct prng *g);
/* Standard normal N(0, 1), Box-Muller (pairs; the second one is cached). */
double prng_gauss(struct prng *g);

#endif
