/*
 * world_map.c: the map reader of world_map.h: the YAML subset map_server files use, PGM and
 * PNG images (PNG through libpng's simplified API), and the merge of solid pixels into
 * rectangles.
 *
 * YAML: one "key: value" a line, '#' comments, a "---" or "..." document marker; a value is
 * a plain or quoted scalar, or for origin a flow sequence "[x, y, yaw]". That is what map
 * files hold; anything else (block sequences, nested maps) is refused by line, not guessed.
 */
#include "world/world_map.h"

#include <ctype.h>
#include <limits.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- messages */

#define map_fail world_errorf

static const char *safe(const char *s, size_t len, char *buf, size_t size)
{
	return world_quote(s, len, buf, size);
}

/* ---------------------------------------------------------------- YAML */

enum { K_IMAGE, K_RESOLUTION, K_ORIGIN, K_NEGATE, K_OCC, K_FREE, K_MODE, K_COUNT };
static const char *const keys[K_COUNT] = { "image",           "resolution",  "origin", "negate",
	                                       "occupied_thresh", "free_thresh", "mode" };

static int yaml_number(const char *s, double *v)
{
	return world_parse_number(s, v) == WORLD_NUM_OK ? 0 : -1;
}

/* Strips blanks at both ends of s[0..*len-1]; returns the new start. */
static const char *trim(const char *s, size_t *len)
{
	while (*len > 0 && (*s == ' ' || *s == '\t')) {
		s++;
		(*len)--;
	}
	while (*len > 0 && (s[*len - 1] == ' ' || s[*len - 1] == '\t'))
		(*len)--;
	return s;
}

/* Copies a scalar (plain, 'single' or "double" quoted, without escapes) into out. */
static int yaml_scalar(const char *v, size_t len, char *out, size_t size)
{
	if (len >= 2 && (v[0] == '\'' || v[0] == '"')) {
		if (v[len - 1] != v[0])
			return -1;
		v++;
		len -= 2;
		if (memchr(v, v[-1], len) || memchr(v, '\\', len))
			return -1;
	}
	if (len == 0 || len >= size)
		return -1;
	memcpy(out, v, len);
	out[len] = '\0';
	return 0;
}

/* Where the reader is, for its messages. */
typedef struct {
	const char *name;
	char *err;
	size_t errlen;
	int line;
} yaml_reader_t;

/* A refusal at the reader's line. */
#define yaml_fail(r, ...) map_fail((r)->err, (r)->errlen, (r)->name, (r)->line, __VA_ARGS__)

/* Refuses a line too long or holding a control character (tabs are blanks). */
static int yaml_check_line(const yaml_reader_t *reader, const char *text, size_t len)
{
	if (len > WORLD_MAX_LINE)
		return yaml_fail(reader, "line longer than %d characters", WORLD_MAX_LINE);
	for (size_t i = 0; i < len; i++)
		if ((unsigned char)text[i] < 0x20 && text[i] != '\t')
			return yaml_fail(reader, "control character 0x%02X in column %zu",
			                 (unsigned char)text[i], i + 1);
	return 0;
}

