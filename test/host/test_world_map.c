/* Host tests of the occupancy-grid map reader (sim/world/world_map.c) and of the `map` line
 * of world files: the YAML subset, PGM and PNG images, the exact merge into rectangles, the
 * placement, every refusal with its file and line or pixel, and the shipped flat. Run from
 * the repository root (make test does). */
#include <png.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testlib.h"
#include "world/path.h"
#include "world/world_gen.h"
#include "world/world_map.h"
#include "world/world_query.h"

static world_t w;
static char err[WORLD_ERR_MAX];

static const char *good_yaml = "# a map\n"
							   "---\n"
							   "image: 'room.pgm'   # quoted\n"
							   "resolution: 0.05\r\n"
							   "origin: [ -1.5, 2, 0.0 ]\n"
							   "negate: 0\n"
							   "occupied_thresh: 0.65\n"
							   "free_thresh: 0.196\n"
							   "mode: trinary\n";

static int yaml(const char *text, world_map_yaml_t *m)
{
	err[0] = '\0';
	return world_map_parse_yaml(m, "m.yaml", text, strlen(text), err, sizeof err);
}

TEST(test_world_map_yaml_accepts_map_server_files)
{
	world_map_yaml_t m;
	CHECK_MSG(yaml(good_yaml, &m) == 0, "%s", err);
	CHECK(strcmp(m.image, "room.pgm") == 0);
	CHECK_EQ(m.image_line, 3);
	CHECK_NEAR(m.resolution_m, 0.05, 0);
	CHECK_NEAR(m.origin_m[0], -1.5, 0);
	CHECK_NEAR(m.origin_m[1], 2, 0);
	CHECK_NEAR(m.origin_m[2], 0, 0);
	CHECK_EQ(m.negate, 0);
	CHECK_NEAR(m.occupied_thresh, 0.65, 0);
	CHECK_NEAR(m.free_thresh, 0.196, 0);
	CHECK_EQ(m.mode, WORLD_MAP_TRINARY);
	/* mode is optional; negate may be a boolean; "image" may hold a '#' not after a blank. */
	CHECK_MSG(yaml("image: \"a#b.png\"\nresolution: 1\norigin: [0,0,0]\nnegate: true\n"
	               "occupied_thresh: 1\nfree_thresh: 0\n",
	               &m) == 0,
	          "%s", err);
	CHECK(strcmp(m.image, "a#b.png") == 0 && m.negate == 1);
}

static const struct {
	const char *text;
	const char *want;
} bad_yaml[] = {
	{ "image: a.pgm\nresolution: 0.05\n", "m.yaml:2: missing key 'origin'" },
	{ "image: a.pgm\nimage: b.pgm\n", "m.yaml:2: duplicate key 'image' (first given at line 1)" },
	{ "image: a.pgm\nresolutoin: 0.05\n", "m.yaml:2: unknown key 'resolutoin'" },
	{ "image a.pgm\n", "m.yaml:1: expected 'key: value', got 'image a.pgm'" },
	{ "image:\n", "m.yaml:1: image: no value" },
	{ "resolution: fine\n", "m.yaml:1: resolution: 'fine' is not a number" },
	{ "resolution: 0\n", "m.yaml:1: resolution: 0 m per pixel is outside" },
	{ "resolution: -0.05\n", "m.yaml:1: resolution: -0.05 m per pixel is outside" },
	{ "resolution: 50\n", "m.yaml:1: resolution: 50 m per pixel is outside" },
	{ "origin: [1, 2]\n", "m.yaml:1: origin: expected [X, Y, YAW]" },
	{ "origin: [1, 2, 3, 4]\n", "m.yaml:1: origin: expected [X, Y, YAW]" },
	{ "origin: 1, 2, 3\n", "m.yaml:1: origin: expected [X, Y, YAW]" },
	{ "origin: [1, x, 0]\n", "m.yaml:1: origin: 'x' is not a number" },
	{ "origin: [1, nan, 0]\n", "m.yaml:1: origin: 'nan' is not a number" },
	{ "origin: [1000, 0, 0]\n", "m.yaml:1: origin: 1000 m is beyond the world's limit" },
	{ "origin: [0, 0, 9]\n", "m.yaml:1: origin: yaw 9 is beyond" },
	{ "negate: 2\n", "m.yaml:1: negate: '2' is not 0 or 1" },
	{ "occupied_thresh: 1.5\n", "m.yaml:1: occupied_thresh: 1.5 is outside 0..1" },
	{ "free_thresh: x\n", "m.yaml:1: free_thresh: 'x' is not a number" },
	{ "mode: raw\n", "m.yaml:1: mode: raw is not supported" },
	{ "mode: fancy\n", "m.yaml:1: mode: 'fancy' is not trinary or scale" },
	{ "image: 'a.pgm\n", "m.yaml:1: image: bad value" },
	{ "image: a.pgm\x01\n", "m.yaml:1: control character 0x01 in column 13" },
	{ "image: a.pgm\nresolution: 1\norigin: [0,0,0]\nnegate: 0\noccupied_thresh: 0.2\nfree_thresh: 0.3\n",
	  "m.yaml:6: free_thresh 0.3 is above occupied_thresh 0.2" },
	{ "", "m.yaml:1: missing key 'image'" },
};

