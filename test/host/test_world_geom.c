/* Host tests of the world geometry (sim/world/geom.c, world_query.c): sonar cone ranges,
 * ray hits, body collision and clearance, against closed forms and a dense-ray check. */
#include <string.h>

#include "testlib.h"
#include "world/geom.h"
#include "world/world_gen.h"
#include "world/world_query.h"

static world_t w;

static void empty(void)
{
	world_init(&w, "geom");
}

/* Range of a sensor at the origin looking along dir_deg (cone ±15°, 400 cm); -1: none. */
static double range_at(double sx, double sy, double dir_deg)
{
	double r;
	return world_sonar_range(&w, sx, sy, dir_deg, 15.0, 400.0, &r, NULL) ? r : -1.0;
}

static double range0(double dir_deg)
{
	return range_at(0, 0, dir_deg);
}

TEST(test_world_geom_circle_ranges)
{
	empty();
	CHECK_NEAR(range0(0), -1, 0); /* nothing at all */
	world_add_circle(&w, 100, 0, 10);
	geom_vec_t hit;
	double r;
	CHECK(world_sonar_range(&w, 0, 0, 0, 15, 400, &r, &hit));
	CHECK_NEAR(r, 90, 1e-12); /* on the axis */
	CHECK_NEAR(hit.x, 90, 1e-12);
	CHECK_NEAR(hit.y, 0, 1e-12);
	CHECK_NEAR(range0(180), -1, 0); /* behind the sensor */
	CHECK_NEAR(range0(90), -1, 0);  /* beside it */
	/* Its nearest point at exactly the cone's edge: the centre's bearing is 15°. */
	CHECK_NEAR(range0(15), 90, 1e-9);
	CHECK_NEAR(range0(-15), 90, 1e-9);
	/* Seen from 20° off the axis, the circle (angular radius asin(10/100) = 5.74°) reaches
	 * in to 14.26°: the 15° edge ray meets it at 100 cos 5° - sqrt(100 - (100 sin 5°)²). */
	double s5 = sin(5 * GEOM_DEG), c5 = cos(5 * GEOM_DEG);
	double want = 100 * c5 - sqrt(100 - 100 * 100 * s5 * s5);
	CHECK_NEAR(range0(20), want, 1e-9);
	CHECK_NEAR(range0(-20), want, 1e-9);
	/* Just outside the cone: 21° off, the circle ends at 15.26°. */
	CHECK_NEAR(range0(21), -1, 0);
	CHECK_NEAR(range0(-21), -1, 0);

	empty();
	world_add_circle(&w, 405, 0, 10); /* nearest point 395 cm: an echo */
	CHECK_NEAR(range0(0), 395, 1e-9);
	empty();
	world_add_circle(&w, 420, 0, 10); /* 410 cm: beyond the range */
	CHECK_NEAR(range0(0), -1, 0);
	CHECK(world_sonar_range(&w, 0, 0, 0, 15, 500, &r, NULL) && fabs(r - 410) < 1e-9);
	/* Sensor inside the obstacle: range 0. */
	CHECK_NEAR(range_at(420, 5, 0), 0, 0);
}

