/*
 * prng.c - xoshiro256**, splitmix64 seeding, jump and Box-Muller (see prng.h).
 * The generator follows the public-domain reference by Blackman and Vigna
 * (prng.h's test vectors check it bit for bit).
 */
#include <math.h>

#include "tools/rigsim/prng.h"

static inline uint64_t rotl(uint64_t x, int k)
{
	return (x << k) | (x >> (64 - k));
}

static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += UINT64_C(0x9e3779b97f4a7c15));
	z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
	z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
	return z ^ (z >> 31);
}

void prng_seed(struct prng *g, uint64_t seed)
{
	uint64_t x = seed;
	for (int i = 0; i < 4; i++)
		g->s[i] = splitmix64(&x);
	g->has_spare = false;
	g->spare = 0.0;
}

void prng_set_state(struct prng *g, const uint64_t s[4])
{
	for (int i = 0; i < 4; i++)
		g->s[i] = s[i];
	if (!(s[0] | s[1] | s[2] | s[3]))
		g->s[0] = 1; /* the all-zero state is a fixed point */
	g->has_spare = false;
	g->spare = 0.0;
}

uint64_t prng_next(struct prng *g)
{
	uint64_t *s = g->s;
	const uint64_t result = rotl(s[1] * 5, 7) * 9;
	const uint64_t t = s[1] << 17;
	s[2] ^= s[0];
	s[3] ^= s[1];
	s[1] ^= s[2];
	s[0] ^= s[3];
	s[2] ^= t;
	s[3] = rotl(s[3], 45);
	return result;
}

void prng_jump(struct prng *g)
{
	static const uint64_t jump[4] = {
		UINT64_C(0x180ec6d33cfd0aba), UINT64_C(0xd5a61266f0c9392c),
		UINT64_C(0xa9582618e03fc9aa), UINT64_C(0x39abdc4529b1661c),
	};
	uint64_t acc[4] = { 0, 0, 0, 0 };
	for (int i = 0; i < 4; i++) {
		for (int b = 0; b < 64; b++) {
			if (jump[i] & (UINT64_C(1) << b))
				for (int k = 0; k < 4; k++)
					acc[k] ^= g->s[k];
			prng_next(g);
		}
	}
	for (int k = 0; k < 4; k++)
		g->s[k] = acc[k];
	g->has_spare = false;
}

double prng_uniform_pos(struct prng *g)
{
	/* 53 random bits, shifted up by one ulp: (0, 1]. */
	return (double)((prng_next(g) >> 11) + 1) * 0x1.0p-53;
}

double prng_gauss(struct prng *g)
{
	if (g->has_spare) {
		g->has_spare = false;
		return g->spare;
	}
	const double u1 = prng_uniform_pos(g);
	const double u2 = prng_uniform_pos(g);
	const double r = sqrt(-2.0 * log(u1));
	const double phi = 2.0 * M_PI * u2;
	g->spare = r * sin(phi);
	g->has_spare = true;
	return r * cos(phi);
}