TEST(test_world_map_yaml_refuses_each_error_with_file_and_line)
{
	world_map_yaml_t m;
	for (size_t i = 0; i < sizeof bad_yaml / sizeof bad_yaml[0]; i++) {
		CHECK_MSG(yaml(bad_yaml[i].text, &m) == -1, "case %zu accepted", i);
		CHECK_MSG(strstr(err, bad_yaml[i].want) == err, "case %zu: got \"%s\", want \"%s...\"", i,
		          err, bad_yaml[i].want);
	}
}

/* ---------------------------------------------------------------- images */

static world_map_image_t img;

static int decode(const void *data, size_t len)
{
	err[0] = '\0';
	world_map_image_free(&img);
	return world_map_decode_image(&img, "i.pgm", data, len, err, sizeof err);
}

TEST(test_world_map_pgm_text_and_binary)
{
	const char *p2 = "P2\n# a comment\n3 2 # another\n15\n0 1 2\n13 14\n15\n";
	CHECK_MSG(decode(p2, strlen(p2)) == 0, "%s", err);
	CHECK(img.width == 3 && img.height == 2 && img.maxval == 15);
	CHECK(img.v[0] == 0 && img.v[2] == 2 && img.v[3] == 13 && img.v[5] == 15);
	static const unsigned char p5[] = "P5 2 2 255\n\x00\x7f\x80\xff";
	CHECK_MSG(decode(p5, sizeof p5 - 1) == 0, "%s", err);
	CHECK(img.v[0] == 0 && img.v[1] == 127 && img.v[2] == 128 && img.v[3] == 255);
	/* 16-bit samples are big-endian. */
	static const unsigned char p16[] = "P5\n2 1\n1000\n\x03\xe8\x00\x01";
	CHECK_MSG(decode(p16, sizeof p16 - 1) == 0, "%s", err);
	CHECK(img.maxval == 1000 && img.v[0] == 1000 && img.v[1] == 1);
}

