/*
 * libFuzzer harness for the occupancy-grid map reader (sim/world/world_map.c), with ASan and
 * UBSan. The first byte picks the reader: even, the YAML parser on the rest; odd, the image
 * decoder (PGM or PNG) on the rest, and when it decodes, the merge into obstacles under a
 * fixed YAML. Any bytes: a refusal names the file, or the result holds: a YAML's values are
 * in range; an image's samples are within maxval; the obstacles cover exactly the solid
 * pixels (each pixel centre in one rectangle, every rectangle made of solid pixels).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "world/world_map.h"
#include "world/world_query.h"

static void require(int cond)
{
	if (!cond)
		abort();
}

static void check_image(const world_map_image_t *img)
{
	static world_t w;
	world_map_yaml_t m;
	memset(&m, 0, sizeof m);
	m.resolution_m = 0.05;
	m.origin_m[0] = m.origin_m[1] = -50.0;
	m.occupied_thresh = 0.65;
	m.free_thresh = 0.196;
	char err[WORLD_ERR_MAX];
	world_init(&w, "fuzz");
	long n = world_map_add(&w, &m, img, WORLD_SURF_DARK, 1, "f.pgm", err, sizeof err);
	if (n < 0) {
		require(strncmp(err, "f.pgm: ", 7) == 0);
		world_free(&w);
		return;
	}
	require(n == w.n_obstacles);
	/* Small images only: every pixel centre in exactly as many rectangles as it is solid. */
	if ((long)img->width * img->height <= 4096)
		for (int y = 0; y < img->height; y++)
			for (int x = 0; x < img->width; x++) {
				double px = -5000.0 + (x + 0.5) * 5.0,
					   py = -5000.0 + (img->height - 1 - y + 0.5) * 5.0;
				int count = 0;
				for (int i = 0; i < w.n_obstacles; i++)
					count += world_obstacle_sdist(&w.obs[i], px, py) < 0;
				require(count == world_map_solid(&m, img, x, y));
			}
	world_free(&w);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char err[WORLD_ERR_MAX];
	if (size == 0)
		return 0;
	if ((data[0] & 1) == 0) {
		world_map_yaml_t m;
		const char *yaml = (const char *)data + 1;
		if (world_map_parse_yaml(&m, "f.yaml", yaml, size - 1, err, sizeof err) != 0) {
			require(strncmp(err, "f.yaml:", 7) == 0 && memchr(err, '\0', sizeof err) != NULL);
			return 0;
		}
		require(m.resolution_m >= WORLD_MAP_MIN_RES_M && m.resolution_m <= WORLD_MAP_MAX_RES_M);
		require(m.free_thresh >= 0 && m.free_thresh <= m.occupied_thresh && m.occupied_thresh <= 1);
		require(m.image[0] != '\0' && m.image_line > 0);
		return 0;
	}
	world_map_image_t img;
	if (world_map_decode_image(&img, "f.pgm", data + 1, size - 1, err, sizeof err) != 0) {
		require(strncmp(err, "f.pgm", 5) == 0 && img.v == NULL);
		return 0;
	}
	require(img.width > 0 && img.height > 0 && img.maxval > 0);
	for (long i = 0; i < (long)img.width * img.height; i++)
		require(img.v[i] <= img.maxval);
	check_image(&img);
	world_map_image_free(&img);
	return 0;
}
