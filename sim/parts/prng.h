/*
 * prng.h: the simulated parts' pseudo-random numbers: xorshift64* (Vigna), seeded through
 * splitmix64 so that small neighbouring seeds (1, 2, 3 ...) give unrelated streams. A part
 * keeps its own state, so a run is repeatable from its seeds.
 */
#ifndef PRNG_H
#define PRNG_H

#include <math.h>
#include <stdint.h>

/* A state for seed (any value; never 0). */
static inline uint64_t prng_seed(uint64_t seed)
{
	uint64_t z = seed + 0x9E3779B97F4A7C15ULL;
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	z ^= z >> 31;
	return z ? z : 1;
}

static inline uint64_t prng_next(uint64_t *s)
{
	*s ^= *s >> 12;
	*s ^= *s << 25;
	*s ^= *s >> 27;
	return *s * 0x2545F4914F6CDD1DULL;
}

/* Uniform in (0, 1). */
static inline double prng_uniform(uint64_t *s)
{
	return ((double)(prng_next(s) >> 11) + 0.5) / 9007199254740992.0;
}

/* Standard normal (Box-Muller, one value a call). */
static inline double prng_gauss(uint64_t *s)
{
	double u1 = prng_uniform(s), u2 = prng_uniform(s);
	return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

#endif