static const struct {
	const char *data;
	size_t len; /* 0: strlen */
	const char *want;
} bad_images[] = {
	{ "GIF89a...", 0, "i.pgm: not a PGM (P2, P5) or PNG image (it starts with 'GIF89a..')" },
	{ "P5 2 2", 0, "i.pgm: header ends before the maxval" },
	{ "P5 0 2 255\n", 0, "i.pgm: header: width is not a number > 0" },
	{ "P5 2x 2 255\n", 0, "i.pgm: header: width is not a number > 0" },
	{ "P5 99999 2 255\n", 0, "i.pgm: width larger than 16384" },
	{ "P5 2 2 70000\n", 0, "i.pgm: maxval larger than 65535" },
	{ "P5 16384 16384 255\n", 0, "i.pgm: 16384 x 16384 pixels: more than" },
	{ "P5 2 2 255\n\x01\x02\x03", 0, "i.pgm: truncated: pixel (1, 1) is missing (3 of 4)" },
	{ "P5 2 2 100\n\x01\x02\x03\xc8", 15, "i.pgm: pixel (1, 1): value 200 is above maxval 100" },
	{ "P2 2 2 9\n1 2\n3\n", 0, "i.pgm:4: truncated: pixel (1, 1) is missing" },
	{ "P2 2 2 9\n1 2\n3 10\n", 0, "i.pgm:3: pixel (1, 1): not a value 0..9" },
	{ "P2 2 2 9\n1 2\n3 x\n", 0, "i.pgm:3: pixel (1, 1): not a value 0..9" },
	{ "P2 2 1 9\n1 2 3\n", 0, "i.pgm:2: more than 2 x 1 values" },
	{ "P2 2 1 9\n1 2 z\n", 0, "i.pgm:2: not a number after the last pixel" },
	{ "\x89PNG\r\n\x1a\nbroken", 0, "i.pgm: not a readable PNG" },
};

TEST(test_world_map_images_refuse_each_error_with_the_pixel)
{
	for (size_t i = 0; i < sizeof bad_images / sizeof bad_images[0]; i++) {
		size_t len = bad_images[i].len ? bad_images[i].len : strlen(bad_images[i].data);
		CHECK_MSG(decode(bad_images[i].data, len) == -1, "case %zu accepted", i);
		CHECK_MSG(strstr(err, bad_images[i].want) == err, "case %zu: got \"%s\", want \"%s...\"", i,
		          err, bad_images[i].want);
		CHECK(img.v == NULL);
	}
}

/* A PNG of the given format made by libpng, for the reader to read back. */
static void *make_png(int width, int height, png_uint_32 format, const void *pixels, size_t *len)
{
	png_image pi;
	memset(&pi, 0, sizeof pi);
	pi.version = PNG_IMAGE_VERSION;
	pi.width = (png_uint_32)width;
	pi.height = (png_uint_32)height;
	pi.format = format;
	png_alloc_size_t size = 0;
	if (!png_image_write_to_memory(&pi, NULL, &size, 0, pixels, 0, NULL))
		return NULL;
	void *mem = malloc(size);
	if (mem && !png_image_write_to_memory(&pi, mem, &size, 0, pixels, 0, NULL)) {
		free(mem);
		return NULL;
	}
	*len = size;
	return mem;
}

TEST(test_world_map_png_grey_and_colour)
{
	unsigned char grey[6] = { 0, 10, 128, 200, 254, 255 };
	size_t len;
	void *png = make_png(3, 2, PNG_FORMAT_GRAY, grey, &len);
	CHECK(png != NULL);
	if (!png)
		return;
	CHECK_MSG(decode(png, len) == 0, "%s", err);
	free(png);
	CHECK(img.width == 3 && img.height == 2 && img.maxval == 765);
	for (int i = 0; i < 6; i++)
		CHECK_EQ(img.v[i], 3 * grey[i]);
	/* Colour channels are averaged (their sum over three times the maximum); alpha is not
	 * looked at. */
	unsigned char rgba[8] = { 255, 0, 0, 255, 10, 20, 30, 0 };
	png = make_png(2, 1, PNG_FORMAT_RGBA, rgba, &len);
	CHECK(png != NULL);
	if (!png)
		return;
	CHECK_MSG(decode(png, len) == 0, "%s", err);
	free(png);
	CHECK_EQ(img.v[0], 255);
	CHECK_EQ(img.v[1], 60);
}

