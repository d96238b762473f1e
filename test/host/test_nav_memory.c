/*
 * Host tests of the navigation's memory (nav_config.h, "Memory" and "Seen past"): a short
 * reading that is lost stays an obstacle in the swept path, and a remembered point goes
 * only when a working sensor's echo comes from beyond it, from about the direction it was
 * seen in and not from too near.
 */
#include "nav_fixture.h"
#include "testlib.h"

#define FRONT 2 /* the centre sensor, bearing 0 */
#define RIGHT 1 /* bearing -30° */

/* The robot at (0, 0) heading 0 sees a return 40 cm ahead with its front sensor, then loses
 * it: the point (R_body + 400 mm, 0) is remembered. */
static void remember_ahead(navfx_t *f)
{
	navfx_init(f);
	f->sonar.range_cm[FRONT] = 40;
	navfx_step(f, 40);
	CHECK(f->nav.mem_used & (1u << FRONT));
	f->sonar.range_cm[FRONT] = NAV_RANGE_NONE;
	navfx_step(f, 40);
	CHECK(f->nav.mem_used & (1u << FRONT));
	CHECK(!(f->nav.mem_live & (1u << FRONT)));
}

/* Turned 30° left, the right sensor's axis points where the front one's did: it reads
 * range_cm there. Then back to heading 0 with nothing seen: the swept path's answer. */
static uint16_t look_with_right_then_path(navfx_t *f, uint16_t range_cm, uint8_t fault)
{
	navfx_clear(f);
	f->pose.heading_cdeg = 3000;
	f->sonar.range_cm[RIGHT] = range_cm;
	f->sonar.fault_mask = fault;
	navfx_step(f, 40);
	navfx_clear(f);
	f->pose.heading_cdeg = 0;
	navfx_step(f, 40);
	return f->out.path_mm;
}

TEST(test_nav_memory_lost_echo_holds_the_path)
{
	navfx_t f;
	remember_ahead(&f);
	/* The front sensor reads nothing now, yet the path is held by what it saw. */
	CHECK(f.out.path_mm < 450);
	/* Nothing looks at it from elsewhere: it stays. */
	CHECK(look_with_right_then_path(&f, NAV_RANGE_NONE, 0) < 450);
}

TEST(test_nav_memory_echo_from_beyond_forgets_it)
{
	navfx_t f;
	remember_ahead(&f);
	/* The right sensor, now looking along the same line, hears an echo from 150 cm: there is
	 * nothing at 40 cm on that line, and the path opens. */
	CHECK_EQ(look_with_right_then_path(&f, 150, 0), NAV_PATH_CLEAR);
	CHECK(!(f.nav.mem_used & (1u << FRONT)));
}

TEST(test_nav_memory_echo_not_beyond_keeps_it)
{
	navfx_t f;
	/* An echo from just beyond the point (within NAV_MEMORY_PAST_MM): the same obstacle. */
	remember_ahead(&f);
	uint16_t cm = (uint16_t)((400 + NAV_MEMORY_PAST_MM) / 10 - 1);
	CHECK(look_with_right_then_path(&f, cm, 0) < 450);
	/* A lost echo says nothing. */
	remember_ahead(&f);
	CHECK(look_with_right_then_path(&f, NAV_RANGE_NONE, 0) < 450);
	/* Nor does a faulty sensor's reading. */
	remember_ahead(&f);
	CHECK(look_with_right_then_path(&f, 150, 1u << RIGHT) < 450);
}

TEST(test_nav_memory_seen_from_elsewhere_stays)
{
	navfx_t f;
	remember_ahead(&f); /* the point at (500, 0) mm, seen along +x */
	/* From (300, 300) the point lies at -56° (atan2(-300, 200)): the front sensor turned
	 * that way hears a far echo, but a wall seen from so far off its first direction may be
	 * silent and still there. */
	navfx_clear(&f);
	f.pose.x_mm = 300;
	f.pose.y_mm = 300;
	f.pose.heading_cdeg = -5631;
	f.sonar.range_cm[FRONT] = 200;
	navfx_step(&f, 40);
	CHECK(f.nav.mem_used & (1u << FRONT));
	/* From (150, 0), on the line it was first seen along: an echo from beyond forgets it
	 * (here the front sensor's own point, looked at again). */
	navfx_clear(&f);
	f.pose.x_mm = 150;
	f.pose.y_mm = 0;
	f.pose.heading_cdeg = 0;
	f.sonar.range_cm[FRONT] = 200;
	navfx_step(&f, 40);
	CHECK(!(f.nav.mem_used & (1u << FRONT)));
}

TEST(test_nav_memory_too_near_to_hear_stays)
{
	navfx_t f;
	navfx_init(&f);
	/* A return 5 cm ahead (under NAV_MEMORY_BLIND_MM): the sonar may not hear something so
	 * near, and a farther echo from the same cone does not clear it. */
	f.sonar.range_cm[FRONT] = 5;
	navfx_step(&f, 40);
	f.sonar.range_cm[FRONT] = 150;
	navfx_step(&f, 40);
	CHECK(f.nav.mem_used & (1u << FRONT));
	CHECK(f.out.path_mm < 150);
}
