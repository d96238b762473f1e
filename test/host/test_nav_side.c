/*
 * Host tests of the side σ (docs/design.md §4, nav.h step 2) over sequences of scans: the choice at
 * entry into the ZE band, the hold while the same obstacle stays, no chatter under noise,
 * a new obstacle, the release, and -sign(α) outside the band.
 *
 * The scene: robot at the origin heading +x, goal 3 m ahead; the front sensor sees an
 * obstacle on the line (P at α = 0). Sensors 0, 1 look right of P and 3, 4 left of it;
 * side returns at 120 cm or more are far outside the corridor, so P stays the front one.
 */
#include <stdlib.h>

#include "nav_fixture.h"
#include "testlib.h"

#define L FUZZY_SIDE_L
#define R FUZZY_SIDE_R

/* Front obstacle at range_cm; the smallest range on the left and on the right. */
static void scene(navfx_t *f, uint16_t front_cm, uint16_t left_cm, uint16_t right_cm)
{
	navfx_clear(f);
	f->sonar.range_cm[2] = front_cm;
	f->sonar.range_cm[3] = left_cm;
	f->sonar.range_cm[4] = NAV_RANGE_NONE;
	f->sonar.range_cm[1] = right_cm;
	f->sonar.range_cm[0] = NAV_RANGE_NONE;
}

TEST(test_nav_side_entry_picks_freer_side)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 120); /* right side has a wall at 120 cm */
	navfx_step(&f, 100);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.alpha_cdeg, 0);
	CHECK_EQ(f.out.side, L);
	CHECK(f.out.why & NAV_WHY_SIDE_CHOSEN);
	CHECK(f.out.theta_cdeg > 0);

	navfx_init(&f);
	scene(&f, 100, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, R);
	CHECK(f.out.theta_cdeg < 0);

	/* A faulty sensor is unknown, never free: the left looks blocked. */
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 150);
	f.sonar.fault_mask = 1u << 4;
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, R);
}

TEST(test_nav_side_tie_keeps_side_or_passes_away_from_p)
{
	navfx_t f;
	navfx_init(&f);
	/* On the line, sides within the margin (20 cm) of each other: σ stays (L at start). */
	scene(&f, 100, 130, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	navfx_init(&f);
	f.nav.side = R;
	scene(&f, 100, 130, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, R);
	/* Just left of the line (α = 18.75°, in the band), nothing else: pass right. */
	navfx_init(&f);
	navfx_clear(&f);
	f.sonar.range_cm[3] = 30;
	navfx_step(&f, 100);
	CHECK(f.out.alpha_cdeg > 0 && f.out.alpha_cdeg < 2000);
	CHECK_EQ(f.out.side, R);
	CHECK(f.out.theta_cdeg < 0);
}

/* The side ranges swing from "left freer" to "right freer" on every scan, P stays put: the
 * choice made at entry holds. */
TEST(test_nav_side_held_without_chatter)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	for (int i = 0; i < 50; i++) {
		if (i % 2)
			scene(&f, 100, NAV_RANGE_NONE, 120);
		else
			scene(&f, 100, 120, NAV_RANGE_NONE);
		navfx_step(&f, 100);
		CHECK_EQ(f.out.side, L);
		CHECK(f.out.why & NAV_WHY_SIDE_HELD);
		CHECK(!(f.out.why & NAV_WHY_SIDE_CHOSEN));
		CHECK(f.out.theta_cdeg > 0);
	}
}

/* Noise: range jitter of ±5 cm on P, side ranges anywhere in 60..400 cm, the robot creeping
 * toward the obstacle: one choice, no change afterwards. */
TEST(test_nav_side_no_chatter_under_noise)
{
	navfx_t f;
	navfx_init(&f);
	srand(99);
	int changes = 0, steps = 0;
	uint8_t first = 0xFF;
	for (int i = 0; i < 200; i++) {
		f.pose.x_mm = i * 2; /* 2 mm per scan toward the obstacle at 1100 mm */
		uint16_t front = (uint16_t)(100 - i / 5 + rand() % 11 - 5);
		scene(&f, front, (uint16_t)(60 + rand() % 341), (uint16_t)(60 + rand() % 341));
		navfx_step(&f, 60);
		if (!f.out.has_p)
			continue;
		steps++;
		if (first == 0xFF)
			first = f.out.side;
		else if (f.out.side != first)
			changes++;
	}
	CHECK_EQ(changes, 0);
	CHECK(steps > 190);
}

/* The robot drives toward the obstacle: P's world position stays, the hold stays. */
TEST(test_nav_side_held_while_approaching)
{
	navfx_t f;
	navfx_init(&f);
	for (int i = 0; i <= 60; i++) {
		f.pose.x_mm = i * 10;
		uint16_t front = (uint16_t)(100 - i); /* the obstacle at x = 1100 mm */
		if (i == 0)
			scene(&f, front, NAV_RANGE_NONE, 120);
		else
			scene(&f, front, 120, NAV_RANGE_NONE); /* now the other side looks freer */
		navfx_step(&f, 100);
		CHECK_EQ(f.out.side, L);
	}
}