/* The line's length without its comment: one starts at '#' at the line's start or after a blank. */
static size_t yaml_uncommented_length(const char *text, size_t len)
{
	for (size_t i = 0; i < len; i++)
		if (text[i] == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t'))
			return i;
	return len;
}

/* The key of s[0..kl-1], or K_COUNT for none. */
static int yaml_key(const char *text, size_t key_len)
{
	int k;
	for (k = 0; k < K_COUNT; k++)
		if (strlen(keys[k]) == key_len && memcmp(keys[k], text, key_len) == 0)
			break;
	return k;
}

/* origin: "[x, y, yaw]", metres and radians, within the world's limits. */
static int yaml_read_origin(world_map_yaml_t *m, const yaml_reader_t *reader, const char *value,
                            size_t value_len)
{
	char quote[160], number_text[WORLD_MAX_LINE + 1];
	if (value[0] != '[' || value[value_len - 1] != ']')
		return yaml_fail(reader, "origin: expected [X, Y, YAW], got '%s'",
		                 safe(value, value_len, quote, sizeof quote));
	const char *at = value + 1, *end = value + value_len - 1;
	for (int i = 0; i < 3; i++) {
		const char *comma = memchr(at, ',', (size_t)(end - at));
		const char *stop = i < 2 ? comma : end;
		if (!stop || (i == 2 && memchr(at, ',', (size_t)(end - at))))
			return yaml_fail(reader, "origin: expected [X, Y, YAW], got '%s'",
			                 safe(value, value_len, quote, sizeof quote));
		size_t item_len = (size_t)(stop - at);
		const char *item = trim(at, &item_len);
		if (item_len >= sizeof number_text ||
		    (memcpy(number_text, item, item_len), number_text[item_len] = '\0',
		     yaml_number(number_text, &m->origin_m[i])))
			return yaml_fail(reader, "origin: '%s' is not a number",
			                 safe(item, item_len, quote, sizeof quote));
		at = stop + 1;
	}
	for (int i = 0; i < 2; i++)
		if (fabs(m->origin_m[i]) > WORLD_COORD_LIMIT_CM / 100.0)
			return yaml_fail(reader, "origin: %g m is beyond the world's limit of +-%g m",
			                 m->origin_m[i], WORLD_COORD_LIMIT_CM / 100.0);
	if (fabs(m->origin_m[2]) > 2.0 * GEOM_PI)
		return yaml_fail(reader, "origin: yaw %g is beyond +-2 pi radians", m->origin_m[2]);
	return 0;
}

/* The value of a scalar key (every key but origin), checked against its range. */
static int yaml_read_scalar(world_map_yaml_t *m, const yaml_reader_t *reader, int key,
                            const char *value)
{
	char quote[160];
	double number;
	switch (key) {
	case K_IMAGE:
		snprintf(m->image, sizeof m->image, "%s", value);
		m->image_line = reader->line;
		break;
	case K_RESOLUTION:
		if (yaml_number(value, &number))
			return yaml_fail(reader, "resolution: '%s' is not a number",
			                 safe(value, strlen(value), quote, sizeof quote));
		if (!(number >= WORLD_MAP_MIN_RES_M) || number > WORLD_MAP_MAX_RES_M)
			return yaml_fail(reader, "resolution: %g m per pixel is outside %g..%g", number,
			                 WORLD_MAP_MIN_RES_M, WORLD_MAP_MAX_RES_M);
		m->resolution_m = number;
		break;
	case K_NEGATE:
		if (strcmp(value, "0") == 0 || strcmp(value, "false") == 0)
			m->negate = 0;
		else if (strcmp(value, "1") == 0 || strcmp(value, "true") == 0)
			m->negate = 1;
		else
			return yaml_fail(reader, "negate: '%s' is not 0 or 1",
			                 safe(value, strlen(value), quote, sizeof quote));
		break;
	case K_OCC:
	case K_FREE:
		if (yaml_number(value, &number))
			return yaml_fail(reader, "%s: '%s' is not a number", keys[key],
			                 safe(value, strlen(value), quote, sizeof quote));
		if (number < 0.0 || number > 1.0)
			return yaml_fail(reader, "%s: %g is outside 0..1", keys[key], number);
		*(key == K_OCC ? &m->occupied_thresh : &m->free_thresh) = number;
		break;
	case K_MODE:
		if (strcmp(value, "trinary") == 0)
			m->mode = WORLD_MAP_TRINARY;
		else if (strcmp(value, "scale") == 0)
			m->mode = WORLD_MAP_SCALE;
		else if (strcmp(value, "raw") == 0)
			return yaml_fail(reader, "mode: raw is not supported (use trinary or scale)");
		else
			return yaml_fail(reader, "mode: '%s' is not trinary or scale",
			                 safe(value, strlen(value), quote, sizeof quote));
		break;
	}
	return 0;
}

/* One "key: value" line (comment and blanks removed): each key once, with a value. */
static int yaml_read_pair(world_map_yaml_t *m, const yaml_reader_t *reader, int line_of[K_COUNT],
                          const char *text, size_t len)
{
	char quote[160], scalar[WORLD_MAX_LINE + 1];
	const char *colon = memchr(text, ':', len);
	if (!colon || colon == text)
		return yaml_fail(reader, "expected 'key: value', got '%s'",
		                 safe(text, len, quote, sizeof quote));
	size_t key_len = (size_t)(colon - text), value_len = len - key_len - 1;
	const char *value = trim(colon + 1, &value_len);
	int key = yaml_key(text, key_len);
	if (key == K_COUNT)
		return yaml_fail(reader,
		                 "unknown key '%s' (expected image, resolution, origin, negate, "
		                 "occupied_thresh, free_thresh or mode)",
		                 safe(text, key_len, quote, sizeof quote));
	if (line_of[key])
		return yaml_fail(reader, "duplicate key '%s' (first given at line %d)", keys[key],
		                 line_of[key]);
	line_of[key] = reader->line;
	if (value_len == 0)
		return yaml_fail(reader, "%s: no value", keys[key]);
	if (key == K_ORIGIN)
		return yaml_read_origin(m, reader, value, value_len);
	if (yaml_scalar(value, value_len, scalar, sizeof scalar) < 0)
		return yaml_fail(reader, "%s: bad value '%s'", keys[key],
		                 safe(value, value_len, quote, sizeof quote));
	return yaml_read_scalar(m, reader, key, scalar);
}

int world_map_parse_yaml(world_map_yaml_t *m, const char *name, const char *text, size_t len,
                         char *err, size_t errlen)
{
	memset(m, 0, sizeof *m);
	yaml_reader_t reader = { name, err, errlen, 0 };
	int line_of[K_COUNT] = { 0 };
	size_t pos = 0;
	while (pos < len) {
		const char *line_text = text + pos, *newline = memchr(line_text, '\n', len - pos);
		size_t line_len = newline ? (size_t)(newline - line_text) : len - pos;
		pos += line_len + 1;
		reader.line++;
		if (line_len > 0 && line_text[line_len - 1] == '\r')
			line_len--;
		if (yaml_check_line(&reader, line_text, line_len))
			return -1;
		line_len = yaml_uncommented_length(line_text, line_len);
		line_text = trim(line_text, &line_len);
		if (line_len == 0 || (line_len == 3 && (memcmp(line_text, "---", 3) == 0 ||
		                                        memcmp(line_text, "...", 3) == 0)))
			continue;
		if (yaml_read_pair(m, &reader, line_of, line_text, line_len))
			return -1;
	}
	for (int key = 0; key < K_COUNT; key++)
		if (!line_of[key] && key != K_MODE)
			return map_fail(err, errlen, name, reader.line > 0 ? reader.line : 1,
			                "missing key '%s'", keys[key]);
	if (m->free_thresh > m->occupied_thresh)
		return map_fail(err, errlen, name, line_of[K_FREE],
		                "free_thresh %g is above occupied_thresh %g", m->free_thresh,
		                m->occupied_thresh);
	return 0;
}

/* ---------------------------------------------------------------- images */

void world_map_image_free(world_map_image_t *img)
{
	free(img->v);
	memset(img, 0, sizeof *img);
}

typedef struct {
	const char *name;
	const unsigned char *d;
	size_t len, pos;
	int line; /* 1-based, for P2 messages */
	char *err;
	size_t errlen;
} pnm_t;

/* Skips blanks and '#' comments; counts lines. */
static void pnm_skip(pnm_t *p)
{
	while (p->pos < p->len) {
		unsigned char c = p->d[p->pos];
		if (c == '#') {
			while (p->pos < p->len && p->d[p->pos] != '\n')
				p->pos++;
		} else if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f') {
			if (c == '\n')
				p->line++;
			p->pos++;
		} else {
			break;
		}
	}
}

