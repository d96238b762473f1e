/*
 * world_map.h: occupancy-grid maps as obstacles, read from the ROS map_server format: a
 * YAML file naming an image and how to read it, e.g.
 *
 *     image: flat.pgm                # relative to the YAML file (or absolute)
 *     resolution: 0.05               # metres per pixel
 *     origin: [-1.0, -0.5, 0.0]      # the lower-left pixel's corner: x, y (m), yaw (rad)
 *     negate: 0                      # 1: white is occupied
 *     occupied_thresh: 0.65          # occupancy above this: occupied
 *     free_thresh: 0.196             # below this: free
 *     mode: trinary                  # optional: trinary (default) or scale
 *
 * The image: PGM (P2 text or P5 binary, maxval up to 65535) or PNG (any bit depth and colour
 * type; colour channels are averaged, alpha is ignored), row 0 at the top. As in ROS, a
 * pixel's occupancy is (maxval - v) / maxval (v / maxval with negate: 1). Pixels that are not
 * free (occupied, or between the thresholds: unknown) become obstacles: the simulator does
 * not invent floor that the map does not know. Solid pixels are merged into rectangles that
 * cover exactly them (greedily, as wide then as tall as they go), boxes when yaw is 0 and
 * rotated rectangles (walls) otherwise.
 *
 * Errors name the file and line (YAML, P2 images) or the pixel (x from the left, y from the
 * top). Guards against absurd input: a YAML of at most WORLD_MAP_MAX_YAML_BYTES, images of
 * at most WORLD_MAP_MAX_SIDE pixels a side and WORLD_MAP_MAX_PIXELS in all, and the world's
 * limits on coordinates and obstacles.
 */
#ifndef WORLD_MAP_H
#define WORLD_MAP_H

#include <stddef.h>
#include <stdint.h>

#include "world/world.h"

#define WORLD_MAP_MAX_YAML_BYTES  65536L
#define WORLD_MAP_MAX_SIDE        16384
#define WORLD_MAP_MAX_PIXELS      (64L * 1024 * 1024)
/* a P2 file's worst */
#define WORLD_MAP_MAX_IMAGE_BYTES (WORLD_MAP_MAX_PIXELS * 8 + 65536)
#define WORLD_MAP_MIN_RES_M       1e-4 /* 0.1 mm a pixel */
#define WORLD_MAP_MAX_RES_M       10.0 /* a pixel wider than 10 m is not a map */

typedef enum { WORLD_MAP_TRINARY = 0, WORLD_MAP_SCALE = 1 } world_map_mode_t;

/* What the YAML file says. */
typedef struct {
	char image[WORLD_MAX_LINE + 1]; /* as written */
	int image_line;
	double resolution_m;
	double origin_m[3]; /* x, y in metres, yaw in radians */
	int negate;
	double occupied_thresh, free_thresh;
	world_map_mode_t mode;
} world_map_yaml_t;

/* A decoded image: width x height samples, row 0 at the top, 0..maxval (colour: the sum of
 * the three channels, with maxval three times the channels'). */
typedef struct {
	int width, height;
	unsigned maxval;
	uint16_t *v;
} world_map_image_t;

/* Parses the YAML text[0..len-1]; name is used in messages ("NAME:LINE: what"). Every key
 * but mode is required, once. Returns 0, or -1 with the message in err. */
int world_map_parse_yaml(world_map_yaml_t *m, const char *name, const char *text, size_t len,
                         char *err, size_t errlen);
/* Decodes a PGM or PNG image held in data[0..len-1] into *img (free with
 * world_map_image_free()). Returns 0, or -1 with "NAME: what" in err. */
int world_map_decode_image(world_map_image_t *img, const char *name, const unsigned char *data,
                           size_t len, char *err, size_t errlen);
/* Frees the samples (safe on a zeroed image). */
void world_map_image_free(world_map_image_t *img);

/* Is the pixel at column x, row y (from the top) solid (not free) under m's thresholds? */
int world_map_solid(const world_map_yaml_t *m, const world_map_image_t *img, int x, int y);
/* Adds the solid pixels of img, placed as m says, to w as rectangles of the given surface
 * (world.h's WORLD_SURF_* bits) and source line. Returns the number added, or -1 with
 * "NAME: what" in err (the map beyond the world's limits, too many obstacles, no memory):
 * then nothing was added. */
long world_map_add(world_t *w, const world_map_yaml_t *m, const world_map_image_t *img,
                   unsigned surface, int line, const char *name, char *err, size_t errlen);
/* Reads the YAML at yaml_path and its image (relative to the YAML's directory) and adds the
 * map to w as world_map_add() does. */
long world_map_load(world_t *w, const char *yaml_path, unsigned surface, int line, char *err,
                    size_t errlen);

/* dir_of(base) joined with rel (rel itself when absolute or base has no directory) into
 * out. Returns 0, or -1 when it does not fit. */
int world_map_join_path(char *out, size_t size, const char *base, const char *rel);

#endif
