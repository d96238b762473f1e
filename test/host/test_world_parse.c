/* Host tests of the world-file parser and writer (sim/world/world.c, README: world files). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testlib.h"
#include "world_text.h"
#include "world/world.h"
#include "world/world_gen.h"

static world_t w;
static char err[WORLD_ERR_MAX];

static int parse(const char *text)
{
	return world_text_parse(&w, text, err, sizeof err);
}

TEST(test_world_parse_accepts_all_forms)
{
	const char *text = "# a comment line\n"
					   "\n"
					   "   \t  \n"
					   "start 10 -20.5 90   # trailing comment\n"
					   "goal\t300.25\t.5\t12.5\n"
					   "circle 100 0 20\n"
					   "circle -1e1 +2 0.5\r\n" /* exponent, explicit sign, CRLF */
					   "box 30 40 10 20\n"      /* corners in the 'wrong' order */
					   "wall 0 100 50 100\n"    /* default thickness */
					   "wall 0 -100 0 -150 6.5#no space before the comment\n"
					   "box 1 1 2 2"; /* no final newline */
	CHECK_MSG(parse(text) == 0, "%s", err);
	CHECK(w.has_start && w.has_goal);
	CHECK_NEAR(w.x, 10, 0);
	CHECK_NEAR(w.y, -20.5, 0);
	CHECK_NEAR(w.heading_deg, 90, 0);
	CHECK_EQ(w.start_line, 4);
	CHECK_NEAR(w.goal_x, 300.25, 0);
	CHECK_NEAR(w.goal_y, 0.5, 0);
	CHECK_NEAR(w.goal_tol, 12.5, 0);
	CHECK_EQ(w.n_obstacles, 6);
	CHECK_EQ(w.obs[0].kind, WORLD_CIRCLE);
	CHECK_EQ(w.obs[0].line, 6);
	CHECK_NEAR(w.obs[1].cx, -10, 0);
	CHECK_NEAR(w.obs[1].cy, 2, 0);
	CHECK_NEAR(w.obs[1].r, 0.5, 0);
	CHECK_EQ(w.obs[2].kind, WORLD_BOX);
	CHECK_NEAR(w.obs[2].x0, 10, 0);
	CHECK_NEAR(w.obs[2].y0, 20, 0);
	CHECK_NEAR(w.obs[2].x1, 30, 0);
	CHECK_NEAR(w.obs[2].y1, 40, 0);
	CHECK_EQ(w.obs[3].kind, WORLD_WALL);
	CHECK_NEAR(w.obs[3].thick, WORLD_WALL_THICK_DEFAULT_CM, 0);
	/* The wall's rectangle: 50 x 2, centred on y = 100. */
	CHECK_NEAR(w.obs[3].bb[0], 0, 1e-12);
	CHECK_NEAR(w.obs[3].bb[1], 99, 1e-12);
	CHECK_NEAR(w.obs[3].bb[2], 50, 1e-12);
	CHECK_NEAR(w.obs[3].bb[3], 101, 1e-12);
	CHECK_NEAR(w.obs[4].thick, 6.5, 0);
	CHECK_EQ(w.obs[5].line, 11);
	CHECK_NEAR(w.body_r, 10.0, 0);
	CHECK(strcmp(w.name, "t.world") == 0);
}

TEST(test_world_parse_defaults)
{
	CHECK_MSG(parse("start 0 0 0\ngoal 100 0\n") == 0, "%s", err);
	CHECK_NEAR(w.goal_tol, 10.0, 0);
	CHECK_EQ(w.n_obstacles, 0);
}