/* ---------------------------------------------------------------- the obstacles */

static world_map_yaml_t meta(double res, double ox, double oy, double yaw)
{
	world_map_yaml_t m;
	memset(&m, 0, sizeof m);
	m.resolution_m = res;
	m.origin_m[0] = ox;
	m.origin_m[1] = oy;
	m.origin_m[2] = yaw;
	m.occupied_thresh = 0.65;
	m.free_thresh = 0.196;
	return m;
}

/* An image of w x h 8-bit samples, all free (254). */
static void blank(int width, int height)
{
	world_map_image_free(&img);
	img.width = width;
	img.height = height;
	img.maxval = 255;
	img.v = malloc((size_t)width * height * sizeof *img.v);
	for (int i = 0; i < width * height; i++)
		img.v[i] = 254;
}

/* Is pixel (x, y)'s centre inside an obstacle of w, and inside exactly one? */
static int covered(const world_map_yaml_t *m, int x, int y, int *count)
{
	double res = 100 * m->resolution_m, c = cos(m->origin_m[2]), s = sin(m->origin_m[2]);
	double lx = (x + 0.5) * res, ly = (img.height - 1 - y + 0.5) * res;
	double px = 100 * m->origin_m[0] + c * lx - s * ly, py = 100 * m->origin_m[1] + s * lx + c * ly;
	*count = 0;
	for (int i = 0; i < w.n_obstacles; i++)
		*count += world_obstacle_sdist(&w.obs[i], px, py) < 0;
	return *count > 0;
}

TEST(test_world_map_rectangles_cover_exactly_the_solid_pixels)
{
	world_rng_t r;
	world_rng_seed(&r, 8);
	const double yaws[3] = { 0.0, 0.3, -2.0 };
	for (int k = 0; k < 30; k++) {
		int wd = world_rng_int(&r, 1, 40), ht = world_rng_int(&r, 1, 40);
		blank(wd, ht);
		/* Random blocks, lines and speckle of occupied (0) and unknown (205) pixels. */
		for (int b = world_rng_int(&r, 0, 12); b > 0; b--) {
			int x0 = world_rng_int(&r, 0, wd - 1), y0 = world_rng_int(&r, 0, ht - 1);
			int x1 = world_rng_int(&r, x0, wd - 1), y1 = world_rng_int(&r, y0, ht - 1);
			uint16_t v = world_rng_int(&r, 0, 1) ? 0 : 205;
			for (int y = y0; y <= y1; y++)
				for (int x = x0; x <= x1; x++)
					img.v[y * wd + x] = v;
		}
		for (int i = world_rng_int(&r, 0, 30); i > 0; i--)
			img.v[world_rng_int(&r, 0, wd * ht - 1)] = 0;
		world_map_yaml_t m =
				meta(0.05, world_rng_uniform(&r, -5, 5), world_rng_uniform(&r, -5, 5), yaws[k % 3]);
		world_free(&w);
		world_init(&w, "map");
		long n = world_map_add(&w, &m, &img, WORLD_SURF_ROUGH, 7, "i.pgm", err, sizeof err);
		CHECK_MSG(n >= 0, "%s", err);
		long solid = 0;
		int wrong = 0;
		for (int y = 0; y < ht && !wrong; y++)
			for (int x = 0; x < wd && !wrong; x++) {
				int count, s = world_map_solid(&m, &img, x, y);
				solid += s;
				covered(&m, x, y, &count);
				if (count != s) {
					wrong = 1;
					testlib_fail(__FILE__, __LINE__,
					             "map %d: pixel (%d, %d) solid %d covered %d times", k, x, y, s,
					             count);
				}
			}
		CHECK(n <= solid);
		CHECK_EQ(w.n_obstacles, n);
		for (int i = 0; i < w.n_obstacles; i++)
			CHECK(w.obs[i].line == 7 && w.obs[i].from_map && w.obs[i].surface == WORLD_SURF_ROUGH &&
			      w.obs[i].kind == (yaws[k % 3] == 0.0 ? WORLD_BOX : WORLD_WALL));
	}
	/* A solid block is one rectangle; a checkerboard is one per pixel. */
	blank(9, 7);
	for (int i = 0; i < 63; i++)
		img.v[i] = 0;
	world_map_yaml_t m = meta(0.1, 0, 0, 0);
	world_free(&w);
	world_init(&w, "map");
	CHECK_EQ(world_map_add(&w, &m, &img, 0, 1, "i", err, sizeof err), 1);
	CHECK_NEAR(w.obs[0].x0, 0, 1e-12);
	CHECK_NEAR(w.obs[0].x1, 90, 1e-9);
	CHECK_NEAR(w.obs[0].y1, 70, 1e-9);
	for (int i = 0; i < 63; i++)
		img.v[i] = (i % 9 + i / 9) % 2 ? 254 : 0;
	world_free(&w);
	world_init(&w, "map");
	CHECK_EQ(world_map_add(&w, &m, &img, 0, 1, "i", err, sizeof err), 32);
}

