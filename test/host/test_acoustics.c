/*
 * Calibration of the acoustic model (sim/physics/acoustics.c) against the published
 * HC-SR04 measurements docs/simulator.md names: beam width against range for small posts,
 * the incidence cut-off on smooth and rough walls, corners that always return, and the
 * retro-reflection of a concave corner (a path off two surfaces, arriving late).
 * Geometry only: no simavr.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "physics/acoustics.h"
#include "testlib.h"
#include "world/world_gen.h"
#include "world/world_mover.h"
#include "world/world_query.h"

static world_t w;
static acoustic_params_t ap;
static const acoustic_xdcr_t origin = { 0.0, 0.0, 0.0 };

static void fresh(void)
{
	world_init(&w, "acoustics");
	acoustic_params_real(&ap);
}

/* First heard echo of a monostatic ping from the origin along +x: its path, or -1. */
static double first_path(acoustic_echo_t *e)
{
	acoustic_echo_t buf[16];
	int n = acoustic_echoes(&w, &ap, &origin, &origin, buf, 16);
	if (n == 0)
		return -1.0;
	if (e)
		*e = buf[0];
	return buf[0].path_cm;
}

/* Widest bearing (degrees, to 0.1) at which a post of radius a at range r is heard. */
static double post_half_angle(double a, double r)
{
	double lo = 0.0, hi = 60.0;
	fresh();
	world_add_circle(&w, r + a, 0, a);
	if (first_path(NULL) < 0)
		return -1.0;
	while (hi - lo > 0.05) {
		double mid = 0.5 * (lo + hi);
		fresh();
		world_add_circle(&w, (r + a) * cos(mid * GEOM_DEG), (r + a) * sin(mid * GEOM_DEG), a);
		if (first_path(NULL) >= 0)
			lo = mid;
		else
			hi = mid;
	}
	return lo;
}

TEST(test_acoustics_beam_narrows_with_range_small_posts_vanish_at_1_7_m)
{
	static const double r[] = { 20, 30, 50, 75, 100, 125, 150 };
	double prev = 90;
	for (size_t k = 0; k < sizeof r / sizeof r[0]; k++) {
		double h = post_half_angle(1.0, r[k]);
		printf("  2 cm post at %3.0f cm: heard within +-%.1f deg\n", r[k], h);
		if (r[k] <= 50)
			CHECK_MSG(h >= 20.0 && h <= 25.0,
			          "within 0.5 m the beam is +-20..25 deg: %.1f at %.0f cm", h, r[k]);
		else if (r[k] >= 100)
			CHECK_MSG(h >= 10.0 && h <= 15.5, "0.5..1.5 m: +-10..15 deg: %.1f at %.0f cm", h, r[k]);
		CHECK_MSG(h <= prev + 0.1, "the beam must narrow with range (%.1f after %.1f)", h, prev);
		prev = h;
	}
	CHECK(post_half_angle(1.0, 165) >= 0.0);
	CHECK_MSG(post_half_angle(1.0, 175) < 0.0, "a 2 cm post is still heard on axis at 175 cm");
	/* A 9 cm post (the Parallax PING))) target): wider, heard to about 2 m, not at 2.5 m. */
	CHECK(post_half_angle(4.45, 50) > post_half_angle(1.0, 50));
	CHECK(post_half_angle(4.45, 200) >= 0.0);
	CHECK(post_half_angle(4.45, 250) < 0.0);
}

/* A long wall whose nearest point is d from the origin, its normal tilted by tilt_deg from
 * the sensor's axis. */
static void tilted_wall(double d, double tilt_deg, unsigned surface)
{
	double t = tilt_deg * GEOM_DEG;
	geom_vec_t n = geom_v(cos(t), sin(t)), along = geom_v(-sin(t), cos(t));
	geom_vec_t f = geom_scale(n, d + 1.0); /* the 2 cm wall's face is at d */
	int i = world_add_wall(&w, f.x - 400 * along.x, f.y - 400 * along.y, f.x + 400 * along.x,
	                       f.y + 400 * along.y, 2.0);
	if (i >= 0)
		w.obs[i].surface = surface;
}

/* Largest tilt (degrees, to 0.1) at which a wall at d still returns an echo. */
static double wall_cutoff(double d, unsigned surface)
{
	double lo = 0.0, hi = 80.0;
	while (hi - lo > 0.05) {
		double mid = 0.5 * (lo + hi);
		fresh();
		tilted_wall(d, mid, surface);
		if (first_path(NULL) >= 0)
			lo = mid;
		else
			hi = mid;
	}
	return lo;
}