/* Each refusal: the text, and what the message must hold (file:line first). */
static const struct {
	const char *text;
	const char *want;
} bad[] = {
	{ "start 0 0 0\ngoal 9 9\nsquare 1 2 3\n", "t.world:3: unknown keyword 'square'" },
	{ "start 0 0 0\ngoal 9 9\nCircle 1 2 3\n", "t.world:3: unknown keyword 'Circle'" },
	{ "start 0 0\n", "t.world:1: start: missing field HEADING" },
	{ "start 0 0 0\ngoal 9\n", "t.world:2: goal: missing field Y" },
	{ "start 0 0 0\ngoal 99 9\ncircle 1 2\n", "t.world:3: circle: missing field R" },
	{ "start 0 0 0\ngoal 99 9\nbox 1 2 3\n", "t.world:3: box: missing field Y1" },
	{ "start 0 0 0\ngoal 99 9\nwall 50 2 60\n", "t.world:3: wall: missing field Y1" },
	{ "start 0 0 0 7\n", "t.world:1: start: extra field '7'" },
	{ "start 0 0 0\ngoal 99 9 5 5\n", "t.world:2: goal: extra field '5'" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 5 5\n", "t.world:3: circle: extra field '5'" },
	{ "start 0 0 0\ngoal 99 9\nwall 50 50 60 60 2 9 9 9\n", "t.world:3: wall: extra field '9'" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 abc 5\n", "t.world:3: circle: Y 'abc' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 1.2.3 5\n",
	  "t.world:3: circle: Y '1.2.3' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 5cm 5\n", "t.world:3: circle: Y '5cm' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 0x10 5 5\n", "t.world:3: circle: X '0x10' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 1e\n", "t.world:3: circle: R '1e' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 .\n", "t.world:3: circle: R '.' is not a number" },
	{ "start 0 0 0\ngoal 99 9\ncircle nan 5 5\n",
	  "t.world:3: circle: X 'nan' is not a finite number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 5 -inf 5\n",
	  "t.world:3: circle: Y '-inf' is not a finite number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 5 5 INFINITY\n",
	  "t.world:3: circle: R 'INFINITY' is not a finite number" },
	{ "start 0 0 0\ngoal 99 9\ncircle 5 5 1e999\n",
	  "t.world:3: circle: R '1e999' is out of range" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 -3\n", "t.world:3: circle: R -3 is negative" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 0\n", "t.world:3: circle: R must be > 0" },
	{ "start 0 0 0\ngoal 99 9 -1\n", "t.world:2: goal: TOLERANCE -1 is negative" },
	{ "start 0 0 0\ngoal 99 9 0\n", "t.world:2: goal: TOLERANCE must be > 0" },
	{ "start 0 0 0\ngoal 99 9\nwall 50 0 50 40 -2\n", "t.world:3: wall: THICK -2 is negative" },
	{ "start 0 0 0\ngoal 99 9\nwall 50 0 50 40 0\n", "t.world:3: wall: THICK must be > 0" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 6000\n",
	  "t.world:3: circle: R 6000 is absurdly large" },
	{ "start 0 0 0\ngoal 99 9\ncircle 20000 50 5\n",
	  "t.world:3: circle: X 20000 is beyond the world's limit" },
	{ "start 0 0 0\ngoal 99 9\nbox 0 -1e5 1 1\n",
	  "t.world:3: box: Y0 -100000 is beyond the world's limit" },
	{ "start 0 0 400\n", "t.world:1: start: HEADING 400 is beyond +-360 degrees" },
	{ "start 0 0 0\ngoal 99 9\nbox 50 50 50 60\n", "t.world:3: box: zero width" },
	{ "start 0 0 0\ngoal 99 9\nbox 50 50 60 50\n", "t.world:3: box: zero height" },
	{ "start 0 0 0\ngoal 99 9\nwall 50 50 50 50 3\n", "t.world:3: wall: zero length" },
	{ "start 0 0 0\ngoal 99 9\nstart 1 1 0\n",
	  "t.world:3: duplicate start (first given at line 1)" },
	{ "goal 99 9\n\nstart 0 0 0\ngoal 1 1\n", "t.world:4: duplicate goal (first given at line 1)" },
	{ "goal 99 9\ncircle 50 50 5\n", "t.world:2: no start line" },
	{ "# only a start\nstart 0 0 0\n\n", "t.world:3: no goal line" },
	{ "", "t.world:1: no start line" },
	{ "start 50 50 0\ngoal 300 0\ncircle 50 50 5\n",
	  "t.world:1: start (50, 50) is inside the circle of line 3" },
	{ "start 0 0 0\ngoal 300 0\nbox 9.5 -5 40 5\n",
	  "t.world:1: start (0, 0): the robot's body (radius 10 cm) would overlap the box of line 3 by 0.50 cm" },
	{ "start 0 0 0\ngoal 300 0\ncircle 13 0 5\n",
	  "t.world:1: start (0, 0): the robot's body (radius 10 cm) would overlap the circle of line 3 by 2.00 cm" },
	{ "start 0 0 0\ngoal 300 0\n\nwall 300 -50 300 50 4\n",
	  "t.world:2: goal (300, 0) is inside the wall of line 4" },
	{ "start 0 0 0\ngoal 300 0\nwall 311 -50 311 50 4\n",
	  "t.world:2: goal (300, 0): the robot's body (radius 10 cm) would overlap the wall of line 3 by 1.00 cm" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 5\001\n",
	  "t.world:3: control character 0x01 in column 15" },
	{ "start 0 0 0\ngoal 99 9\ncircle\r50 50 5\n",
	  "t.world:3: control character 0x0D in column 7" },
	{ "start 0 0 0\ngoal 99 9\ncircle 50 50 \xc3\xa9\n",
	  "t.world:3: circle: R '\\xC3\\xA9' is not a number" },
	{ "start 0 0 0\ngoal 99 9\n\xff\xfe\n", "t.world:3: unknown keyword '\\xFF\\xFE'" },
};

TEST(test_world_parse_refuses_each_error_with_file_and_line)
{
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		int rc = parse(bad[i].text);
		CHECK_MSG(rc == -1, "case %zu accepted: %s", i, bad[i].text);
		CHECK_MSG(strstr(err, bad[i].want) == err, "case %zu: got \"%s\", want \"%s...\"", i, err,
		          bad[i].want);
	}
}

