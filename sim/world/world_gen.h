/*
 * world_gen.h: seeded random worlds that are feasible by construction and by check: the
 * body fits at start and goal with room to spare, and path.h finds a collision-free path.
 * The same (seed, level) gives the same world on any host (own PRNG, no rand(), values
 * rounded to 0.1 cm so that the written file reads back to the identical world).
 *
 * Levels:
 *   1  sparse: 400 x 300 cm, 3-5 circles, gaps between obstacles >= 60 cm
 *   2  mixed:  400 x 300 cm, 6-10 circles and boxes, gaps >= 45 cm
 *   3  clutter: 500 x 400 cm, 14-22 circles, boxes and walls, gaps >= 35 cm
 *   9  movers:  500 x 400 cm, level 2's furniture and 1-5 movers (world_mover.h) at
 *               20-100 cm/s, at least one walking to and fro across the line to the goal
 *               (world_gen.c says how they are drawn)
 * The start is near the left edge, the goal near the right; the first 1, 2 or 3 obstacles
 * sit on the straight line between them (each blocks it for the body), so that every
 * world needs avoiding.
 * Levels 4-8 are built from a plan (sizes, places and angles random), for the supervisor:
 *   4  dense clutter: posts and crates on staggered rows, every gap 24.5-31.5 cm (narrower
 *      than 1.6 body diameters, wider than 1.2)
 *   5  one or two long walls 20-50° from square to the line, the opening (55-75 cm) 1-1.7 m
 *      off it
 *   6  a concave trap on the line facing the start, the goal behind: U, V, bottle,
 *      cul-de-sac or horseshoe
 *   7  a room with its door behind the start, or a 4 x 3 maze of 75-85 cm cells
 *   8  no path: the goal inside a closed ring of walls or of posts (path.h finds none)
 *
 * Fields, for worlds of any size (the benchmark's growth table): N obstacles of level 3's
 * kinds, sizes and gaps (>= 35 cm, so the body passes between any two) on a square of about
 * one obstacle per square metre (side 100·√N cm) centred on the origin, the start in the
 * middle of the left edge heading right, the goal in the middle of the right edge.
 */
#ifndef WORLD_GEN_H
#define WORLD_GEN_H

#include <stdint.h>

#include "world/world.h"

#define WORLD_GEN_LEVEL_MIN        1
#define WORLD_GEN_LEVEL_MAX        8
#define WORLD_GEN_LEVEL_RANDOM_MAX 3     /* levels 1-3: random obstacles; 4-8: plans */
#define WORLD_GEN_LEVEL_NO_PATH    8     /* the level whose worlds have no path */
#define WORLD_GEN_LEVEL_MOVERS     9     /* the level with movers, apart from the others */
#define WORLD_GEN_FIELD_MAX        40000 /* obstacles of the largest field (200 m square) */
#define WORLD_GEN_START_CLEAR_CM   25.0  /* body clearance at start and goal, at least */
#define WORLD_GEN_ATTEMPTS         100   /* worlds drawn before giving up on a (seed, level) */

/* splitmix64 (Steele, Lea, Flood 2014): 64-bit state, passes BigCrush, trivially seedable. */
typedef struct {
	uint64_t state;
} world_rng_t;

/* Seeds the generator. */
void world_rng_seed(world_rng_t *r, uint64_t seed);
/* Next 64 random bits. */
uint64_t world_rng_next(world_rng_t *r);
/* Uniform double in [lo, hi). */
double world_rng_uniform(world_rng_t *r, double lo, double hi);
/* Uniform integer in [lo, hi] (lo <= hi). */
int world_rng_int(world_rng_t *r, int lo, int hi);

/* Fills *w with the world of (seed, level), named "gen-L<level>-s<seed>". Returns 0, or
 * -1 with a message in err for a level outside 1..WORLD_GEN_LEVEL_MAX and not
 * WORLD_GEN_LEVEL_MOVERS, or when no world of the level's kind (a path, or for level 8
 * none) was found in WORLD_GEN_ATTEMPTS draws (not seen in practice). A level's path is
 * for its static obstacles (the shortest path ignores movers). */
int world_generate(world_t *w, uint64_t seed, int level, char *err, size_t errlen);
/* Fills *w with the field of n obstacles (1..WORLD_GEN_FIELD_MAX) of seed, named
 * "gen-F<n>-s<seed>"; as world_generate(). */
int world_generate_field(world_t *w, uint64_t seed, int n, char *err, size_t errlen);

#endif
