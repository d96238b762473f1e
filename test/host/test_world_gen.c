/* Host tests of the random world generator (sim/world/world_gen.c): its PRNG, that it is
 * reproducible from (seed, level), and that every world it makes is feasible. */
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "world/path.h"
#include "world/world_gen.h"
#include "world/world_mover.h"
#include "world/world_query.h"
#include "world_text.h"

static world_t a, b;

TEST(test_world_gen_rng_is_splitmix64)
{
	/* Reference outputs of splitmix64 from state 0 (Vigna's splitmix64.c). */
	world_rng_t r;
	world_rng_seed(&r, 0);
	CHECK(world_rng_next(&r) == 0xE220A8397B1DCDAFull);
	CHECK(world_rng_next(&r) == 0x6E789E6AA1B965F4ull);
	CHECK(world_rng_next(&r) == 0x06C45D188009454Full);
	/* Ranges: uniform in [lo, hi), integers in [lo, hi] with both ends reached. */
	world_rng_seed(&r, 1);
	int seen_lo = 0, seen_hi = 0;
	double mean = 0;
	for (int i = 0; i < 20000; i++) {
		double u = world_rng_uniform(&r, -2.0, 3.0);
		CHECK(u >= -2.0 && u < 3.0);
		mean += u / 20000;
		int k = world_rng_int(&r, -3, 4);
		CHECK(k >= -3 && k <= 4);
		seen_lo |= k == -3;
		seen_hi |= k == 4;
	}
	CHECK(seen_lo && seen_hi);
	CHECK_NEAR(mean, 0.5, 0.05);
	CHECK_EQ(world_rng_int(&r, 7, 7), 7);
}

static int same_world(const world_t *x, const world_t *y)
{
	if (x->x != y->x || x->y != y->y || x->heading_deg != y->heading_deg ||
	    x->goal_x != y->goal_x || x->goal_y != y->goal_y || x->goal_tol != y->goal_tol ||
	    x->n_obstacles != y->n_obstacles)
		return 0;
	for (int i = 0; i < x->n_obstacles; i++)
		if (memcmp(&x->obs[i], &y->obs[i], sizeof x->obs[i]) != 0)
			return 0;
	return 1;
}

TEST(test_world_gen_is_reproducible)
{
	char err[WORLD_ERR_MAX];
	for (int level = 1; level <= 3; level++) {
		CHECK(world_generate(&a, 12345, level, err, sizeof err) == 0);
		CHECK(world_generate(&b, 12345, level, err, sizeof err) == 0);
		CHECK_MSG(same_world(&a, &b), "level %d differs between two calls", level);
		CHECK(world_generate(&b, 12346, level, err, sizeof err) == 0);
		CHECK_MSG(!same_world(&a, &b), "level %d: seeds 12345 and 12346 give one world", level);
		CHECK(strcmp(a.name, level == 1   ? "gen-L1-s12345"
		                     : level == 2 ? "gen-L2-s12345"
		                                  : "gen-L3-s12345") == 0);
	}
	CHECK(world_generate(&a, 5, 1, err, sizeof err) == 0);
	CHECK(world_generate(&b, 5, 2, err, sizeof err) == 0);
	CHECK(!same_world(&a, &b));
	/* A pinned world: the generator's output is part of the benchmark's definition; a
	 * change here changes every benchmark figure, so it must be deliberate. */
	CHECK(world_generate(&a, 1, 2, err, sizeof err) == 0);
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	CHECK(f && world_write(f, &a, NULL) == 0);
	if (f)
		fclose(f);
	const char *pinned =
			"start 31.1 254.4 -20\ngoal 359.9 197.8 10\nbox 159.6 211.7 209 254.4\n"
			"circle 287.2 223.2 15.9\ncircle 80.5 95.7 17.2\nbox 231.1 23.8 253.7 65.2\n"
			"circle 358.9 81.2 19.1\n";
	CHECK_MSG(text && strcmp(text, pinned) == 0, "world (seed 1, level 2) changed:\n%s",
	          text ? text : "");
	free(text);
}