TEST(test_world_parse_body_touching_an_obstacle_is_not_an_overlap)
{
	/* The box's left face at x = 10 touches the body's rim: clearance 0 is allowed. */
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\nbox 10 -5 40 5\n") == 0, "%s", err);
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\nbox 9.999 -5 40 5\n") == -1, "accepted");
}

TEST(test_world_parse_refuses_nul_and_long_lines)
{
	static const char nul[] = "start 0 0 0\ngoal 9 9\0\n";
	CHECK(world_parse(&w, "t.world", nul, sizeof nul - 1, err, sizeof err) == -1);
	CHECK_MSG(strstr(err, "t.world:2: NUL byte in column 9") == err, "%s", err);

	static char big[200000];
	memset(big, 'x', sizeof big);
	memcpy(big, "start 0 0 0\n", 12);
	CHECK(world_parse(&w, "t.world", big, sizeof big, err, sizeof err) == -1);
	CHECK_MSG(strstr(err, "t.world:2: line longer than 512 characters") == err, "%s", err);
	/* A line of exactly the limit is fine (it is a comment here). */
	memset(big, ' ', sizeof big);
	const char *head = "start 0 0 0\ngoal 9 9\n#";
	memcpy(big, head, strlen(head));
	size_t end = strlen(head) - 1 + WORLD_MAX_LINE;
	big[end] = '\n';
	CHECK_MSG(world_parse(&w, "t.world", big, end + 1, err, sizeof err) == 0, "%s", err);
	big[end] = ' ';
	big[end + 1] = '\n';
	CHECK(world_parse(&w, "t.world", big, end + 2, err, sizeof err) == -1);
}