TEST(test_world_geom_box_and_wall_ranges)
{
	empty();
	world_add_box(&w, 100, -10, 120, 10);
	CHECK_NEAR(range0(0), 100, 1e-12); /* face on the axis */
	CHECK_NEAR(range0(180), -1, 0);
	/* A box whose corner sits exactly on the 15° edge ray. */
	empty();
	double edge_y = 100 * tan(15 * GEOM_DEG);
	world_add_box(&w, 100, edge_y, 120, 60);
	CHECK_NEAR(range0(0), 100 / cos(15 * GEOM_DEG), 1e-9);
	/* The same box raised past the cone: at x = 120 the edge is at y = 32.15. */
	empty();
	world_add_box(&w, 100, 33, 120, 60);
	CHECK_NEAR(range0(0), -1, 0);
	/* Lowered to y = 30, its lower face pokes into the cone beyond x = 30 / tan 15°. */
	empty();
	world_add_box(&w, 100, 30, 120, 60);
	CHECK_NEAR(range0(0), hypot(30 / tan(15 * GEOM_DEG), 30), 1e-9);
	/* A box to the side whose nearest point is off the cone, but whose face crosses it:
	 * x from 50 to 60, y from -200 to 200: the face x = 50 is at 50 cm on the axis. */
	empty();
	world_add_box(&w, 50, -200, 60, 200);
	CHECK_NEAR(range0(0), 50, 1e-12);
	CHECK_NEAR(range0(14), 50, 1e-9); /* the axis ray is no longer normal */
	CHECK_NEAR(range0(30), 50 / cos(15 * GEOM_DEG), 1e-9);
	CHECK_NEAR(range0(120), -1, 0);

	/* A wall across the axis, 4 cm thick: its face is at 98 cm. */
	empty();
	world_add_wall(&w, 100, -50, 100, 50, 4);
	CHECK_NEAR(range0(0), 98, 1e-12);
	/* A wall along the axis, from x = 200 to 300: its end face at 200. */
	empty();
	world_add_wall(&w, 200, 0, 300, 0, 2);
	CHECK_NEAR(range0(0), 200, 1e-12);
	/* A diagonal wall on the line x - y = 150, 2 cm thick; the foot of the perpendicular
	 * from the origin, (75, -75) at -45°, lies within it. Its near face is 1 cm closer. */
	empty();
	world_add_wall(&w, 25, -125, 125, -25, 2);
	CHECK_NEAR(range0(-45), 150 / sqrt(2) - 1, 1e-9);
	CHECK_NEAR(range0(-30), 150 / sqrt(2) - 1, 1e-9); /* -45° is the cone's edge */
	/* Looking along 0°, the face's normal is outside the cone: the nearest point is where
	 * the -15° edge ray meets the face x - y = 150 - sqrt 2. */
	double t = (150 - sqrt(2)) / (cos(15 * GEOM_DEG) + sin(15 * GEOM_DEG));
	CHECK_NEAR(range0(0), t, 1e-9);
}

/* The ranges of geom_sector_* against the least hit of rays 0.005° apart: the exact range
 * may never exceed a ray's hit (every ray hit is a point in the cone), and dense rays come
 * within the chord error. */
TEST(test_world_geom_sector_matches_dense_rays)
{
	world_rng_t rng;
	world_rng_seed(&rng, 7);
	double worst = 0.0;
	int echoes = 0, trials = 0;
	for (int k = 0; k < 300; k++) {
		empty();
		for (int i = 0; i < 4; i++) {
			double x = world_rng_uniform(&rng, -300, 300), y = world_rng_uniform(&rng, -300, 300);
			switch (world_rng_int(&rng, 0, 2)) {
			case 0:
				world_add_circle(&w, x, y, world_rng_uniform(&rng, 2, 40));
				break;
			case 1:
				world_add_box(&w, x, y, x + world_rng_uniform(&rng, 2, 80),
				              y + world_rng_uniform(&rng, 2, 80));
				break;
			default:
				world_add_wall(&w, x, y, x + world_rng_uniform(&rng, -100, 100),
				               y + world_rng_uniform(&rng, -100, 100),
				               world_rng_uniform(&rng, 1, 6));
				break;
			}
		}
		double sx = world_rng_uniform(&rng, -50, 50), sy = world_rng_uniform(&rng, -50, 50);
		if (world_clearance(&w, sx, sy, 0, NULL) <= 0)
			continue;
		double dir = world_rng_uniform(&rng, -180, 180);
		double exact;
		int has = world_sonar_range(&w, sx, sy, dir, 15, 400, &exact, NULL);
		double best = INFINITY;
		for (int step = 0; step <= 6000; step++) {
			double a = -15.0 + 30.0 * step / 6000, d;
			if (world_ray_hit(&w, sx, sy, dir + a, 400, &d, NULL) && d < best)
				best = d;
		}
		trials++;
		if (!has) {
			CHECK_MSG(!isfinite(best), "trial %d: rays hit at %.3f but the cone has no echo", k,
			          best);
			continue;
		}
		echoes++;
		CHECK_MSG(exact <= best + 1e-9, "trial %d: exact %.6f beyond a ray hit %.6f", k, exact,
		          best);
		/* Dense rays can miss the in-cone nearest point only by ~ best·(0.005°)²/... tiny,
		 * or by passing a corner between two rays: well under 0.1 cm here. */
		if (isfinite(best))
			worst = fmax(worst, best - exact);
		CHECK_MSG(best - exact <= 0.1, "trial %d: exact %.4f, rays %.4f", k, exact, best);
	}
	printf("  %d trials, %d echoes, worst (dense rays - exact) = %.5f cm\n", trials, echoes, worst);
	CHECK(echoes > 50);
}