TEST(test_acoustics_smooth_wall_reflects_away_beyond_about_20_deg)
{
	static const double d[] = { 50, 100, 200 };
	for (size_t k = 0; k < 3; k++) {
		double c = wall_cutoff(d[k], 0);
		printf("  smooth wall at %3.0f cm: echo up to %.1f deg of incidence\n", d[k], c);
		CHECK_MSG(c >= 18.0 && c <= 26.0, "smooth cut-off %.1f deg at %.0f cm", c, d[k]);
	}
	/* Within the cut-off the echo is the perpendicular (the nearest point), not the axis. */
	fresh();
	tilted_wall(100, 15, 0);
	acoustic_echo_t e;
	CHECK_NEAR(first_path(&e), 200.0, 0.01);
	CHECK_EQ(e.kind, ACOUSTIC_FACE);
	/* Beyond it: nothing at all. */
	fresh();
	tilted_wall(100, 30, 0);
	CHECK(first_path(NULL) < 0);
}

TEST(test_acoustics_harsh_room_smooth_walls_within_about_15_deg)
{
	acoustic_params_t keep;
	double c[2];
	static const double d[2] = { 100, 200 };
	for (int k = 0; k < 2; k++) {
		double lo = 0.0, hi = 80.0;
		while (hi - lo > 0.05) {
			double mid = 0.5 * (lo + hi);
			fresh();
			acoustic_params_harsh(&ap);
			tilted_wall(d[k], mid, 0);
			if (first_path(NULL) >= 0)
				lo = mid;
			else
				hi = mid;
		}
		c[k] = lo;
	}
	acoustic_params_real(&keep);
	printf("  harsh: smooth wall echo up to %.1f deg at 1 m, %.1f at 2 m\n", c[0], c[1]);
	CHECK_MSG(c[0] >= 13.0 && c[0] <= 17.0 && c[1] >= 8.0 && c[1] <= 16.0,
	          "harsh cut-offs %.1f, %.1f", c[0], c[1]);
}

TEST(test_acoustics_rough_wall_returns_up_to_about_45_deg_within_1_m)
{
	double c50 = wall_cutoff(50, WORLD_SURF_ROUGH), c100 = wall_cutoff(100, WORLD_SURF_ROUGH);
	double c200 = wall_cutoff(200, WORLD_SURF_ROUGH);
	printf("  rough wall: echo up to %.1f deg at 50 cm, %.1f at 100 cm, %.1f at 200 cm\n", c50,
	       c100, c200);
	CHECK_MSG(c100 >= 40.0 && c100 <= 50.0, "rough cut-off %.1f at 1 m", c100);
	CHECK_MSG(c50 >= 43.0 && c50 <= 56.0, "rough cut-off %.1f at 0.5 m", c50);
	CHECK_MSG(c200 < c100, "rough returns narrow beyond 1 m (%.1f at 2 m)", c200);
	/* At 40 deg a rough wall answers diffusely from within the beam, nearer than the axis
	 * hit (rays toward the normal meet it sooner) and farther than the perpendicular (out
	 * of the beam); a smooth one not at all. */
	fresh();
	tilted_wall(80, 40, WORLD_SURF_ROUGH);
	acoustic_echo_t e;
	double p = first_path(&e);
	CHECK(p > 0);
	CHECK_EQ(e.kind, ACOUSTIC_DIFFUSE);
	CHECK_MSG(0.5 * p > 81.0 && 0.5 * p <= 80.0 / cos(40 * GEOM_DEG) + 0.1, "diffuse range %.1f",
	          0.5 * p);
	fresh();
	tilted_wall(80, 40, 0);
	CHECK(first_path(NULL) < 0);
	/* dark and glass do not change the sound. */
	fresh();
	tilted_wall(80, 10, WORLD_SURF_GLASS);
	CHECK_NEAR(first_path(NULL), 160.0, 0.01);
}

TEST(test_acoustics_convex_corners_always_return)
{
	/* A 40 cm square box with a corner 80 cm ahead, turned by -30..30 deg: while both faces
	 * are 30 deg or more off (|turn| <= 15) no face can answer, yet the corner does; at
	 * larger turns a face comes within the specular limit and answers first. */
	for (int turn = -30; turn <= 30; turn += 5) {
		fresh();
		double t = turn * GEOM_DEG;
		geom_vec_t c = geom_v(80, 0);
		geom_vec_t e1 = geom_dir(t - 45 * GEOM_DEG), e2 = geom_dir(t + 45 * GEOM_DEG);
		geom_vec_t m0 = geom_add(c, geom_scale(e2, 20.0)), m1 = geom_add(m0, geom_scale(e1, 40.0));
		world_add_wall(&w, m0.x, m0.y, m1.x, m1.y, 40.0);
		acoustic_echo_t e;
		double p = first_path(&e);
		CHECK_MSG(p > 0, "turn %d: the corner gave no echo", turn);
		if (p > 0 && abs(turn) <= 15) {
			CHECK_MSG(e.kind == ACOUSTIC_VERTEX, "turn %d: kind %d", turn, e.kind);
			CHECK_NEAR(0.5 * p, 80.0, 0.01);
		}
	}
}