/* The next decimal number (at most limit); -1 at the end, -2 for anything else. */
static long pnm_number(pnm_t *p, long limit)
{
	pnm_skip(p);
	if (p->pos >= p->len)
		return -1;
	if (!isdigit(p->d[p->pos]))
		return -2;
	long v = 0;
	while (p->pos < p->len && isdigit(p->d[p->pos])) {
		v = v * 10 + (p->d[p->pos++] - '0');
		if (v > limit)
			return -2 - v; /* too large; still < -2 */
	}
	if (p->pos < p->len && !isspace(p->d[p->pos]) && p->d[p->pos] != '#')
		return -2;
	return v;
}

static int decode_pgm(world_map_image_t *img, pnm_t *p)
{
	int binary = p->d[1] == '5';
	p->pos = 2;
	long dims[3];
	static const char *const what[3] = { "width", "height", "maxval" };
	const long lim[3] = { WORLD_MAP_MAX_SIDE, WORLD_MAP_MAX_SIDE, 65535 };
	for (int i = 0; i < 3; i++) {
		dims[i] = pnm_number(p, lim[i]);
		if (dims[i] == -1)
			return map_fail(p->err, p->errlen, p->name, 0, "header ends before the %s", what[i]);
		if (dims[i] < -2)
			return map_fail(p->err, p->errlen, p->name, 0, "%s larger than %ld", what[i], lim[i]);
		if (dims[i] <= 0)
			return map_fail(p->err, p->errlen, p->name, 0, "header: %s is not a number > 0",
			                what[i]);
	}
	if (dims[0] * dims[1] > WORLD_MAP_MAX_PIXELS)
		return map_fail(p->err, p->errlen, p->name, 0, "%ld x %ld pixels: more than %ld", dims[0],
		                dims[1], WORLD_MAP_MAX_PIXELS);
	img->width = (int)dims[0];
	img->height = (int)dims[1];
	img->maxval = (unsigned)dims[2];
	size_t n = (size_t)dims[0] * (size_t)dims[1];
	img->v = malloc(n * sizeof *img->v);
	if (!img->v)
		return map_fail(p->err, p->errlen, p->name, 0, "out of memory for %zu pixels", n);
	if (binary) {
		/* Exactly one blank after maxval, then the raster. */
		if (p->pos >= p->len || !isspace(p->d[p->pos]))
			return map_fail(p->err, p->errlen, p->name, 0, "header: no blank after maxval");
		p->pos++;
		size_t bps = img->maxval > 255 ? 2 : 1, have = (p->len - p->pos) / bps;
		if (have < n)
			return map_fail(p->err, p->errlen, p->name, 0,
			                "truncated: pixel (%zu, %zu) is missing (%zu of %zu)",
			                have % (size_t)img->width, have / (size_t)img->width, have, n);
		const unsigned char *r = p->d + p->pos;
		for (size_t i = 0; i < n; i++) {
			unsigned v = bps == 2 ? (unsigned)r[2 * i] << 8 | r[2 * i + 1] : r[i];
			if (v > img->maxval)
				return map_fail(p->err, p->errlen, p->name, 0,
				                "pixel (%zu, %zu): value %u is above maxval %u",
				                i % (size_t)img->width, i / (size_t)img->width, v, img->maxval);
			img->v[i] = (uint16_t)v;
		}
		return 0;
	}
	for (size_t i = 0; i < n; i++) {
		long v = pnm_number(p, 65535);
		size_t x = i % (size_t)img->width, y = i / (size_t)img->width;
		if (v == -1)
			return map_fail(p->err, p->errlen, p->name, p->line,
			                "truncated: pixel (%zu, %zu) is missing", x, y);
		if (v < 0 || (unsigned long)v > img->maxval)
			return map_fail(p->err, p->errlen, p->name, p->line,
			                "pixel (%zu, %zu): not a value 0..%u", x, y, img->maxval);
		img->v[i] = (uint16_t)v;
	}
	long extra = pnm_number(p, 65535);
	if (extra >= 0 || extra < -2)
		return map_fail(p->err, p->errlen, p->name, p->line, "more than %d x %d values", img->width,
		                img->height);
	if (extra == -2)
		return map_fail(p->err, p->errlen, p->name, p->line, "not a number after the last pixel");
	return 0;
}