TEST(test_world_map_placement_thresholds_and_negate)
{
	/* 4 x 2 pixels of 10 cm, origin (-1 m, 0.5 m): pixel (0, 0) is the top left one, its
	 * cell x -100..-90, y 60..70. */
	blank(4, 2);
	img.v[0] = 0;   /* occupied */
	img.v[5] = 205; /* unknown (map_saver's grey): solid */
	img.v[6] = 100; /* occupancy 0.61: between the thresholds: solid */
	img.v[7] = 206; /* occupancy 0.192: free */
	world_map_yaml_t m = meta(0.1, -1.0, 0.5, 0);
	world_free(&w);
	world_init(&w, "map");
	CHECK_EQ(world_map_add(&w, &m, &img, 0, 3, "i", err, sizeof err), 2);
	CHECK_NEAR(w.obs[0].x0, -100, 1e-9);
	CHECK_NEAR(w.obs[0].x1, -90, 1e-9);
	CHECK_NEAR(w.obs[0].y0, 60, 1e-9);
	CHECK_NEAR(w.obs[0].y1, 70, 1e-9);
	CHECK_NEAR(w.obs[1].x0, -90, 1e-9); /* pixels (1, 1) and (2, 1) */
	CHECK_NEAR(w.obs[1].x1, -70, 1e-9);
	CHECK_NEAR(w.obs[1].y0, 50, 1e-9);
	CHECK_NEAR(w.obs[1].y1, 60, 1e-9);
	/* Negated, white is occupied: the free pixels (254) become solid, black ones free. */
	m.negate = 1;
	world_free(&w);
	world_init(&w, "map");
	long n = world_map_add(&w, &m, &img, 0, 3, "i", err, sizeof err);
	CHECK(n > 0);
	int count;
	CHECK(!covered(&m, 0, 0, &count));
	CHECK(covered(&m, 1, 0, &count));
	/* A map beyond the world's limits is refused whole. */
	m = meta(1.0, 99.0, 0, 0);
	world_free(&w);
	world_init(&w, "map");
	CHECK_EQ(world_map_add(&w, &m, &img, 0, 3, "i", err, sizeof err), -1);
	CHECK_MSG(strstr(err, "i: the map's corner (10300.0, 0.0) cm is beyond the world's limit") ==
	                  err,
	          "%s", err);
	CHECK_EQ(w.n_obstacles, 0);
}