TEST(test_acoustics_concave_corner_returns_by_two_bounces_late)
{
	/* A room corner straight ahead, both walls at 45 deg to the axis: neither wall answers
	 * directly (past the specular limit), the corner retro-reflects along the axis. The
	 * path touches both walls, as long as going to the corner's apex and back. */
	fresh();
	world_add_wall(&w, 150, 0, 150 - 300, 300, 2);
	world_add_wall(&w, 150, 0, 150 - 300, -300, 2);
	acoustic_echo_t e;
	double p = first_path(&e);
	CHECK_MSG(p > 0, "no echo from the concave corner");
	if (p > 0) {
		CHECK_EQ(e.bounces, 1);
		CHECK_MSG(fabs(0.5 * p - 148.6) < 1.5, "corner range %.1f", 0.5 * p);
	}
	/* Without mirrors the same corner is silent: the echo is the two-bounce path. */
	ap.mirrors = 0;
	CHECK(first_path(NULL) < 0);
}

TEST(test_acoustics_occlusion_and_inside)
{
	/* A post hidden behind a box gives no echo of its own; the box answers first. */
	fresh();
	world_add_box(&w, 50, -20, 60, 20);
	world_add_circle(&w, 120, 0, 5);
	acoustic_echo_t e[16];
	int n = acoustic_echoes(&w, &ap, &origin, &origin, e, 16);
	CHECK(n > 0);
	for (int k = 0; k < n; k++)
		CHECK_MSG(e[k].obstacle == 0, "echo %d from obstacle %d through the box", k, e[k].obstacle);
	/* A transducer inside an obstacle hears nothing. */
	fresh();
	world_add_circle(&w, 0, 0, 5);
	CHECK_EQ(acoustic_echoes(&w, &ap, &origin, &origin, e, 16), 0);
}

TEST(test_acoustics_movers_are_posts_where_they_are_at_the_ping)
{
	/* A wall 2 m ahead, and a 20 cm disc crossing the beam in front of it at 100 cm/s
	 * (y = -100 -> 100 along x = 110): on the axis at t = 1 s, 42 deg off it at t = 0. */
	fresh();
	world_add_box(&w, 200, -50, 210, 50);
	const geom_vec_t track[2] = { { 110, -100 }, { 110, 100 } };
	CHECK_EQ(world_add_mover(&w, 10, 100, track, 2), 0);
	acoustic_echo_t e[16];
	int n = acoustic_echoes_at(&w, &ap, 1.0, &origin, &origin, e, 16);
	CHECK(n > 0);
	/* Its rim answers at 100 cm, and it hides the wall's face behind it. */
	CHECK_EQ(e[0].obstacle, w.n_obstacles + 0);
	CHECK_EQ(e[0].kind, ACOUSTIC_RIM);
	CHECK_NEAR(e[0].path_cm, 200.0, 1e-6);
	for (int k = 0; k < n; k++)
		CHECK_MSG(!(e[k].obstacle == 0 && e[k].kind == ACOUSTIC_FACE),
		          "the wall's face heard through the disc");
	/* At t = 0 it is out of the beam: the wall answers. acoustic_echoes() is t = 0. */
	n = acoustic_echoes_at(&w, &ap, 0.0, &origin, &origin, e, 16);
	CHECK(n > 0);
	CHECK_EQ(e[0].obstacle, 0);
	CHECK_NEAR(e[0].path_cm, 400.0, 1e-6);
	CHECK_EQ(acoustic_echoes(&w, &ap, &origin, &origin, e, 16), n);
	CHECK_NEAR(e[0].path_cm, 400.0, 1e-6);
	/* Its surface word counts: a rough disc returns its specular part weaker. */
	acoustic_echo_t smooth[16];
	CHECK(acoustic_echoes_at(&w, &ap, 1.0, &origin, &origin, smooth, 16) > 0);
	w.movers[0].surface = WORLD_SURF_ROUGH;
	CHECK(acoustic_echoes_at(&w, &ap, 1.0, &origin, &origin, e, 16) > 0);
	CHECK_NEAR(e[0].level_db, smooth[0].level_db - ap.rough_specular_db, 1e-9);
	world_free(&w);
}

/* One ping compared with the search's cheap bounds on and off (acoustic_use_bounds()):
 * the same echoes, to the bit; returns how many. */