static int decode_png(world_map_image_t *img, const char *name, const unsigned char *data,
                      size_t len, char *err, size_t errlen)
{
	png_image pi;
	memset(&pi, 0, sizeof pi);
	pi.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_memory(&pi, data, len))
		return map_fail(err, errlen, name, 0, "not a readable PNG: %s", pi.message);
	if (pi.width == 0 || pi.height == 0 || pi.width > WORLD_MAP_MAX_SIDE ||
	    pi.height > WORLD_MAP_MAX_SIDE || (long)pi.width * (long)pi.height > WORLD_MAP_MAX_PIXELS) {
		png_image_free(&pi);
		return map_fail(err, errlen, name, 0, "%u x %u pixels: outside 1..%d a side, %ld in all",
		                (unsigned)pi.width, (unsigned)pi.height, WORLD_MAP_MAX_SIDE,
		                WORLD_MAP_MAX_PIXELS);
	}
	/* 8-bit RGBA out; 16-bit samples are taken as they are, not as linear light. */
	pi.format = PNG_FORMAT_RGBA;
	pi.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;
	size_t n = (size_t)pi.width * pi.height;
	unsigned char *rgba = malloc(n * 4);
	img->v = malloc(n * sizeof *img->v);
	if (!rgba || !img->v) {
		free(rgba);
		png_image_free(&pi);
		return map_fail(err, errlen, name, 0, "out of memory for %zu pixels", n);
	}
	if (!png_image_finish_read(&pi, NULL, rgba, 0, NULL)) {
		free(rgba);
		return map_fail(err, errlen, name, 0, "PNG data: %s", pi.message);
	}
	img->width = (int)pi.width;
	img->height = (int)pi.height;
	img->maxval = 3 * 255;
	for (size_t i = 0; i < n; i++)
		img->v[i] = (uint16_t)(rgba[4 * i] + rgba[4 * i + 1] + rgba[4 * i + 2]);
	free(rgba);
	png_image_free(&pi);
	return 0;
}