TEST(test_world_map_too_many_rectangles_are_refused_before_any_is_added)
{
	/* A checkerboard of 2000 x 1001 pixels: 1,001,000 rectangles, more than a world holds. */
	blank(2000, 1001);
	for (int y = 0; y < 1001; y++)
		for (int x = 0; x < 2000; x++)
			img.v[y * 2000 + x] = (x + y) % 2 ? 254 : 0;
	world_map_yaml_t m = meta(0.05, -50, -25, 0);
	world_free(&w);
	world_init(&w, "map");
	CHECK_EQ(world_map_add(&w, &m, &img, 0, 3, "big.pgm", err, sizeof err), -1);
	CHECK_MSG(strstr(err, "big.pgm: 1001000 rectangles: the world would hold more than 1000000") ==
	                  err,
	          "%s", err);
	CHECK_EQ(w.n_obstacles, 0);
	world_map_image_free(&img);
}

/* ---------------------------------------------------------------- the map line */

static char dir[64];

static void put(const char *rel, const void *data, size_t len)
{
	char path[256];
	snprintf(path, sizeof path, "%s/%s", dir, rel);
	FILE *f = fopen(path, "wb");
	CHECK(f != NULL);
	if (f) {
		CHECK(fwrite(data, 1, len, f) == len);
		fclose(f);
	}
}

static int load_world(const char *text)
{
	put("sub/t.world", text, strlen(text));
	char path[256];
	snprintf(path, sizeof path, "%s/sub/t.world", dir);
	err[0] = '\0';
	return world_load(&w, path, err, sizeof err);
}

/* The error with the temporary directory replaced by "D". */
static const char *msg(void)
{
	static char out[WORLD_ERR_MAX];
	size_t dl = strlen(dir), o = 0;
	for (const char *p = err; *p && o + 2 < sizeof out;) {
		if (strncmp(p, dir, dl) == 0) {
			out[o++] = 'D';
			p += dl;
		} else {
			out[o++] = *p++;
		}
	}
	out[o] = '\0';
	return out;
}

TEST(test_world_map_line_in_world_files)
{
	snprintf(dir, sizeof dir, "/tmp/test_world_map_XXXXXX");
	CHECK(mkdtemp(dir) != NULL);
	char sub[96];
	snprintf(sub, sizeof sub, "%s/sub", dir);
	mkdir(sub, 0700);
	mkdir(strcat(sub, "/maps"), 0700);
	/* A 3 x 3 room of 1 m pixels around the origin with a post in the middle; the image is
	 * found beside the YAML, the YAML beside the world. */
	const char *room = "P2 5 5 1\n0 0 0 0 0\n0 1 1 1 0\n0 1 0 1 0\n0 1 1 1 0\n0 0 0 0 0\n";
	put("sub/maps/room.pgm", room, strlen(room));
	const char *y = "image: room.pgm\nresolution: 1\norigin: [-2.5, -2.5, 0]\nnegate: 0\n"
					"occupied_thresh: 0.65\nfree_thresh: 0.196\n";
	put("sub/maps/room.yaml", y, strlen(y));
	CHECK_MSG(load_world("start -100 -100 0\ngoal 100 100\nmap maps/room.yaml rough glass\n") == 0,
	          "%s", msg());
	CHECK(w.n_obstacles >= 5);
	for (int i = 0; i < w.n_obstacles; i++)
		CHECK(w.obs[i].line == 3 && w.obs[i].surface == (WORLD_SURF_ROUGH | WORLD_SURF_GLASS));
	CHECK(world_collides(&w, 0, 0, 1)); /* the post */
	CHECK(!world_collides(&w, -100, 0, 10));
	path_result_t p;
	CHECK_EQ(path_shortest(&w, &p), PATH_OK); /* around the post */
	CHECK(p.length_cm > hypot(200, 200) + 1);
	path_free(&p);
	CHECK_MSG(load_world("start -100 -100 0\ngoal 100 100\n"
	                     "map maps/room.yaml smooth\nmap maps/room.yaml\n") == 0,
	          "%s", msg());

	static const struct {
		const char *world;
		const char *want;
	} bad[] = {
		{ "start -100 -100 0\ngoal 100 100\nmap\n",
		  "D/sub/t.world:3: map: missing field FILE.yaml" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/none.yaml\n",
		  "D/sub/t.world:3: map: D/sub/maps/none.yaml: cannot open" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps\n",
		  "D/sub/t.world:3: map: D/sub/maps: not a regular file" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/room.yaml shiny\n",
		  "D/sub/t.world:3: map: unknown surface word 'shiny'" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/room.yaml rough smooth\n",
		  "D/sub/t.world:3: map: 'smooth' after 'rough': one sound (smooth, rough) word at most" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/room.yaml dark glass\n",
		  "D/sub/t.world:3: map: 'glass' after 'dark'" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/room.yaml rough dark 3\n",
		  "D/sub/t.world:3: map: extra field '3'" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/bad.yaml\n",
		  "D/sub/t.world:3: map: D/sub/maps/bad.yaml:2: resolution: 'x' is not a number" },
		{ "start -100 -100 0\ngoal 100 100\nmap maps/badimg.yaml\n",
		  "D/sub/t.world:3: map: D/sub/maps/bad.pgm:3: pixel (2, 1): not a value 0..1" },
		{ "start 0 0 0\ngoal 100 100\nmap maps/room.yaml\n",
		  "D/sub/t.world:1: start (0, 0) is inside the map of line 3 (its cells at x -50..50, y -50..50 cm)" },
	};
	put("sub/maps/bad.yaml", "image: room.pgm\nresolution: x\n", 31);
	const char *badimg = "P2 3 2 1\n0 0 0\n0 0 7\n";
	put("sub/maps/bad.pgm", badimg, strlen(badimg));
	const char *by =
			"image: bad.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.1\n";
	put("sub/maps/badimg.yaml", by, strlen(by));
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		CHECK_MSG(load_world(bad[i].world) == -1, "case %zu accepted", i);
		CHECK_MSG(strstr(msg(), bad[i].want) == msg(), "case %zu: got \"%s\", want \"%s...\"", i,
		          msg(), bad[i].want);
	}
	char cmd[160];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	CHECK(system(cmd) == 0);
}