TEST(test_world_gen_worlds_are_feasible_and_graded)
{
	char err[WORLD_ERR_MAX];
	double mean_n[4] = { 0 }, mean_ratio[4] = { 0 };
	const int seeds = 40;
	for (int level = 1; level <= 3; level++) {
		int kinds[3] = { 0 };
		for (int s = 0; s < seeds; s++) {
			int rc = world_generate(&a, (uint64_t)s * 7919u, level, err, sizeof err);
			CHECK_MSG(rc == 0, "%s", err);
			if (rc)
				continue;
			CHECK_MSG(world_check(&a, err, sizeof err) == 0, "%s", err);
			CHECK(world_clearance(&a, a.x, a.y, a.body_r, NULL) >= WORLD_GEN_START_CLEAR_CM - 1e-9);
			CHECK(world_clearance(&a, a.goal_x, a.goal_y, a.body_r, NULL) >=
			      WORLD_GEN_START_CLEAR_CM - 1e-9);
			path_result_t p;
			CHECK_EQ(path_shortest(&a, &p), PATH_OK);
			double straight = hypot(a.goal_x - a.x, a.goal_y - a.y);
			mean_ratio[level] += p.length_cm / straight / seeds;
			path_free(&p);
			/* The first obstacle sits on the line: the straight path is blocked. */
			path_result_t q;
			world_t *one = &b;
			CHECK(world_copy(one, &a) == 0);
			one->n_obstacles = 1;
			CHECK_EQ(path_shortest(one, &q), PATH_OK);
			CHECK_MSG(q.length_cm > straight + 1e-6,
			          "level %d seed %d: first obstacle off the line", level, s);
			path_free(&q);
			mean_n[level] += (double)a.n_obstacles / seeds;
			for (int i = 0; i < a.n_obstacles; i++)
				kinds[a.obs[i].kind]++;
		}
		printf("  level %d: %.1f obstacles on average (%d circles, %d boxes, %d walls), "
		       "shortest / straight %.3f\n",
		       level, mean_n[level], kinds[0], kinds[1], kinds[2], mean_ratio[level]);
		if (level == 1)
			CHECK(kinds[1] == 0 && kinds[2] == 0);
		if (level == 2)
			CHECK(kinds[1] > 0 && kinds[2] == 0);
		if (level == 3)
			CHECK(kinds[0] > 0 && kinds[1] > 0 && kinds[2] > 0);
	}
	CHECK(mean_n[1] < mean_n[2] && mean_n[2] < mean_n[3]);
}

/* Levels 4-8: reproducible, read back identically, start and goal clear, a path on 4-7
 * and none on 8; level 4's gaps are 1.2-1.6 body diameters, level 6-7's paths long. */
TEST(test_world_gen_structured_levels)
{
	char err[WORLD_ERR_MAX];
	for (int level = 4; level <= WORLD_GEN_LEVEL_MAX; level++) {
		double ratio = 0;
		for (int s = 1; s <= 6; s++) {
			CHECK_MSG(world_generate(&a, (uint64_t)s, level, err, sizeof err) == 0, "%s", err);
			CHECK(world_generate(&b, (uint64_t)s, level, err, sizeof err) == 0);
			CHECK_MSG(same_world(&a, &b), "level %d seed %d differs between two calls", level, s);
			CHECK(world_clearance(&a, a.x, a.y, a.body_r, NULL) > 0);
			CHECK(world_clearance(&a, a.goal_x, a.goal_y, a.body_r, NULL) > 0);
			path_result_t p;
			path_status_t st = path_shortest(&a, &p);
			CHECK_MSG(st == (level == WORLD_GEN_LEVEL_NO_PATH ? PATH_NONE : PATH_OK),
			          "level %d seed %d: path status %d", level, s, st);
			if (st == PATH_OK)
				ratio += p.length_cm / hypot(a.goal_x - a.x, a.goal_y - a.y) / 6;
			path_free(&p);
			if (level == 4) {
				int tight = 0;
				for (int i = 0; i < a.n_obstacles; i++)
					for (int j = 0; j < i; j++)
						tight += world_obstacle_distance(&a.obs[i], &a.obs[j]) < 2 * a.body_r * 1.2;
				CHECK_EQ(tight, 0);
				CHECK(a.n_obstacles >= 20);
			}
		}
		printf("  level %d: shortest / straight %.3f\n", level, ratio);
		if (level == 6 || level == 7)
			CHECK(ratio > 1.05);
	}
}