int world_map_decode_image(world_map_image_t *img, const char *name, const unsigned char *data,
                           size_t len, char *err, size_t errlen)
{
	memset(img, 0, sizeof *img);
	int rc;
	if (len >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '5')) {
		pnm_t p = { name, data, len, 0, 1, err, errlen };
		rc = decode_pgm(img, &p);
	} else if (len >= 8 && memcmp(data, "\x89PNG\r\n\x1a\n", 8) == 0) {
		rc = decode_png(img, name, data, len, err, errlen);
	} else {
		char q[64];
		rc = map_fail(err, errlen, name, 0, "not a PGM (P2, P5) or PNG image (it starts with '%s')",
		              safe((const char *)data, len < 8 ? len : 8, q, sizeof q));
	}
	if (rc != 0)
		world_map_image_free(img);
	return rc;
}

/* ---------------------------------------------------------------- obstacles */

int world_map_solid(const world_map_yaml_t *m, const world_map_image_t *img, int x, int y)
{
	double v = img->v[(size_t)y * (size_t)img->width + (size_t)x] / (double)img->maxval;
	double occ = m->negate ? v : 1.0 - v;
	return !(occ < m->free_thresh);
}

/* A rectangle of pixels: columns x0..x1, rows y0..y1 (from the top), inclusive. */
typedef struct {
	int x0, y0, x1, y1;
} rect_t;

/* Covers the solid pixels exactly with disjoint rectangles: from each solid pixel not yet
 * covered (in reading order), as far right as solid uncovered pixels go, then as far down as
 * whole rows of that width do. */
static long merge_rects(const world_map_yaml_t *m, const world_map_image_t *img, rect_t **out)
{
	int wd = img->width, ht = img->height;
	size_t n = (size_t)wd * (size_t)ht;
	unsigned char *todo = malloc(n);
	if (!todo)
		return -1;
	for (int y = 0; y < ht; y++)
		for (int x = 0; x < wd; x++)
			todo[(size_t)y * wd + x] = (unsigned char)world_map_solid(m, img, x, y);
	rect_t *r = NULL;
	long count = 0, cap = 0;
	for (int y = 0; y < ht; y++)
		for (int x = 0; x < wd; x++) {
			if (!todo[(size_t)y * wd + x])
				continue;
			int x1 = x;
			while (x1 + 1 < wd && todo[(size_t)y * wd + x1 + 1])
				x1++;
			int y1 = y;
			for (;;) {
				if (y1 + 1 >= ht)
					break;
				const unsigned char *row = todo + (size_t)(y1 + 1) * wd;
				int full = 1;
				for (int k = x; k <= x1 && full; k++)
					full = row[k];
				if (!full)
					break;
				y1++;
			}
			for (int yy = y; yy <= y1; yy++)
				memset(todo + (size_t)yy * wd + x, 0, (size_t)(x1 - x + 1));
			if (count == cap) {
				long c = cap ? 2 * cap : 1024;
				rect_t *g = realloc(r, (size_t)c * sizeof *g);
				if (!g) {
					free(r);
					free(todo);
					return -1;
				}
				r = g;
				cap = c;
			}
			r[count++] = (rect_t){ x, y, x1, y1 };
		}
	free(todo);
	*out = r;
	return count;
}