static int same_with_and_without_bounds(const world_t *wd, const acoustic_params_t *p, double t_s,
                                        const acoustic_xdcr_t *tx, const acoustic_xdcr_t *rx)
{
	acoustic_echo_t fast[8], full[8];
	acoustic_use_bounds(1);
	int n_fast = acoustic_echoes_at(wd, p, t_s, tx, rx, fast, 8);
	acoustic_use_bounds(0);
	int n_full = acoustic_echoes_at(wd, p, t_s, tx, rx, full, 8);
	acoustic_use_bounds(1);
	CHECK_EQ(n_fast, n_full);
	int same = n_fast == n_full;
	/* Field by field, bit for bit (the structs' padding is not theirs to compare). */
	for (int k = 0; same && k < n_full; k++)
		same = memcmp(&fast[k].path_cm, &full[k].path_cm, sizeof(double)) == 0 &&
		       memcmp(&fast[k].level_db, &full[k].level_db, sizeof(double)) == 0 &&
		       memcmp(&fast[k].x, &full[k].x, sizeof(double)) == 0 &&
		       memcmp(&fast[k].y, &full[k].y, sizeof(double)) == 0 &&
		       fast[k].kind == full[k].kind && fast[k].obstacle == full[k].obstacle &&
		       fast[k].bounces == full[k].bounces;
	CHECK_MSG(same, "echoes differ at tx (%.3f, %.3f, %.1f) rx (%.3f, %.3f, %.1f)", tx->x, tx->y,
	          tx->dir_deg, rx->x, rx->y, rx->dir_deg);
	return n_full;
}

/* The bounds reject only what the full test rejects: on generated worlds of every level
 * (movers at level 9) and on obstacle fields, in both profiles, for monostatic pings and
 * for a neighbour's (crosstalk), from random poses and from poses near the obstacles. */
TEST(test_acoustics_bounds_change_no_echo)
{
	acoustic_params_t real, harsh;
	acoustic_params_real(&real);
	acoustic_params_harsh(&harsh);
	world_rng_t rng;
	world_rng_seed(&rng, 20261217);
	int pings = 0, echoes = 0, mirrored = 0;
	for (int wi = 0; wi < 14; wi++) {
		world_t wd;
		char err[128];
		world_init(&wd, "bounds");
		int rc = wi < 9 ? world_generate(&wd, 100u + (uint64_t)wi, wi + 1, err, sizeof err)
		                : world_generate_field(&wd, 7u + (uint64_t)wi, 100 * (wi - 8) * (wi - 8),
		                                       err, sizeof err);
		CHECK_MSG(rc == 0, "world %d: %s", wi, err);
		if (rc != 0)
			continue;
		double bb[4];
		world_bounds(&wd, bb);
		for (int k = 0; k < 120; k++) {
			acoustic_xdcr_t tx, rx;
			if (k % 3 == 0 && wd.n_obstacles > 0) {
				/* Near a face or a rim: the mirrors, the vertices and the inside tests. */
				const world_obstacle_t *o = &wd.obs[world_rng_int(&rng, 0, wd.n_obstacles - 1)];
				double a = world_rng_uniform(&rng, 0, 2 * GEOM_PI),
					   d = world_rng_uniform(&rng, 2, 60);
				tx.x = 0.5 * (o->bb[0] + o->bb[2]) + (0.5 * (o->bb[2] - o->bb[0]) + d) * cos(a);
				tx.y = 0.5 * (o->bb[1] + o->bb[3]) + (0.5 * (o->bb[3] - o->bb[1]) + d) * sin(a);
			} else {
				tx.x = world_rng_uniform(&rng, bb[0], bb[2]);
				tx.y = world_rng_uniform(&rng, bb[1], bb[3]);
			}
			tx.dir_deg = world_rng_uniform(&rng, -180, 180);
			rx = tx;
			const acoustic_params_t *p = (k & 1) ? &harsh : &real;
			double t_s = world_rng_uniform(&rng, 0, 30);
			int n = same_with_and_without_bounds(&wd, p, t_s, &tx, &rx);
			/* A neighbour 6 cm aside, looking 30 degrees away, hears the same ping. */
			rx.x = tx.x + 6.0 * cos((tx.dir_deg + 90) * GEOM_DEG);
			rx.y = tx.y + 6.0 * sin((tx.dir_deg + 90) * GEOM_DEG);
			rx.dir_deg = tx.dir_deg + 30;
			n += same_with_and_without_bounds(&wd, p, t_s, &tx, &rx);
			acoustic_echo_t e[8];
			int m = acoustic_echoes_at(&wd, p, t_s, &tx, &tx, e, 8);
			for (int j = 0; j < m; j++)
				mirrored += e[j].bounces > 0;
			pings += 2;
			echoes += n;
		}
		world_free(&wd);
	}
	printf("  %d pings, %d echoes (%d of a monostatic ping by a mirror)\n", pings, echoes,
	       mirrored);
	/* Not a vacuous comparison: most pings are heard, some by a mirror. */
	CHECK(echoes > pings / 2);
	CHECK(mirrored > 20);
}