TEST(test_world_map_the_shipped_flat)
{
	CHECK_MSG(world_load(&w, "worlds/flat.world", err, sizeof err) == 0, "%s", err);
	printf("  worlds/flat.world: %d obstacles from the map\n", w.n_obstacles);
	CHECK(w.n_obstacles >= 40);
	for (int i = 0; i < w.n_obstacles; i++)
		CHECK(w.obs[i].from_map);
	/* A 20 cm body passes the living room door (x 300..380 at y 290) and the bathroom door
	 * (x 400..470 at y 380); the walls beside them are solid. */
	CHECK(!world_collides(&w, 340, 290, 10) && world_collides(&w, 250, 290, 1));
	CHECK(!world_collides(&w, 435, 380, 10) && world_collides(&w, 520, 380, 1));
	path_result_t p;
	CHECK_EQ(path_shortest(&w, &p), PATH_OK);
	int through[2] = { 0, 0 };
	for (int i = 1; i < p.n_points; i++) {
		geom_vec_t a = p.points[i - 1], b = p.points[i];
		const double wall_y[2] = { 290, 380 }, door[2][2] = { { 300, 380 }, { 400, 470 } };
		for (int k = 0; k < 2; k++)
			if ((a.y - wall_y[k]) * (b.y - wall_y[k]) <= 0 && a.y != b.y) {
				double x = a.x + (b.x - a.x) * (wall_y[k] - a.y) / (b.y - a.y);
				through[k] |= x > door[k][0] && x < door[k][1];
			}
	}
	CHECK_MSG(through[0] && through[1], "the shortest path misses a door (%d %d)", through[0],
	          through[1]);
	printf("  shortest path %.1f cm, %s\n", p.length_cm, path_method_name(p.method));
	path_free(&p);
	world_free(&w);
}