long world_map_add(world_t *w, const world_map_yaml_t *m, const world_map_image_t *img,
                   unsigned surface, int line, const char *name, char *err, size_t errlen)
{
	double res = 100.0 * m->resolution_m, ox = 100.0 * m->origin_m[0], oy = 100.0 * m->origin_m[1];
	double yaw = m->origin_m[2], c = cos(yaw), s = sin(yaw);
	int ht = img->height;
	/* The map's corners within the world's limits (then every rectangle is). */
	double wx = img->width * res, hy = ht * res;
	for (int k = 0; k < 4; k++) {
		double lx = (k & 1) ? wx : 0.0, ly = (k & 2) ? hy : 0.0;
		double x = ox + c * lx - s * ly, y = oy + s * lx + c * ly;
		if (!(fabs(x) <= WORLD_COORD_LIMIT_CM && fabs(y) <= WORLD_COORD_LIMIT_CM))
			return map_fail(
					err, errlen, name, 0,
					"the map's corner (%.1f, %.1f) cm is beyond the world's limit of +-%g cm", x, y,
					WORLD_COORD_LIMIT_CM);
	}
	rect_t *r = NULL;
	long n = merge_rects(m, img, &r);
	if (n < 0)
		return map_fail(err, errlen, name, 0, "out of memory");
	if (n > (long)WORLD_MAX_OBSTACLES - w->n_obstacles) {
		free(r);
		return map_fail(err, errlen, name, 0,
		                "%ld rectangles: the world would hold more than %d obstacles", n,
		                WORLD_MAX_OBSTACLES);
	}
	int first = w->n_obstacles;
	for (long i = 0; i < n; i++) {
		/* Local map coordinates (cm from the origin, y up) of the rectangle. */
		double lx0 = r[i].x0 * res, lx1 = (r[i].x1 + 1) * res;
		double ly0 = (ht - 1 - r[i].y1) * res, ly1 = (ht - r[i].y0) * res;
		int idx;
		if (yaw == 0.0) {
			idx = world_add_box(w, ox + lx0, oy + ly0, ox + lx1, oy + ly1);
		} else {
			/* A rotated rectangle is a wall along its longer middle line, as thick as the
			 * rectangle is across it. */
			double mx = 0.5 * (lx0 + lx1), my = 0.5 * (ly0 + ly1), a[2], b[2], thick;
			if (lx1 - lx0 >= ly1 - ly0) {
				a[0] = lx0, a[1] = my, b[0] = lx1, b[1] = my, thick = ly1 - ly0;
			} else {
				a[0] = mx, a[1] = ly0, b[0] = mx, b[1] = ly1, thick = lx1 - lx0;
			}
			idx = world_add_wall(w, ox + c * a[0] - s * a[1], oy + s * a[0] + c * a[1],
			                     ox + c * b[0] - s * b[1], oy + s * b[0] + c * b[1], thick);
		}
		if (idx < 0) {
			w->n_obstacles = first;
			free(r);
			return map_fail(err, errlen, name, 0,
			                "pixels (%d, %d)..(%d, %d): cannot add the obstacle (no memory?)",
			                r[i].x0, r[i].y0, r[i].x1, r[i].y1);
		}
		w->obs[idx].line = line;
		w->obs[idx].surface = surface;
		w->obs[idx].from_map = 1;
	}
	free(r);
	return n;
}

int world_map_join_path(char *out, size_t size, const char *base, const char *rel)
{
	const char *slash = strrchr(base, '/');
	int n;
	if (rel[0] == '/' || !slash)
		n = snprintf(out, size, "%s", rel);
	else
		n = snprintf(out, size, "%.*s/%s", (int)(slash - base), base, rel);
	return n >= 0 && (size_t)n < size ? 0 : -1;
}

long world_map_load(world_t *w, const char *yaml_path, unsigned surface, int line, char *err,
                    size_t errlen)
{
	char *text = NULL, *data = NULL;
	size_t len, dlen;
	world_map_yaml_t m;
	world_map_image_t img;
	memset(&img, 0, sizeof img);
	char image_path[PATH_MAX];
	long rc = -1;
	if (world_read_file(yaml_path, WORLD_MAP_MAX_YAML_BYTES, &text, &len, err, errlen) != 0)
		return -1;
	if (world_map_parse_yaml(&m, yaml_path, text, len, err, errlen) != 0)
		goto done;
	if (world_map_join_path(image_path, sizeof image_path, yaml_path, m.image) != 0) {
		map_fail(err, errlen, yaml_path, m.image_line, "image: path too long");
		goto done;
	}
	if (world_read_file(image_path, WORLD_MAP_MAX_IMAGE_BYTES, &data, &dlen, err, errlen) != 0)
		goto done;
	const unsigned char *bytes = (const unsigned char *)data;
	if (world_map_decode_image(&img, image_path, bytes, dlen, err, errlen) != 0)
		goto done;
	rc = world_map_add(w, &m, &img, surface, line, image_path, err, errlen);
done:
	free(text);
	free(data);
	world_map_image_free(&img);
	return rc;
}