TEST(test_world_gen_files_read_back_identically)
{
	char err[WORLD_ERR_MAX];
	for (int level = 1; level <= WORLD_GEN_LEVEL_MAX; level++) {
		CHECK(world_generate(&a, 77, level, err, sizeof err) == 0);
		char *text = NULL;
		size_t len = 0;
		FILE *f = open_memstream(&text, &len);
		CHECK(f != NULL);
		if (!f)
			return;
		CHECK(world_write(f, &a, "generated by test_world_gen") == 0);
		fclose(f);
		CHECK_MSG(world_parse(&b, a.name, text, len, err, sizeof err) == 0, "%s", err);
		for (int i = 0; i < b.n_obstacles; i++)
			b.obs[i].line = 0;
		CHECK_MSG(same_world(&a, &b), "level %d: the file does not read back the same world",
		          level);
		free(text);
	}
}

TEST(test_world_gen_refuses_bad_levels)
{
	char err[WORLD_ERR_MAX];
	CHECK(world_generate(&a, 1, 0, err, sizeof err) == -1);
	CHECK_MSG(strcmp(err, "world_generate: level 0 outside 1..8") == 0, "%s", err);
	/* 9 is the movers' */
	CHECK(world_generate(&a, 1, WORLD_GEN_LEVEL_MOVERS + 1, err, sizeof err) == -1);
	CHECK(world_generate(&a, 1, -1, NULL, 0) == -1);
}

TEST(test_world_gen_fields_of_any_size)
{
	char err[WORLD_ERR_MAX];
	const int sizes[] = { 1, 10, 300, 3000 };
	for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
		int n = sizes[k];
		CHECK_MSG(world_generate_field(&a, 5, n, err, sizeof err) == 0, "%s", err);
		CHECK_EQ(a.n_obstacles, n);
		double half = 0.5 * round(100.0 * sqrt((double)n)), bb[4];
		world_bounds(&a, bb);
		CHECK(bb[0] >= -half - 1e-9 && bb[1] >= -half - 1e-9 && bb[2] <= half + 1e-9 &&
		      bb[3] <= half + 1e-9);
		CHECK_NEAR(a.y, 0, 0);
		CHECK_NEAR(a.goal_x, -a.x, 1e-9);
		CHECK(world_clearance(&a, a.x, a.y, a.body_r, NULL) >= WORLD_GEN_START_CLEAR_CM - 1e-9);
		/* Gaps of level 3 between every pair: any two obstacles let the body through. */
		int close = 0;
		for (int i = 0; i < n && n <= 300; i++)
			for (int j = 0; j < i; j++)
				close += world_obstacle_distance(&a.obs[i], &a.obs[j]) < 35.0;
		CHECK_EQ(close, 0);
		path_result_t p;
		CHECK_EQ(path_shortest(&a, &p), PATH_OK);
		path_free(&p);
		CHECK(world_generate_field(&b, 5, n, err, sizeof err) == 0);
		CHECK_MSG(same_world(&a, &b), "field of %d differs between two calls", n);
	}
	CHECK(strcmp(a.name, "gen-F3000-s5") == 0);
	CHECK(world_generate_field(&b, 6, 3000, err, sizeof err) == 0);
	CHECK(!same_world(&a, &b));
	CHECK_EQ(world_generate_field(&a, 1, 0, err, sizeof err), -1);
	CHECK_MSG(strcmp(err, "world_generate_field: 0 obstacles outside 1..40000") == 0, "%s", err);
	CHECK_EQ(world_generate_field(&a, 1, WORLD_GEN_FIELD_MAX + 1, NULL, 0), -1);
	world_free(&a);
	world_free(&b);
}