/* A different obstacle in the band (P jumps by more than NAV_SIDE_SAME_MM + d/2): chosen
 * again. */
TEST(test_nav_side_new_obstacle_is_chosen_again)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	/* Moved 40 cm to d = 700 mm: the allowance is 250 + 350 mm: the same obstacle. */
	scene(&f, 60, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	CHECK(f.out.why & NAV_WHY_SIDE_HELD);
	/* Moved 58 cm to d = 120 mm: the allowance is 250 + 60 mm: a new obstacle. */
	scene(&f, 2, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100);
	CHECK(f.out.why & NAV_WHY_SIDE_CHOSEN);
	CHECK_EQ(f.out.side, R);
}

/* Dropouts shorter than NAV_SIDE_RELEASE_MS keep the hold; a longer empty band ends it. */
TEST(test_nav_side_release_after_band_empty)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	scene(&f, NAV_RANGE_NONE, NAV_RANGE_NONE, NAV_RANGE_NONE);
	for (int i = 0; i < 4; i++) { /* 800 ms without P */
		navfx_step(&f, 200);
		CHECK_EQ(f.out.has_p, 0);
	}
	scene(&f, 100, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100); /* 900 ms after the last sighting: held */
	CHECK_EQ(f.out.side, L);
	CHECK(f.out.why & NAV_WHY_SIDE_HELD);
	scene(&f, NAV_RANGE_NONE, NAV_RANGE_NONE, NAV_RANGE_NONE);
	for (int i = 0; i < 6; i++) /* 1200 ms without P */
		navfx_step(&f, 200);
	scene(&f, 100, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100);
	CHECK(f.out.why & NAV_WHY_SIDE_CHOSEN);
	CHECK_EQ(f.out.side, R);
}

/* Outside the band σ = -sign(α). */
TEST(test_nav_side_follows_alpha_outside_band)
{
	navfx_t f;
	navfx_init(&f);
	navfx_clear(&f);
	f.sonar.range_cm[3] = 8; /* left of the line, α > 20° */
	navfx_step(&f, 100);
	CHECK(f.out.alpha_cdeg >= 2000);
	CHECK_EQ(f.out.side, R);
	navfx_clear(&f);
	f.sonar.range_cm[1] = 8; /* right of the line */
	navfx_step(&f, 100);
	CHECK(f.out.alpha_cdeg <= -2000);
	CHECK_EQ(f.out.side, L);
}

/* Near the band's edge the choice is -sign(α) even when the other side is freer: a choice
 * against it would flip at the edge (the table gives -sign(α) just outside). */
TEST(test_nav_side_freer_side_only_near_the_line)
{
	navfx_t f;
	navfx_init(&f);
	navfx_clear(&f);
	f.sonar.range_cm[3] = 22; /* P left of the line at α = 19.7°: pass right */
	f.sonar.range_cm[0] = 60; /* although the right looks less free */
	navfx_step(&f, 100);
	CHECK(f.out.alpha_cdeg > NAV_SIDE_FREE_CDEG && f.out.alpha_cdeg < 2000);
	CHECK(f.out.why & NAV_WHY_SIDE_CHOSEN);
	CHECK_EQ(f.out.side, R);
}

/* An obstacle chosen L on the line that drifts out of the band on the left of P's line
 * (α > 20°: σ = R by the table) keeps R when it comes back into the band: one flip, not a
 * flip at every crossing. The three sightings are the same obstacle (P within 13 cm). */
TEST(test_nav_side_flips_at_most_once)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 25, NAV_RANGE_NONE, 120); /* on the line, 35 cm ahead; right side busy */
	navfx_step(&f, 100);
	CHECK_EQ(f.out.alpha_cdeg, 0);
	CHECK_EQ(f.out.side, L);
	for (int i = 0; i < 10; i++) {
		navfx_clear(&f);
		f.sonar.range_cm[3] = (i % 2) ? 22 : 19; /* α = 19.7° (band), 20.2° (outside) */
		navfx_step(&f, 100);
		CHECK_EQ(f.out.side, R);
		if (i % 2) {
			CHECK(f.out.alpha_cdeg < 2000);
			CHECK(f.out.why & NAV_WHY_SIDE_HELD);
		} else {
			CHECK(f.out.alpha_cdeg >= 2000);
		}
	}
}

/* A new goal or nav_go() opens the choice again. */
TEST(test_nav_side_new_goal_resets_hold)
{
	navfx_t f;
	navfx_init(&f);
	scene(&f, 100, NAV_RANGE_NONE, 120);
	navfx_step(&f, 100);
	CHECK_EQ(f.out.side, L);
	navfx_goal(&f, 3000, 0, 0);
	scene(&f, 100, 120, NAV_RANGE_NONE);
	navfx_step(&f, 100);
	CHECK(f.out.why & NAV_WHY_SIDE_CHOSEN);
	CHECK_EQ(f.out.side, R);
}