TEST(test_world_parse_too_many_obstacles)
{
	/* One more than the limit (a guard against absurd input, not a limit a world meets):
	 * small circles on a grid inside the coordinate limits. */
	const int cols = 1001;
	static char text[(WORLD_MAX_OBSTACLES + 1) * 24 + 200];
	size_t n = (size_t)sprintf(text, "start 0 -9800 90\ngoal 0 9800\n");
	for (int i = 0; i <= WORLD_MAX_OBSTACLES; i++)
		n += (size_t)sprintf(text + n, "circle %d %d 1\n", -9009 + 18 * (i % cols),
		                     -9000 + 18 * (i / cols));
	CHECK(world_parse(&w, "t.world", text, n, err, sizeof err) == -1);
	char want[80];
	snprintf(want, sizeof want, "t.world:%d: too many obstacles (at most %d)",
	         3 + WORLD_MAX_OBSTACLES, WORLD_MAX_OBSTACLES);
	CHECK_MSG(strstr(err, want) == err, "%s", err); /* so the million before were taken */
	world_free(&w);
}

TEST(test_world_parse_survives_garbage)
{
	/* Random bytes, random tokens from the grammar's alphabet, and truncations of a good
	 * file: never a crash, always a verdict, and every refusal names file and line. */
	static const char *tok[] = { "start", "goal", "circle", "box",   "wall", "#", "1",  "-2.5",
		                         ".5",    "1e3",  "nan",    "x",     "\t",   " ", "\n", "\r\n",
		                         "300",   "0",    "-0",     "1e308", "\xff", "" };
	static char buf[4096];
	world_rng_t r;
	world_rng_seed(&r, 42);
	int accepted = 0;
	for (int iter = 0; iter < 6000; iter++) {
		size_t n = 0;
		if (iter % 3 == 0) {
			n = (size_t)world_rng_int(&r, 0, sizeof buf - 1);
			for (size_t i = 0; i < n; i++)
				buf[i] = (char)world_rng_int(&r, 0, 255);
		} else if (iter % 3 == 1) {
			int k = world_rng_int(&r, 0, 60);
			for (int i = 0; i < k; i++) {
				const char *t = tok[world_rng_int(&r, 0, (int)(sizeof tok / sizeof tok[0]) - 1)];
				size_t l = strlen(t);
				if (n + l + 1 >= sizeof buf)
					break;
				memcpy(buf + n, t, l);
				n += l;
				buf[n++] = world_rng_int(&r, 0, 3) ? ' ' : '\n';
			}
		} else {
			const char *good = "start 0 0 0\ngoal 300 0 10\ncircle 150 0 20\nbox 1 50 20 80\n"
							   "wall 200 -50 200 -20 3\n";
			n = (size_t)world_rng_int(&r, 0, (int)strlen(good));
			memcpy(buf, good, n);
		}
		memset(err, 0x55, sizeof err);
		int rc = world_parse(&w, "g.world", buf, n, err, sizeof err);
		CHECK(rc == 0 || rc == -1);
		if (rc == 0) {
			accepted++;
			CHECK(w.has_start && w.has_goal);
		} else {
			CHECK(memchr(err, '\0', sizeof err) != NULL);
			CHECK_MSG(strncmp(err, "g.world:", 8) == 0, "%s", err);
		}
	}
	CHECK(accepted > 0); /* the truncations of the good file include complete ones */
}