/* Level 9: furniture and 1-5 movers, drawn so that each walks clear of the furniture and
 * of the body at the start and the goal, the first one across the line to the goal. */
TEST(test_world_gen_level_9_movers)
{
	char err[WORLD_ERR_MAX];
	int count[6] = { 0 };
	for (uint64_t seed = 1; seed <= 30; seed++) {
		CHECK_MSG(world_generate(&a, seed, WORLD_GEN_LEVEL_MOVERS, err, sizeof err) == 0, "%s",
		          err);
		CHECK(world_check(&a, err, sizeof err) == 0);
		CHECK_MSG(a.n_movers >= 1 && a.n_movers <= 5, "seed %d: %d movers", (int)seed, a.n_movers);
		count[a.n_movers < 0 || a.n_movers > 5 ? 0 : a.n_movers]++;
		geom_vec_t s = geom_v(a.x, a.y), g = geom_v(a.goal_x, a.goal_y);
		for (int k = 0; k < a.n_movers; k++) {
			const world_mover_t *m = &a.movers[k];
			CHECK(m->r >= 8 && m->r <= 20 && m->speed >= 20 && m->speed <= 100 && m->n >= 2 &&
			      m->n <= 3);
			CHECK(m->bb[0] >= 0 && m->bb[1] >= 0 && m->bb[2] <= 500 && m->bb[3] <= 400);
			int crosses = 0;
			for (int j = 0; j + 1 < m->n; j++) {
				crosses |= geom_segs_intersect(m->p[j], m->p[j + 1], s, g);
				CHECK(geom_point_seg_dist(s, m->p[j], m->p[j + 1], NULL) >=
				      a.body_r + m->r + 30.0 - 1e-9);
				CHECK(geom_point_seg_dist(g, m->p[j], m->p[j + 1], NULL) >=
				      a.body_r + m->r + 15.0 - 1e-9);
				for (int i = 0; i < a.n_obstacles; i++) {
					const world_obstacle_t *o = &a.obs[i];
					double d = o->kind == WORLD_CIRCLE
					                   ? geom_point_seg_dist(geom_v(o->cx, o->cy), m->p[j],
					                                         m->p[j + 1], NULL) -
					                             o->r
					                   : geom_seg_poly_dist(m->p[j], m->p[j + 1], o->v, o->n);
					CHECK_MSG(d >= m->r + 2.0 - 1e-9,
					          "seed %d: mover %d walks %.1f cm from obstacle %d", (int)seed, k, d,
					          i);
				}
			}
			if (k == 0)
				CHECK_MSG(crosses, "seed %d: the first mover does not cross the line", (int)seed);
		}
		/* Reproducible, and the file reads back the same movers. */
		CHECK(world_generate(&b, seed, WORLD_GEN_LEVEL_MOVERS, err, sizeof err) == 0);
		CHECK(same_world(&a, &b) && b.n_movers == a.n_movers);
		char *text = world_text_write(&a, NULL);
		CHECK(text != NULL && world_text_parse(&b, text, err, sizeof err) == 0);
		free(text);
		CHECK_EQ(b.n_movers, a.n_movers);
		for (int k = 0; k < a.n_movers && k < b.n_movers; k++)
			CHECK(b.movers[k].speed == a.movers[k].speed &&
			      b.movers[k].p[0].x == a.movers[k].p[0].x &&
			      b.movers[k].p[b.movers[k].n - 1].y == a.movers[k].p[a.movers[k].n - 1].y);
	}
	printf("  30 worlds: %d, %d, %d, %d, %d with 1..5 movers\n", count[1], count[2], count[3],
	       count[4], count[5]);
	CHECK(count[1] > 0 && count[5] > 0);
	/* The level next to it does not exist (yet). */
	CHECK(world_generate(&a, 1, WORLD_GEN_LEVEL_MOVERS + 1, err, sizeof err) == -1);
}