TEST(test_world_geom_ray_hits)
{
	empty();
	world_add_circle(&w, 100, 0, 10);
	world_add_box(&w, -60, -10, -40, 10);
	double d;
	geom_vec_t p;
	CHECK(world_ray_hit(&w, 0, 0, 0, 400, &d, &p));
	CHECK_NEAR(d, 90, 1e-12);
	CHECK_NEAR(p.x, 90, 1e-12);
	CHECK_NEAR(p.y, 0, 1e-12);
	CHECK(world_ray_hit(&w, 0, 0, 180, 400, &d, &p));
	CHECK_NEAR(d, 40, 1e-12);
	CHECK_NEAR(p.x, -40, 1e-12);
	CHECK(!world_ray_hit(&w, 0, 0, 90, 400, &d, &p));
	CHECK(!world_ray_hit(&w, 0, 0, 0, 80, &d, &p)); /* beyond max */
	/* Tangent ray grazing the circle's top at (100, 10). */
	CHECK(world_ray_hit(&w, 0, 10, 0, 400, &d, NULL));
	CHECK_NEAR(d, 100, 1e-6);
	CHECK(!world_ray_hit(&w, 0, 10.001, 0, 400, &d, NULL));
	/* From inside an obstacle: 0. */
	CHECK(world_ray_hit(&w, 100, 0, 33, 400, &d, NULL));
	CHECK_NEAR(d, 0, 0);
}

TEST(test_world_geom_clearance_and_collision)
{
	empty();
	CHECK(isinf(world_clearance(&w, 0, 0, 10, NULL)));
	CHECK(!world_collides(&w, 0, 0, 10));
	world_add_circle(&w, 25, 0, 10);
	int who = -2;
	CHECK_NEAR(world_clearance(&w, 0, 0, 10, &who), 5, 1e-12);
	CHECK_EQ(who, 0);
	CHECK(!world_collides(&w, 0, 0, 10));
	CHECK_NEAR(world_clearance(&w, 5, 0, 10, NULL), 0, 1e-12); /* touching */
	CHECK(!world_collides(&w, 5, 0, 10));
	CHECK_NEAR(world_clearance(&w, 10, 0, 10, NULL), -5, 1e-12);
	CHECK(world_collides(&w, 10, 0, 10));

	empty();
	world_add_box(&w, 12, -5, 30, 5);
	CHECK_NEAR(world_clearance(&w, 0, 0, 10, NULL), 2, 1e-12);
	CHECK_NEAR(world_clearance(&w, 0, 12, 10, NULL), hypot(12, 7) - 10, 1e-12); /* corner */
	CHECK_NEAR(world_clearance(&w, 20, 0, 10, NULL), -15, 1e-12); /* centre inside: -(5 + 10) */
	CHECK(world_collides(&w, 3, 0, 10));
	CHECK(!world_collides(&w, 2, 0, 10));

	empty();
	world_add_wall(&w, 20, -50, 20, 50, 4);
	CHECK_NEAR(world_clearance(&w, 0, 0, 10, NULL), 8, 1e-12);
	CHECK_NEAR(world_clearance(&w, 20, 60, 10, NULL), 0, 1e-12); /* end face */
	CHECK_NEAR(world_obstacle_sdist(&w.obs[0], 20, 0), -2, 1e-12);

	/* The nearest of several. */
	world_add_circle(&w, -15, 0, 2);
	CHECK_NEAR(world_clearance(&w, 0, 0, 10, &who), 3, 1e-12);
	CHECK_EQ(who, 1);
}

TEST(test_world_geom_obstacle_distance)
{
	empty();
	world_add_circle(&w, 0, 0, 10);
	world_add_circle(&w, 50, 0, 10);
	world_add_box(&w, 20, 20, 40, 40);
	world_add_wall(&w, -30, -30, 30, -30, 2);
	world_add_box(&w, 30, 30, 60, 60);
	CHECK_NEAR(world_obstacle_distance(&w.obs[0], &w.obs[1]), 30, 1e-12);
	CHECK_NEAR(world_obstacle_distance(&w.obs[0], &w.obs[2]), hypot(20, 20) - 10, 1e-12);
	CHECK_NEAR(world_obstacle_distance(&w.obs[2], &w.obs[0]), hypot(20, 20) - 10, 1e-12);
	CHECK_NEAR(world_obstacle_distance(&w.obs[0], &w.obs[3]), 19, 1e-12);
	CHECK_NEAR(world_obstacle_distance(&w.obs[2], &w.obs[3]), 49, 1e-12);
	CHECK_NEAR(world_obstacle_distance(&w.obs[2], &w.obs[4]), 0, 0); /* overlapping */
}

