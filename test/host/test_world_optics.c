/* Host tests of what an infrared beam meets (sim/world/world_optics.c): diffuse surfaces at
 * any but a grazing angle, glass passed through (while the sonar hears it), dark surfaces
 * absorbing, the beam's reading of a spot split between two surfaces. */
#include <math.h>
#include <string.h>

#include "testlib.h"
#include "world/world_optics.h"
#include "world/world_query.h"

static world_t w;

static void parse(const char *text)
{
	char err[WORLD_ERR_MAX];
	world_free(&w);
	int rc = world_parse(&w, "optics", text, strlen(text), err, sizeof err);
	CHECK_MSG(rc == 0, "%s", err);
}

/* Obstacle i's surface (as a surface word on its line would set it). */
static void surface(int i, unsigned bits)
{
	CHECK(i < w.n_obstacles);
	w.obs[i].surface = bits;
}

static double ray(double x, double y, double dir)
{
	double d;
	return world_ir_ray(&w, x, y, dir, 300, &d) ? d : -1;
}

static double sonar(double x, double y, double dir)
{
	double r;
	return world_sonar_range(&w, x, y, dir, 15, 400, &r, NULL) ? r : -1;
}

TEST(test_world_optics_walls_at_any_but_a_grazing_angle)
{
	parse("start -100 -100 0\ngoal -100 -200\nwall 50 -400 50 400 2\n");
	CHECK_NEAR(ray(0, 0, 0), 49, 1e-9); /* the wall's face at x = 49 */
	CHECK_NEAR(ray(0, 0, 60), 49 / cos(60 * GEOM_DEG), 1e-9);
	CHECK_NEAR(ray(0, 0, -75), 49 / cos(75 * GEOM_DEG), 1e-9);
	CHECK_NEAR(ray(0, 0, -79), 49 / cos(79 * GEOM_DEG), 1e-9);
	CHECK_EQ(ray(0, 0, 85), -1);  /* grazing: nothing comes back */
	CHECK_EQ(ray(0, 0, 180), -1); /* behind */
	CHECK_EQ(ray(0, 0, 30) > 0, 1);
	CHECK_EQ(world_ir_ray(&w, 0, 0, 0, 40, &(double){ 0 }), 0); /* beyond max */
	CHECK_NEAR(ray(50, 0, 0), 0, 1e-9);                         /* inside it: at the lens */
}

TEST(test_world_optics_posts)
{
	parse("start -100 -100 0\ngoal -100 -200\ncircle 60 0 10\n");
	CHECK_NEAR(ray(0, 0, 0), 50, 1e-9);
	/* Off the axis the rim is met obliquely; at the rim's very edge it grazes. */
	double a = asin(9.0 / 60.0) / GEOM_DEG;
	CHECK(ray(0, 0, a) > 50);
	CHECK_EQ(ray(0, 0, asin(9.99 / 60.0) / GEOM_DEG), -1);
}

TEST(test_world_optics_glass_passes_the_light_the_sonar_hears_it)
{
	parse("start -100 -100 0\ngoal -100 -200\nwall 30 -100 30 100 1\nwall 80 -100 80 100 2\n");
	surface(0, WORLD_SURF_GLASS);
	CHECK_NEAR(ray(0, 0, 0), 79, 1e-9);     /* the wall behind the pane */
	CHECK_NEAR(sonar(0, 0, 0), 29.5, 1e-9); /* the sonar hears the pane */
	parse("start -100 -100 0\ngoal -100 -200\nwall 30 -100 30 100 1\n");
	surface(0, WORLD_SURF_GLASS);
	CHECK_EQ(ray(0, 0, 0), -1); /* nothing behind it */
	CHECK_NEAR(sonar(0, 0, 0), 29.5, 1e-9);
}

TEST(test_world_optics_dark_absorbs)
{
	parse("start -100 -100 0\ngoal -100 -200\nbox 40 -20 60 20\nwall 100 -100 100 100\n");
	surface(0, WORLD_SURF_DARK);
	CHECK_EQ(ray(0, 0, 0), -1);           /* absorbed, and hides what is behind */
	CHECK_NEAR(sonar(0, 0, 0), 40, 1e-9); /* sound returns */
	CHECK_NEAR(ray(0, 0, 30), 99 / cos(30 * GEOM_DEG), 1e-9); /* past it: the wall */
	parse("start -100 -100 0\ngoal -100 -200\ncircle 50 0 5\n");
	surface(0, WORLD_SURF_ROUGH | WORLD_SURF_DARK);
	CHECK_EQ(ray(0, 0, 0), -1);
}

TEST(test_world_optics_beam_spot_split_between_surfaces)
{
	/* A box's edge on the axis: the lower ray hits the box at 40, the axis and upper ray
	 * pass it and meet the wall at 99. The reading: 1 / mean(1 / d). */
	parse("start -100 -100 0\ngoal -100 -200\nbox 40 -50 60 -0.5\nwall 100 -100 100 100\n");
	double d;
	CHECK(world_ir_beam(&w, 0, 0, 0, 2, 150, &d));
	double d_lo = 40 / cos(2 * GEOM_DEG), d_wall = 99 / cos(2 * GEOM_DEG);
	CHECK_NEAR(d, 3.0 / (1.0 / d_lo + 1.0 / 99 + 1.0 / d_wall), 1e-9);
	CHECK(d > 40 && d < 99);
	/* All three on one surface: its distance. */
	CHECK(world_ir_beam(&w, 0, 0, 90, 2, 150, &d) == 0);
	CHECK(world_ir_beam(&w, 0, 0, 10, 2, 150, &d));
	CHECK(d > 99 && d < 99 / cos(12 * GEOM_DEG));
	world_free(&w);
}

/* A mover meets the beam where it is at the time asked, and only then; its surface words
 * count as an obstacle's. The static queries never see it. */
TEST(test_world_optics_movers_where_they_are_at_the_time)
{
	/* A 10 cm disc crossing x = 60 from y = -100 to 100 at 50 cm/s: on the axis at t = 2 s. */
	parse("start -100 -100 0\ngoal -100 -200\nmover 10 50 60 -100 60 100\n");
	double d = -1;
	CHECK_EQ(world_ir_beam_at(&w, 2.0, 0, 0, 0, 1, 300, &d), 1);
	CHECK_NEAR(d, 50, 0.1);
	CHECK_EQ(world_ir_beam_at(&w, 0.0, 0, 0, 0, 1, 300, &d), 0); /* still 100 cm aside */
	CHECK_EQ(world_ir_beam(&w, 0, 0, 0, 1, 300, &d), 0);         /* the static world: empty */
	parse("start -100 -100 0\ngoal -100 -200\nmover 10 50 60 -100 60 100 dark\n");
	CHECK_EQ(world_ir_beam_at(&w, 2.0, 0, 0, 0, 1, 300, &d), 0); /* absorbed */
	/* In front of a wall: the nearer of the two. */
	parse("start -100 -100 0\ngoal -100 -200\nwall 150 -400 150 400 2\nmover 10 50 60 -100 60 100\n");
	CHECK_EQ(world_ir_beam_at(&w, 2.0, 0, 0, 0, 1, 300, &d), 1);
	CHECK_NEAR(d, 50, 0.1);
	CHECK_EQ(world_ir_beam_at(&w, 0.0, 0, 0, 0, 1, 300, &d), 1);
	CHECK_NEAR(d, 149, 0.1);
}