TEST(test_world_load_names_file_errors)
{
	CHECK(world_load(&w, "/nonexistent/dir/x.world", err, sizeof err) == -1);
	CHECK_MSG(strstr(err, "/nonexistent/dir/x.world: cannot open") == err, "%s", err);
	CHECK(world_load(&w, "/tmp", err, sizeof err) == -1); /* a directory */
	CHECK_MSG(strstr(err, "/tmp: ") == err, "%s", err);

	char path[] = "/tmp/test_world_parse_XXXXXX";
	int fd = mkstemp(path);
	CHECK(fd >= 0);
	if (fd < 0)
		return;
	const char *text = "start 0 0 0\ngoal 50 0\ncircle 20 20 x\n";
	CHECK(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
	close(fd);
	CHECK(world_load(&w, path, err, sizeof err) == -1);
	char want[96];
	snprintf(want, sizeof want, "%s:3: circle: R 'x' is not a number", path);
	CHECK_MSG(strstr(err, want) == err, "%s", err);
	unlink(path);
}

TEST(test_world_write_reads_back_identically)
{
	world_t *a = calloc(1, sizeof *a), *b = calloc(1, sizeof *b);
	CHECK(a && b);
	if (!a || !b) {
		free(a);
		free(b);
		return;
	}
	world_init(a, "rt");
	world_set_start(a, 0.1, -3.3, 12.345);
	world_set_goal(a, 1.0 / 3.0, 250, 7.5);
	CHECK(world_add_circle(a, 100.7, 1e-3, 0.3) == 0);
	CHECK(world_add_box(a, 70, 80, 50, 60) == 1);
	CHECK(world_add_wall(a, 30, 40, 70, 95.5, 1.25) == 2);
	CHECK(world_add_wall(a, 30, 40, 30, 40, 1) == -1); /* zero length */
	CHECK(world_add_circle(a, 0, 0, -1) == -1);
	CHECK(world_add_box(a, 0, 0, 0, 5) == -1);
	CHECK(world_add_circle(a, NAN, 0, 1) == -1);
	char *text = world_text_write(a, "round trip\nsecond line");
	CHECK(text != NULL);
	if (!text)
		return;
	size_t len = strlen(text);
	const char *head =
			"# round trip\n# second line\nstart 0.1 -3.3 12.345\ngoal 0.33333333333333331 250 7.5\n"
			"circle 100.7 0.001 0.3\nbox 50 60 70 80\nwall 30 40 70 95.5 1.25\n";
	CHECK_MSG(strcmp(text, head) == 0, "%s", text);
	CHECK_MSG(world_parse(b, "rt", text, len, err, sizeof err) == 0, "%s\n%s", err, text);
	CHECK(b->x == a->x && b->y == a->y && b->heading_deg == a->heading_deg);
	CHECK(b->goal_x == a->goal_x && b->goal_y == a->goal_y && b->goal_tol == a->goal_tol);
	CHECK_EQ(b->n_obstacles, a->n_obstacles);
	for (int i = 0; i < a->n_obstacles && i < b->n_obstacles; i++) {
		b->obs[i].line = 0;
		CHECK_MSG(memcmp(&a->obs[i], &b->obs[i], sizeof a->obs[i]) == 0, "obstacle %d differs", i);
	}
	free(text);
	world_free(a);
	world_free(b);
	free(a);
	free(b);
}

TEST(test_world_check_programmatic_worlds)
{
	world_init(&w, "prog");
	CHECK(world_check(&w, err, sizeof err) == -1);
	CHECK_MSG(strcmp(err, "prog: no start (start X Y HEADING is required once)") == 0, "%s", err);
	world_set_start(&w, 0, 0, 0);
	CHECK(world_check(&w, err, sizeof err) == -1);
	CHECK_MSG(strstr(err, "prog: no goal") == err, "%s", err);
	world_set_goal(&w, 100, 0, 10);
	CHECK(world_check(&w, err, sizeof err) == 0);
	world_add_circle(&w, 100, 5, 3);
	CHECK(world_check(&w, err, sizeof err) == -1);
	CHECK_MSG(strcmp(err, "prog: goal (100, 0): the robot's body (radius 10 cm) would overlap "
	                      "obstacle 0 (circle) by 8.00 cm") == 0,
	          "%s", err);
}

TEST(test_world_parse_number_is_strict)
{
	double v = 7;
	CHECK(world_parse_number("12.5", &v) == WORLD_NUM_OK && v == 12.5);
	CHECK(world_parse_number("-.5e1", &v) == WORLD_NUM_OK && v == -5);
	CHECK(world_parse_number("5.", &v) == WORLD_NUM_OK && v == 5);
	CHECK(world_parse_number("", &v) == WORLD_NUM_SYNTAX);
	CHECK(world_parse_number(" 1", &v) == WORLD_NUM_SYNTAX);
	CHECK(world_parse_number("1 ", &v) == WORLD_NUM_SYNTAX);
	CHECK(world_parse_number("+", &v) == WORLD_NUM_SYNTAX);
	CHECK(world_parse_number("0x1p3", &v) == WORLD_NUM_SYNTAX);
	CHECK(world_parse_number("NaN", &v) == WORLD_NUM_NOT_FINITE);
	CHECK(world_parse_number("+Inf", &v) == WORLD_NUM_NOT_FINITE);
	CHECK(world_parse_number("-1e400", &v) == WORLD_NUM_RANGE);
	CHECK(v == 5); /* untouched by refusals */
}

TEST(test_world_parse_surface_words)
{
	const char *text = "start 0 0 0\ngoal 300 0\n"
					   "circle 100 50 5 rough\n"
					   "box 100 -80 120 -60 smooth dark\n"
					   "wall 200 -50 200 50 glass rough\n"
					   "wall 250 -50 250 50 4 rough   # thickness, then a word\n"
					   "circle 150 80 3\n";
	CHECK_MSG(parse(text) == 0, "%s", err);
	CHECK_EQ(w.n_obstacles, 5);
	CHECK_EQ(w.obs[0].surface, WORLD_SURF_ROUGH);
	CHECK_EQ(w.obs[1].surface, WORLD_SURF_DARK);
	CHECK_EQ(w.obs[2].surface, WORLD_SURF_GLASS | WORLD_SURF_ROUGH);
	CHECK_NEAR(w.obs[2].thick, WORLD_WALL_THICK_DEFAULT_CM, 0);
	CHECK_EQ(w.obs[3].surface, WORLD_SURF_ROUGH);
	CHECK_NEAR(w.obs[3].thick, 4, 0);
	CHECK_EQ(w.obs[4].surface, 0u);
	char buf[64];
	CHECK(strcmp(world_surface_words(WORLD_SURF_ROUGH | WORLD_SURF_GLASS, buf, sizeof buf),
	             "rough glass") == 0);
	CHECK(strcmp(world_surface_words(0, buf, sizeof buf), "") == 0);
}

TEST(test_world_parse_refuses_bad_surface_words)
{
	static const struct {
		const char *line, *want;
	} cases[] = {
		{ "circle 100 50 5 shiny", "t.world:3: circle: unknown surface word 'shiny'" },
		{ "circle 100 50 5 rough smooth", "t.world:3: circle: 'smooth' after 'rough': one sound" },
		{ "box 100 50 120 70 dark glass", "t.world:3: box: 'glass' after 'dark': one light" },
		{ "wall 0 50 10 50 rough rough", "t.world:3: wall: 'rough' after 'rough'" },
		{ "wall 0 50 10 50 rough 3", "t.world:3: wall: unknown surface word '3'" },
		{ "circle 100 50 rough", "t.world:3: circle: R 'rough' is not a number" },
		{ "circle 100 50 5 Rough", "t.world:3: circle: unknown surface word 'Rough'" },
		{ "goal 1 1 5 rough", "t.world:3: goal: extra field 'rough'" },
		{ "circle 100 50 5 inf", "t.world:3: circle: extra field 'inf'" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char text[256];
		snprintf(text, sizeof text, "start 0 0 0\ngoal 300 0\n%s\n", cases[i].line);
		CHECK_MSG(parse(text) != 0, "accepted: %s", cases[i].line);
		CHECK_MSG(strncmp(err, cases[i].want, strlen(cases[i].want)) == 0, "%s -> %s",
		          cases[i].line, err);
	}
}

TEST(test_world_write_keeps_surface_words)
{
	const char *text =
			"start 0 0 0\ngoal 300 0\ncircle 100 50 5 rough dark\nbox 100 -80 120 -60 glass\n";
	CHECK_MSG(parse(text) == 0, "%s", err);
	char *out = world_text_write(&w, NULL);
	CHECK(out != NULL);
	if (!out)
		return;
	CHECK_MSG(strstr(out, "circle 100 50 5 rough dark\n") &&
	                  strstr(out, "box 100 -80 120 -60 glass\n"),
	          "%s", out);
	free(out);
}