TEST(test_world_geom_sonar_poses_and_ranges)
{
	double sx, sy, dir;
	world_sonar_pose(0, 0, 90, 2, 10, &sx, &sy, &dir);
	CHECK_NEAR(sx, 0, 1e-12);
	CHECK_NEAR(sy, 10, 1e-12);
	CHECK_NEAR(dir, 90, 0);
	world_sonar_pose(5, 5, 0, 0, 10, &sx, &sy, &dir); /* rightmost: -60° */
	CHECK_NEAR(sx, 5 + 10 * cos(60 * GEOM_DEG), 1e-12);
	CHECK_NEAR(sy, 5 - 10 * sin(60 * GEOM_DEG), 1e-12);
	CHECK_NEAR(dir, -60, 0);
	world_sonar_pose(0, 0, 0, 4, 10, &sx, &sy, &dir);
	CHECK_NEAR(dir, 60, 0);

	/* A wall across the robot's way, 100 cm ahead of its centre (face at 99). */
	empty();
	world_add_wall(&w, 100, -400, 100, 400, 2);
	double r[ROBOT_SONAR_COUNT];
	geom_vec_t hit[ROBOT_SONAR_COUNT];
	world_sonar_ranges(&w, 0, 0, 0, r, hit);
	/* Sensor 2 on the rim at (10, 0): 89 cm. */
	CHECK_NEAR(r[2], 89, 1e-9);
	CHECK_NEAR(hit[2].x, 99, 1e-9);
	/* Sensor 3 at 30°: its cone spans 15..45°, the wall's normal (0°) is outside, the
	 * nearest point is on the 15° edge ray: (99 - 10 cos 30°) / cos 15°. */
	CHECK_NEAR(r[3], (99 - 10 * cos(30 * GEOM_DEG)) / cos(15 * GEOM_DEG), 1e-9);
	CHECK_NEAR(r[1], r[3], 1e-9); /* symmetry */
	CHECK_NEAR(r[4], (99 - 10 * cos(60 * GEOM_DEG)) / cos(45 * GEOM_DEG), 1e-9);
	CHECK_NEAR(r[0], r[4], 1e-9);
	/* Facing away: no echo, NAN. */
	world_sonar_ranges(&w, 0, 0, 180, r, hit);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK(isnan(r[i]));
		CHECK(isnan(hit[i].x));
	}
}

TEST(test_world_geom_arc_distances)
{
	/* Quarter arc of radius 10 round the origin, from 0° to 90°. */
	geom_arc_t arc = { { 0, 0 }, 10, 0, GEOM_PI / 2 };
	CHECK_NEAR(geom_arc_point_dist(&arc, geom_v(20, 20)), hypot(20, 20) - 10, 1e-12);
	CHECK_NEAR(geom_arc_point_dist(&arc, geom_v(-20, 0)), hypot(20, 10), 1e-12); /* end (0, 10) */
	CHECK_NEAR(geom_arc_point_dist(&arc, geom_v(0, 0)), 10, 0);
	/* Segment y = 15 above the arc: nearest to its top (0, 10): 5. */
	CHECK_NEAR(geom_arc_seg_dist(&arc, geom_v(-50, 15), geom_v(50, 15)), 5, 1e-12);
	/* Segment crossing the arc. */
	CHECK_NEAR(geom_arc_seg_dist(&arc, geom_v(0, 0), geom_v(20, 20)), 0, 0);
	/* Segment crossing the circle only where the arc is not (third quadrant). */
	CHECK_NEAR(geom_arc_seg_dist(&arc, geom_v(-20, -5), geom_v(5, -20)),
	           geom_point_seg_dist(geom_v(10, 0), geom_v(-20, -5), geom_v(5, -20), NULL), 1e-12);
	/* Segment inside the circle, off the arc: from (1, 1) to (2, 2): 10 - |(2,2)|. */
	CHECK_NEAR(geom_arc_seg_dist(&arc, geom_v(1, 1), geom_v(2, 2)), 10 - hypot(2, 2), 1e-12);
	/* Polygon: a unit square at (20, 0)..(21, 1): nearest to the arc's start (10, 0): 10. */
	geom_vec_t sq[4] = { { 20, 0 }, { 21, 0 }, { 21, 1 }, { 20, 1 } };
	CHECK_NEAR(geom_arc_poly_dist(&arc, sq, 4), 10, 1e-12);
	geom_vec_t big[4] = { { 5, 5 }, { 30, 5 }, { 30, 30 }, { 5, 30 } };
	CHECK_NEAR(geom_arc_poly_dist(&arc, big, 4), 0, 0);
}
