/*
 * world.c: the world model, its file parser and writer (world.h).
 *
 * The parser reads a whole file held in memory, line by line, into a caller's world_t: no
 * recursion, bounded work per byte, memory only for the obstacles themselves. Every refusal
 * names the file, the line and what is wrong, and leaves the reader nothing to guess (the
 * offending token is quoted, with non-printable bytes escaped).
 *
 * The obstacle array grows by doubling. The spatial index is rebuilt whenever the obstacles
 * added since the last build are as many as those in it (and at the end of a parse), so
 * that building a world of N obstacles one by one costs O(N log N) and the obstacles the
 * index does not hold yet, which every query checks one by one, stay few.
 */
#include "world/world.h"

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "world/world_index.h"
#include "world/world_map.h"
#include "world/world_mover.h"
#include "world/world_query.h"

/* The parser's many refusals, short. */
#define failf          world_errorf

/* The index is not rebuilt for fewer new obstacles than this: a few are cheap to check. */
#define INDEX_TAIL_MIN 32

#define MAX_FIELDS     5 /* numbers a line may carry (a mover's line: more, below) */
#define MAX_WORDS      2 /* surface words a line may carry */
/* Tokens kept of a line: the longest, a mover's (keyword, R, SPEED, its points, surface
 * words), and one more to say that there are too many. */
#define MAX_TOKENS     (3 + 2 * WORLD_MOVER_MAX_POINTS + MAX_WORDS + 1)

/* How a field's value is constrained. */
enum field_type { F_COORD, F_SIZE, F_HEADING, F_SPEED };

typedef struct {
	const char *keyword;
	int min_fields, max_fields;
	const char *usage;
	const char *field[MAX_FIELDS];
	enum field_type type[MAX_FIELDS];
} item_syntax_t;

enum { ITEM_START, ITEM_GOAL, ITEM_CIRCLE, ITEM_BOX, ITEM_WALL, ITEM_COUNT };

/* Hand layout: one item a row, its usage beside its fields (clang-format: a value a line). */
/* clang-format off */
static const item_syntax_t items[ITEM_COUNT] = {
	[ITEM_START] = { "start", 3, 3, "start X Y HEADING", { "X", "Y", "HEADING" },
	                 { F_COORD, F_COORD, F_HEADING } },
	[ITEM_GOAL] = { "goal", 2, 3, "goal X Y [TOLERANCE]", { "X", "Y", "TOLERANCE" },
	                { F_COORD, F_COORD, F_SIZE } },
	[ITEM_CIRCLE] = { "circle", 3, 3, "circle X Y R", { "X", "Y", "R" },
	                  { F_COORD, F_COORD, F_SIZE } },
	[ITEM_BOX] = { "box", 4, 4, "box X0 Y0 X1 Y1", { "X0", "Y0", "X1", "Y1" },
	               { F_COORD, F_COORD, F_COORD, F_COORD } },
	[ITEM_WALL] = { "wall", 4, 5, "wall X0 Y0 X1 Y1 [THICK]", { "X0", "Y0", "X1", "Y1", "THICK" },
	                { F_COORD, F_COORD, F_COORD, F_COORD, F_SIZE } },
};
/* clang-format on */

/* ---------------------------------------------------------------- model */

void world_init(world_t *w, const char *name)
{
	memset(w, 0, sizeof *w);
	w->body_r = WORLD_BODY_RADIUS_CM;
	snprintf(w->name, sizeof w->name, "%s", name ? name : "world");
}

void world_free(world_t *w)
{
	world_index_free(w->index);
	free(w->obs);
	free(w->movers);
	w->index = NULL;
	w->n_indexed = 0;
	w->obs = NULL;
	w->n_obstacles = 0;
	w->cap_obstacles = 0;
	w->movers = NULL;
	w->n_movers = 0;
	w->cap_movers = 0;
}

int world_reindex(world_t *w)
{
	world_index_free(w->index);
	w->index = world_index_build(w->obs, w->n_obstacles);
	w->n_indexed = w->index ? w->n_obstacles : 0;
	return w->index || w->n_obstacles == 0 ? 0 : -1;
}

int world_copy(world_t *dst, const world_t *src)
{
	if (dst == src)
		return 0;
	world_free(dst);
	*dst = *src;
	dst->obs = NULL;
	dst->cap_obstacles = 0;
	dst->index = NULL;
	dst->n_indexed = 0;
	dst->movers = NULL;
	dst->n_movers = dst->cap_movers = 0;
	if (src->n_movers > 0) {
		dst->movers = malloc((size_t)src->n_movers * sizeof *dst->movers);
		if (!dst->movers) {
			world_free(dst);
			return -1;
		}
		memcpy(dst->movers, src->movers, (size_t)src->n_movers * sizeof *dst->movers);
		dst->n_movers = dst->cap_movers = src->n_movers;
	}
	if (src->n_obstacles > 0) {
		dst->obs = malloc((size_t)src->n_obstacles * sizeof *dst->obs);
		if (!dst->obs) {
			world_free(dst);
			return -1;
		}
		memcpy(dst->obs, src->obs, (size_t)src->n_obstacles * sizeof *dst->obs);
		dst->cap_obstacles = src->n_obstacles;
	}
	world_reindex(dst);
	return 0;
}

void world_set_start(world_t *w, double x, double y, double heading_deg)
{
	w->x = x;
	w->y = y;
	w->heading_deg = heading_deg;
	w->has_start = 1;
}

void world_set_goal(world_t *w, double x, double y, double tol)
{
	w->goal_x = x;
	w->goal_y = y;
	w->goal_tol = tol;
	w->has_goal = 1;
}

/* Is v acceptable for a field of this type? */
static int value_ok(enum field_type t, double v)
{
	if (!isfinite(v))
		return 0;
	switch (t) {
	case F_COORD:
		return fabs(v) <= WORLD_COORD_LIMIT_CM;
	case F_SIZE:
		return v > 0.0 && v <= WORLD_SIZE_LIMIT_CM;
	case F_HEADING:
		return fabs(v) <= WORLD_HEADING_LIMIT_DEG;
	case F_SPEED:
		return v > 0.0 && v <= WORLD_MOVER_SPEED_LIMIT_CM_S;
	}
	return 0;
}

static void set_bounds_from_polygon(world_obstacle_t *o)
{
	o->bb[0] = o->bb[2] = o->v[0].x;
	o->bb[1] = o->bb[3] = o->v[0].y;
	for (int i = 1; i < o->n; i++) {
		o->bb[0] = fmin(o->bb[0], o->v[i].x);
		o->bb[1] = fmin(o->bb[1], o->v[i].y);
		o->bb[2] = fmax(o->bb[2], o->v[i].x);
		o->bb[3] = fmax(o->bb[3], o->v[i].y);
	}
}

static world_obstacle_t *new_obstacle(world_t *w, world_kind_t kind)
{
	if (w->n_obstacles >= WORLD_MAX_OBSTACLES || w->n_obstacles < 0)
		return NULL;
	if (w->n_obstacles < w->n_indexed) {
		/* Obstacles were taken off the end: the index describes some that are gone. */
		world_index_free(w->index);
		w->index = NULL;
		w->n_indexed = 0;
	}
	/* Rebuilt before the new obstacle goes in, so that taking that one back out again
	 * (n_obstacles--) never leaves the index stale. */
	int tail = w->n_obstacles - w->n_indexed;
	if (tail >= INDEX_TAIL_MIN && tail >= w->n_indexed)
		world_reindex(w);
	if (w->n_obstacles == w->cap_obstacles) {
		int cap = w->cap_obstacles ? 2 * w->cap_obstacles : 16;
		if (cap > WORLD_MAX_OBSTACLES)
			cap = WORLD_MAX_OBSTACLES;
		world_obstacle_t *grown = realloc(w->obs, (size_t)cap * sizeof *grown);
		if (!grown)
			return NULL;
		w->obs = grown;
		w->cap_obstacles = cap;
	}
	world_obstacle_t *o = &w->obs[w->n_obstacles];
	memset(o, 0, sizeof *o);
	o->kind = kind;
	return o;
}

int world_add_circle(world_t *w, double cx, double cy, double r)
{
	if (!value_ok(F_COORD, cx) || !value_ok(F_COORD, cy) || !value_ok(F_SIZE, r))
		return -1;
	world_obstacle_t *o = new_obstacle(w, WORLD_CIRCLE);
	if (!o)
		return -1;
	o->cx = cx;
	o->cy = cy;
	o->r = r;
	o->bb[0] = cx - r;
	o->bb[1] = cy - r;
	o->bb[2] = cx + r;
	o->bb[3] = cy + r;
	return w->n_obstacles++;
}

int world_add_box(world_t *w, double x0, double y0, double x1, double y1)
{
	if (!value_ok(F_COORD, x0) || !value_ok(F_COORD, y0) || !value_ok(F_COORD, x1) ||
	    !value_ok(F_COORD, y1) || x0 == x1 || y0 == y1)
		return -1;
	world_obstacle_t *o = new_obstacle(w, WORLD_BOX);
	if (!o)
		return -1;
	o->x0 = fmin(x0, x1);
	o->x1 = fmax(x0, x1);
	o->y0 = fmin(y0, y1);
	o->y1 = fmax(y0, y1);
	o->n = 4;
	o->v[0] = geom_v(o->x0, o->y0);
	o->v[1] = geom_v(o->x1, o->y0);
	o->v[2] = geom_v(o->x1, o->y1);
	o->v[3] = geom_v(o->x0, o->y1);
	set_bounds_from_polygon(o);
	return w->n_obstacles++;
}

int world_add_wall(world_t *w, double x0, double y0, double x1, double y1, double thick)
{
	if (!value_ok(F_COORD, x0) || !value_ok(F_COORD, y0) || !value_ok(F_COORD, x1) ||
	    !value_ok(F_COORD, y1) || !value_ok(F_SIZE, thick) || (x0 == x1 && y0 == y1))
		return -1;
	world_obstacle_t *o = new_obstacle(w, WORLD_WALL);
	if (!o)
		return -1;
	o->x0 = x0;
	o->y0 = y0;
	o->x1 = x1;
	o->y1 = y1;
	o->thick = thick;
	/* The rectangle: the segment pushed thick/2 to each side, corners CCW. */
	geom_vec_t a = geom_v(x0, y0), b = geom_v(x1, y1), e = geom_sub(b, a);
	geom_vec_t left = geom_scale(geom_v(-e.y, e.x), 0.5 * thick / geom_len(e));
	o->n = 4;
	o->v[0] = geom_sub(a, left);
	o->v[1] = geom_sub(b, left);
	o->v[2] = geom_add(b, left);
	o->v[3] = geom_add(a, left);
	set_bounds_from_polygon(o);
	return w->n_obstacles++;
}

const char *world_kind_name(world_kind_t kind)
{
	switch (kind) {
	case WORLD_CIRCLE:
		return "circle";
	case WORLD_BOX:
		return "box";
	case WORLD_WALL:
		return "wall";
	}
	return "?";
}

void world_bounds(const world_t *w, double bb[4])
{
	bb[0] = bb[1] = INFINITY;
	bb[2] = bb[3] = -INFINITY;
	if (w->has_start) {
		bb[0] = fmin(bb[0], w->x - w->body_r);
		bb[1] = fmin(bb[1], w->y - w->body_r);
		bb[2] = fmax(bb[2], w->x + w->body_r);
		bb[3] = fmax(bb[3], w->y + w->body_r);
	}
	if (w->has_goal) {
		bb[0] = fmin(bb[0], w->goal_x - w->goal_tol);
		bb[1] = fmin(bb[1], w->goal_y - w->goal_tol);
		bb[2] = fmax(bb[2], w->goal_x + w->goal_tol);
		bb[3] = fmax(bb[3], w->goal_y + w->goal_tol);
	}
	for (int i = 0; i < w->n_obstacles; i++) {
		bb[0] = fmin(bb[0], w->obs[i].bb[0]);
		bb[1] = fmin(bb[1], w->obs[i].bb[1]);
		bb[2] = fmax(bb[2], w->obs[i].bb[2]);
		bb[3] = fmax(bb[3], w->obs[i].bb[3]);
	}
	if (!(bb[0] <= bb[2])) {
		bb[0] = bb[1] = bb[2] = bb[3] = 0.0;
	}
}

/* ---------------------------------------------------------------- messages */

int world_errorf(char *err, size_t errlen, const char *name, int line, const char *fmt, ...)
{
	if (!err || errlen == 0)
		return -1;
	int n = line > 0 ? snprintf(err, errlen, "%s:%d: ", name, line)
	                 : snprintf(err, errlen, "%s: ", name);
	if (n >= 0 && (size_t)n < errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
		va_end(ap);
	}
	return -1;
}

const char *world_quote(const char *s, size_t len, char *buf, size_t size)
{
	size_t o = 0;
	for (size_t i = 0; i < len && s[i] && o + 8 < size; i++) {
		unsigned char c = (unsigned char)s[i];
		if (i == 24) {
			memcpy(buf + o, "...", 3);
			o += 3;
			break;
		}
		if (c >= 0x20 && c < 0x7f && c != '\\')
			buf[o++] = (char)c;
		else
			o += (size_t)snprintf(buf + o, size - o, "\\x%02X", c);
	}
	buf[o] = '\0';
	return buf;
}

/* A whole token made safe to quote (world_quote()). */
static const char *quoted(const char *tok, char *buf, size_t size)
{
	return world_quote(tok, strlen(tok), buf, size);
}

/* How to name an obstacle in a message: "the circle of line 7" or "obstacle 3 (circle)". */
static void obstacle_ref(const world_t *w, int i, char *buf, size_t size)
{
	const world_obstacle_t *o = &w->obs[i];
	if (o->from_map)
		snprintf(buf, size, "the map of line %d (its cells at x %g..%g, y %g..%g cm)", o->line,
		         o->bb[0], o->bb[2], o->bb[1], o->bb[3]);
	else if (o->line > 0)
		snprintf(buf, size, "the %s of line %d", world_kind_name(o->kind), o->line);
	else
		snprintf(buf, size, "obstacle %d (%s)", i, world_kind_name(o->kind));
}

/* Is the body at (x, y) clear? Else a message about what it overlaps. */
static int check_pose(const world_t *w, const char *what, double x, double y, int line, char *err,
                      size_t errlen)
{
	int who;
	double clear = world_clearance(w, x, y, w->body_r, &who);
	if (clear >= 0.0)
		return 0;
	char ref[160];
	obstacle_ref(w, who, ref, sizeof ref);
	if (world_obstacle_sdist(&w->obs[who], x, y) < 0.0)
		return failf(err, errlen, w->name, line, "%s (%g, %g) is inside %s", what, x, y, ref);
	return failf(err, errlen, w->name, line,
	             "%s (%g, %g): the robot's body (radius %g cm) would overlap %s by %.2f cm", what,
	             x, y, w->body_r, ref, -clear);
}

int world_check(const world_t *w, char *err, size_t errlen)
{
	if (!w->has_start)
		return failf(err, errlen, w->name, 0, "no start (start X Y HEADING is required once)");
	if (!w->has_goal)
		return failf(err, errlen, w->name, 0, "no goal (goal X Y [TOLERANCE] is required once)");
	if (check_pose(w, "start", w->x, w->y, w->start_line, err, errlen) < 0)
		return -1;
	/* The robot stands at the start at t = 0; when it reaches the goal is not known. */
	int k;
	double clear = world_movers_clearance(w, 0.0, w->x, w->y, w->body_r, &k);
	if (clear < 0.0) {
		char ref[64];
		if (w->movers[k].line > 0)
			snprintf(ref, sizeof ref, "the mover of line %d", w->movers[k].line);
		else
			snprintf(ref, sizeof ref, "mover %d", k);
		return failf(
				err, errlen, w->name, w->start_line,
				"start (%g, %g): the robot's body (radius %g cm) would overlap %s at t = 0 by %.2f cm",
				w->x, w->y, w->body_r, ref, -clear);
	}
	return check_pose(w, "goal", w->goal_x, w->goal_y, w->goal_line, err, errlen);
}

/* ---------------------------------------------------------------- parser */

/* Strict decimal syntax: [+-] digits [. digits] [e [+-] digits], or [+-] . digits [...].
 * strtod alone would also take "inf", "nan", hex floats and leading blanks. */
static int is_decimal(const char *s)
{
	int digits = 0;
	if (*s == '+' || *s == '-')
		s++;
	while (isdigit((unsigned char)*s)) {
		s++;
		digits++;
	}
	if (*s == '.') {
		s++;
		while (isdigit((unsigned char)*s)) {
			s++;
			digits++;
		}
	}
	if (!digits)
		return 0;
	if (*s == 'e' || *s == 'E') {
		s++;
		if (*s == '+' || *s == '-')
			s++;
		if (!isdigit((unsigned char)*s))
			return 0;
		while (isdigit((unsigned char)*s))
			s++;
	}
	return *s == '\0';
}

static int looks_non_finite(const char *s)
{
	if (*s == '+' || *s == '-')
		s++;
	return strncasecmp(s, "nan", 3) == 0 || strncasecmp(s, "inf", 3) == 0;
}

int world_parse_number(const char *s, double *v)
{
	if (looks_non_finite(s))
		return WORLD_NUM_NOT_FINITE;
	if (!is_decimal(s))
		return WORLD_NUM_SYNTAX;
	double x = strtod(s, NULL);
	if (!isfinite(x))
		return WORLD_NUM_RANGE;
	*v = x;
	return WORLD_NUM_OK;
}

typedef struct {
	world_t *w;
	const char *name; /* for messages (at most 255 characters of it) */
	const char *path; /* the file as given: maps are found relative to it */
	int line;
	char *err;
	size_t errlen;
} parse_ctx_t;

/* Parses field i of item it from tok into *v, with the field's range checks. */
static int parse_field(parse_ctx_t *c, const item_syntax_t *it, int i, const char *tok, double *v)
{
	char q[128];
	const char *f = it->field[i];
	switch (world_parse_number(tok, v)) {
	case WORLD_NUM_OK:
		break;
	case WORLD_NUM_NOT_FINITE:
		return failf(c->err, c->errlen, c->name, c->line, "%s: %s '%s' is not a finite number",
		             it->keyword, f, quoted(tok, q, sizeof q));
	case WORLD_NUM_RANGE:
		return failf(c->err, c->errlen, c->name, c->line, "%s: %s '%s' is out of range",
		             it->keyword, f, quoted(tok, q, sizeof q));
	default:
		return failf(c->err, c->errlen, c->name, c->line, "%s: %s '%s' is not a number (usage: %s)",
		             it->keyword, f, quoted(tok, q, sizeof q), it->usage);
	}
	switch (it->type[i]) {
	case F_COORD:
		if (!value_ok(F_COORD, *v))
			return failf(c->err, c->errlen, c->name, c->line,
			             "%s: %s %g is beyond the world's limit of +-%g cm", it->keyword, f, *v,
			             WORLD_COORD_LIMIT_CM);
		break;
	case F_SIZE:
		if (*v < 0.0)
			return failf(c->err, c->errlen, c->name, c->line, "%s: %s %g is negative", it->keyword,
			             f, *v);
		if (*v == 0.0)
			return failf(c->err, c->errlen, c->name, c->line, "%s: %s must be > 0", it->keyword, f);
		if (!value_ok(F_SIZE, *v))
			return failf(c->err, c->errlen, c->name, c->line,
			             "%s: %s %g is absurdly large (limit %g cm)", it->keyword, f, *v,
			             WORLD_SIZE_LIMIT_CM);
		break;
	case F_HEADING:
		if (!value_ok(F_HEADING, *v))
			return failf(c->err, c->errlen, c->name, c->line, "%s: %s %g is beyond +-%g degrees",
			             it->keyword, f, *v, WORLD_HEADING_LIMIT_DEG);
		break;
	case F_SPEED:
		if (!(*v > 0.0))
			return failf(c->err, c->errlen, c->name, c->line, "%s: %s must be > 0 (cm/s)",
			             it->keyword, f);
		if (!value_ok(F_SPEED, *v))
			return failf(c->err, c->errlen, c->name, c->line, "%s: %s %g is above %g cm/s",
			             it->keyword, f, *v, WORLD_MOVER_SPEED_LIMIT_CM_S);
		break;
	}
	return 0;
}

int world_parse_surface(char *const *tok, int n, unsigned *surface, char *err, size_t errlen)
{
	static const struct {
		const char *word;
		unsigned set, group;
	} words[] = {
		{ "smooth", 0, WORLD_SURF_ROUGH },
		{ "rough", WORLD_SURF_ROUGH, WORLD_SURF_ROUGH },
		{ "dark", WORLD_SURF_DARK, WORLD_SURF_DARK | WORLD_SURF_GLASS },
		{ "glass", WORLD_SURF_GLASS, WORLD_SURF_DARK | WORLD_SURF_GLASS },
	};
	const char *seen[2] = { NULL, NULL }; /* the sound word and the light word */
	unsigned s = 0;
	char q[128];
	for (int i = 0; i < n; i++) {
		size_t k;
		for (k = 0; k < sizeof words / sizeof words[0]; k++)
			if (strcmp(tok[i], words[k].word) == 0)
				break;
		if (k == sizeof words / sizeof words[0]) {
			if (err && errlen)
				snprintf(err, errlen,
				         "unknown surface word '%s' (expected smooth, rough, dark or glass)",
				         quoted(tok[i], q, sizeof q));
			return -1;
		}
		int light = (words[k].group & WORLD_SURF_ROUGH) == 0;
		if (seen[light]) {
			if (err && errlen)
				snprintf(err, errlen, "'%s' after '%s': one %s word at most", words[k].word,
				         seen[light], light ? "light (dark, glass)" : "sound (smooth, rough)");
			return -1;
		}
		seen[light] = words[k].word;
		s = (s & ~words[k].group) | words[k].set;
	}
	*surface = s;
	return 0;
}

/* map FILE.yaml [SURFACE...] */
static int parse_map(parse_ctx_t *c, char **tok, int n)
{
	char q[128], sub[WORLD_ERR_MAX], path[4096];
	const char *usage = "usage: map FILE.yaml [SURFACE...]";
	if (n < 2)
		return failf(c->err, c->errlen, c->name, c->line, "map: missing field FILE.yaml (%s)",
		             usage);
	if (n - 2 > MAX_WORDS)
		return failf(c->err, c->errlen, c->name, c->line, "map: extra field '%s' (%s)",
		             quoted(tok[2 + MAX_WORDS], q, sizeof q), usage);
	unsigned surface;
	if (world_parse_surface(tok + 2, n - 2, &surface, sub, sizeof sub) < 0)
		return failf(c->err, c->errlen, c->name, c->line, "map: %s", sub);
	if (world_map_join_path(path, sizeof path, c->path, tok[1]) < 0)
		return failf(c->err, c->errlen, c->name, c->line, "map: path too long");
	if (world_map_load(c->w, path, surface, c->line, sub, sizeof sub) < 0)
		return failf(c->err, c->errlen, c->name, c->line, "map: %s", sub);
	return 0;
}

#define MOVER_USAGE "mover R SPEED X0 Y0 X1 Y1 [X2 Y2 ...] [SURFACE...]"

/* One field of a mover's line, named name, checked as type t. */
static int mover_field(parse_ctx_t *c, const char *name, enum field_type t, const char *tok,
                       double *v)
{
	const item_syntax_t it = { "mover", 0, 0, MOVER_USAGE, { name }, { t } };
	return parse_field(c, &it, 0, tok, v);
}

/* mover R SPEED X0 Y0 X1 Y1 [X2 Y2 ...] [SURFACE...] (n counted up to MAX_TOKENS) */
static int parse_mover(parse_ctx_t *c, char **tok, int n)
{
	static const char *const first[] = { "R", "SPEED", "X0", "Y0", "X1", "Y1" };
	char q[128], why[256], name[8];
	world_t *w = c->w;
	/* Surface words close the line, as on an obstacle's: the first word-like token after
	 * the required fields. */
	int fields = n - 1;
	unsigned surface = 0;
	for (int i = 7; i < n; i++) {
		if (isalpha((unsigned char)tok[i][0]) && !looks_non_finite(tok[i])) {
			if (world_parse_surface(tok + i, n - i, &surface, why, sizeof why) < 0)
				return failf(c->err, c->errlen, c->name, c->line, "mover: %s", why);
			fields = i - 1;
			break;
		}
	}
	if (fields > 2 + 2 * WORLD_MOVER_MAX_POINTS)
		return failf(c->err, c->errlen, c->name, c->line, "mover: more than %d points (usage: %s)",
		             WORLD_MOVER_MAX_POINTS, MOVER_USAGE);
	double r, speed;
	geom_vec_t pts[WORLD_MOVER_MAX_POINTS];
	if ((fields > 0 && mover_field(c, "R", F_SIZE, tok[1], &r) < 0) ||
	    (fields > 1 && mover_field(c, "SPEED", F_SPEED, tok[2], &speed) < 0))
		return -1;
	for (int j = 2; j < fields; j++) {
		int k = (j - 2) / 2;
		snprintf(name, sizeof name, "%c%d", j % 2 ? 'Y' : 'X', k);
		if (mover_field(c, name, F_COORD, tok[1 + j], j % 2 ? &pts[k].y : &pts[k].x) < 0)
			return -1;
		if (j % 2 && k > 0 && pts[k].x == pts[k - 1].x && pts[k].y == pts[k - 1].y)
			return failf(
					c->err, c->errlen, c->name, c->line,
					"mover: X%d Y%d (%g, %g) repeats the point before it (each segment needs a length)",
					k, k, pts[k].x, pts[k].y);
	}
	if (fields < 6)
		return failf(c->err, c->errlen, c->name, c->line, "mover: missing field %s (usage: %s)",
		             first[fields], MOVER_USAGE);
	if (fields % 2 != 0)
		return failf(c->err, c->errlen, c->name, c->line, "mover: X%d '%s' has no Y%d (usage: %s)",
		             (fields - 3) / 2, quoted(tok[fields], q, sizeof q), (fields - 3) / 2,
		             MOVER_USAGE);
	int n_pts = (fields - 2) / 2;
	if (w->n_movers >= WORLD_MAX_MOVERS)
		return failf(c->err, c->errlen, c->name, c->line, "too many movers (at most %d)",
		             WORLD_MAX_MOVERS);
	int idx = world_add_mover(w, r, speed, pts, n_pts);
	if (idx < 0) /* only out of memory, after the checks above */
		return failf(c->err, c->errlen, c->name, c->line, "mover: out of memory");
	w->movers[idx].line = c->line;
	w->movers[idx].surface = surface;
	return 0;
}

/* One item line, already split into tokens (tok[0] the keyword, n counted in full). */
/* The index in items of a keyword, or ITEM_COUNT. */
static int find_item(const char *keyword)
{
	int k;
	for (k = 0; k < ITEM_COUNT; k++)
		if (strcmp(keyword, items[k].keyword) == 0)
			break;
	return k;
}

/* Surface words close an obstacle line: the first word-like token after the required fields
 * ("inf" and "nan" stay numbers, to be refused as such). Sets *fields to the number fields
 * before them and *surface to what they say. */
static int read_surface_words(parse_ctx_t *c, const item_syntax_t *syntax, char **tok, int n,
                              int *fields, unsigned *surface)
{
	for (int i = 1 + syntax->min_fields; i < n; i++) {
		if (isalpha((unsigned char)tok[i][0]) && !looks_non_finite(tok[i])) {
			char why[256];
			if (world_parse_surface(tok + i, n - i, surface, why, sizeof why) < 0)
				return failf(c->err, c->errlen, c->name, c->line, "%s: %s", syntax->keyword, why);
			*fields = i - 1;
			break;
		}
	}
	return 0;
}

/* The item's number fields: as many as its syntax wants, each within its range. */
static int read_fields(parse_ctx_t *c, const item_syntax_t *syntax, char **tok, int fields,
                       double value[MAX_FIELDS])
{
	char quote[128];
	if (fields < syntax->min_fields)
		return failf(c->err, c->errlen, c->name, c->line, "%s: missing field %s (usage: %s)",
		             syntax->keyword, syntax->field[fields], syntax->usage);
	if (fields > syntax->max_fields)
		return failf(c->err, c->errlen, c->name, c->line, "%s: extra field '%s' (usage: %s)",
		             syntax->keyword, quoted(tok[1 + syntax->max_fields], quote, sizeof quote),
		             syntax->usage);
	for (int i = 0; i < fields; i++)
		if (parse_field(c, syntax, i, tok[1 + i], &value[i]) < 0)
			return -1;
	return 0;
}

/* A circle, box or wall added to the world, once its shape is checked. */
static int add_obstacle(parse_ctx_t *c, int item, const double value[MAX_FIELDS], int fields,
                        unsigned surface)
{
	world_t *w = c->w;
	if (w->n_obstacles >= WORLD_MAX_OBSTACLES)
		return failf(c->err, c->errlen, c->name, c->line, "too many obstacles (at most %d)",
		             WORLD_MAX_OBSTACLES);
	if (item == ITEM_BOX && (value[0] == value[2] || value[1] == value[3]))
		return failf(c->err, c->errlen, c->name, c->line, "box: zero %s (X0 == X1 or Y0 == Y1)",
		             value[0] == value[2] ? "width" : "height");
	if (item == ITEM_WALL && value[0] == value[2] && value[1] == value[3])
		return failf(c->err, c->errlen, c->name, c->line, "wall: zero length (both ends at %g, %g)",
		             value[0], value[1]);
	int obstacle;
	if (item == ITEM_CIRCLE)
		obstacle = world_add_circle(w, value[0], value[1], value[2]);
	else if (item == ITEM_BOX)
		obstacle = world_add_box(w, value[0], value[1], value[2], value[3]);
	else
		obstacle = world_add_wall(w, value[0], value[1], value[2], value[3],
		                          fields > 4 ? value[4] : WORLD_WALL_THICK_DEFAULT_CM);
	if (obstacle < 0) /* only out of memory, after the checks above */
		return failf(c->err, c->errlen, c->name, c->line, "%s: out of memory", items[item].keyword);
	w->obs[obstacle].line = c->line;
	w->obs[obstacle].surface = surface;
	return 0;
}

static int parse_item(parse_ctx_t *c, char **tok, int n)
{
	char quote[128];
	world_t *w = c->w;
	if (strcmp(tok[0], "map") == 0)
		return parse_map(c, tok, n);
	if (strcmp(tok[0], "mover") == 0)
		return parse_mover(c, tok, n);
	int item = find_item(tok[0]);
	if (item == ITEM_COUNT)
		return failf(c->err, c->errlen, c->name, c->line,
		             "unknown keyword '%s' (expected start, goal, circle, box, wall, map or mover)",
		             quoted(tok[0], quote, sizeof quote));
	const item_syntax_t *syntax = &items[item];
	int fields = n - 1;
	unsigned surface = 0;
	if ((item == ITEM_CIRCLE || item == ITEM_BOX || item == ITEM_WALL) &&
	    read_surface_words(c, syntax, tok, n, &fields, &surface) < 0)
		return -1;
	double value[MAX_FIELDS];
	if (read_fields(c, syntax, tok, fields, value) < 0)
		return -1;

	switch (item) {
	case ITEM_START:
		if (w->has_start)
			return failf(c->err, c->errlen, c->name, c->line,
			             "duplicate start (first given at line %d)", w->start_line);
		world_set_start(w, value[0], value[1], value[2]);
		w->start_line = c->line;
		return 0;
	case ITEM_GOAL:
		if (w->has_goal)
			return failf(c->err, c->errlen, c->name, c->line,
			             "duplicate goal (first given at line %d)", w->goal_line);
		world_set_goal(w, value[0], value[1], fields > 2 ? value[2] : WORLD_GOAL_TOL_DEFAULT_CM);
		w->goal_line = c->line;
		return 0;
	case ITEM_CIRCLE:
	case ITEM_BOX:
	case ITEM_WALL:
		return add_obstacle(c, item, value, fields, surface);
	}
	return -1;
}

/* One raw line of len bytes (no "\n"): checks its bytes, strips the comment, splits it. */
static int parse_line(parse_ctx_t *c, const char *raw, size_t len)
{
	char buf[WORLD_MAX_LINE + 1];
	if (len > 0 && raw[len - 1] == '\r')
		len--; /* CRLF files */
	if (len > WORLD_MAX_LINE)
		return failf(c->err, c->errlen, c->name, c->line, "line longer than %d characters",
		             WORLD_MAX_LINE);
	int in_comment = 0;
	for (size_t i = 0; i < len; i++) {
		unsigned char ch = (unsigned char)raw[i];
		if (ch == '\0')
			return failf(c->err, c->errlen, c->name, c->line,
			             "NUL byte in column %zu: not a text file", i + 1);
		if (ch == '#')
			in_comment = 1;
		if (!in_comment && ((ch < 0x20 && ch != '\t') || ch == 0x7f))
			return failf(c->err, c->errlen, c->name, c->line,
			             "control character 0x%02X in column %zu", ch, i + 1);
		buf[i] = (char)ch;
	}
	buf[len] = '\0';
	char *hash = strchr(buf, '#');
	if (hash)
		*hash = '\0';

	char *tok[MAX_TOKENS];
	int n = 0;
	for (char *p = buf; *p;) {
		while (*p == ' ' || *p == '\t')
			p++;
		if (!*p)
			break;
		if (n < MAX_TOKENS)
			tok[n] = p;
		n++;
		while (*p && *p != ' ' && *p != '\t')
			p++;
		if (*p)
			*p++ = '\0';
	}
	if (n == 0)
		return 0;
	if (n > MAX_TOKENS)
		n = MAX_TOKENS; /* enough to report "extra field" with the first extra one */
	return parse_item(c, tok, n);
}

int world_parse(world_t *w, const char *name, const char *text, size_t len, char *err,
                size_t errlen)
{
	world_free(w);
	world_init(w, name);
	parse_ctx_t c = { w, w->name, name ? name : w->name, 0, err, errlen };
	size_t pos = 0;
	while (pos < len) {
		const char *nl = memchr(text + pos, '\n', len - pos);
		size_t end = nl ? (size_t)(nl - text) : len;
		c.line++;
		if (parse_line(&c, text + pos, end - pos) < 0)
			return -1;
		pos = end + 1;
	}
	world_reindex(w);
	int last = c.line > 0 ? c.line : 1;
	if (!w->has_start)
		return failf(err, errlen, w->name, last,
		             "no start line (start X Y HEADING is required once)");
	if (!w->has_goal)
		return failf(err, errlen, w->name, last,
		             "no goal line (goal X Y [TOLERANCE] is required once)");
	return world_check(w, err, errlen);
}

int world_read_file(const char *path, long limit, char **data, size_t *len, char *err,
                    size_t errlen)
{
	*data = NULL;
	*len = 0;
	FILE *f = fopen(path, "rb");
	if (!f)
		return failf(err, errlen, path, 0, "cannot open: %s", strerror(errno));
	struct stat st;
	if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(f);
		return failf(err, errlen, path, 0, "not a regular file");
	}
	if (st.st_size > limit) {
		fclose(f);
		return failf(err, errlen, path, 0, "larger than %ld bytes", limit);
	}
	/* Read to the end, whatever st_size says (it is 0 for some generated files). */
	size_t cap = st.st_size > 0 ? (size_t)st.st_size + 1 : 4096, n = 0;
	char *buf = malloc(cap + 1);
	int rc = 0;
	while (buf) {
		n += fread(buf + n, 1, cap - n, f);
		if (n < cap || (long)n > limit)
			break;
		char *more = realloc(buf, 2 * cap + 1);
		if (!more) {
			free(buf);
			buf = NULL;
			break;
		}
		buf = more;
		cap *= 2;
	}
	if (!buf) {
		fclose(f);
		return failf(err, errlen, path, 0, "out of memory");
	}
	if (ferror(f))
		rc = failf(err, errlen, path, 0, "read error: %s", strerror(errno));
	else if ((long)n > limit)
		rc = failf(err, errlen, path, 0, "larger than %ld bytes", limit);
	fclose(f);
	if (rc != 0) {
		free(buf);
		return rc;
	}
	buf[n] = '\0';
	*data = buf;
	*len = n;
	return 0;
}

int world_load(world_t *w, const char *path, char *err, size_t errlen)
{
	world_free(w);
	world_init(w, path);
	char *buf;
	size_t n;
	if (world_read_file(path, WORLD_MAX_FILE_BYTES, &buf, &n, err, errlen) != 0)
		return -1;
	int rc = world_parse(w, path, buf, n, err, errlen);
	free(buf);
	return rc;
}

/* ---------------------------------------------------------------- writer */

/* v with the fewest decimals (up to 6) that read back as the same double, else in full. */
static const char *num(double v, char buf[32])
{
	for (int p = 0; p <= 6; p++) {
		snprintf(buf, 32, "%.*f", p, v);
		if (strtod(buf, NULL) == v)
			return buf;
	}
	snprintf(buf, 32, "%.17g", v);
	return buf;
}

const char *world_surface_words(unsigned surface, char *buf, size_t size)
{
	static const struct {
		unsigned bit;
		const char *word;
	} words[] = { { WORLD_SURF_ROUGH, "rough" },
		          { WORLD_SURF_DARK, "dark" },
		          { WORLD_SURF_GLASS, "glass" } };
	size_t o = 0;
	if (size == 0)
		return buf;
	buf[0] = '\0';
	for (size_t k = 0; k < sizeof words / sizeof words[0]; k++) {
		if (!(surface & words[k].bit))
			continue;
		int m = snprintf(buf + o, size - o, "%s%s", o ? " " : "", words[k].word);
		if (m < 0 || (size_t)m >= size - o)
			break;
		o += (size_t)m;
	}
	return buf;
}

int world_write(FILE *f, const world_t *w, const char *comment)
{
	char a[32], b[32], c[32], d[32], e[32], sw[64];
	if (comment) {
		const char *p = comment;
		while (*p) {
			size_t l = strcspn(p, "\n");
			fprintf(f, "# %.*s\n", (int)l, p);
			p += l;
			if (*p == '\n')
				p++;
		}
	}
	if (w->has_start)
		fprintf(f, "start %s %s %s\n", num(w->x, a), num(w->y, b), num(w->heading_deg, c));
	if (w->has_goal)
		fprintf(f, "goal %s %s %s\n", num(w->goal_x, a), num(w->goal_y, b), num(w->goal_tol, c));
	for (int i = 0; i < w->n_obstacles; i++) {
		const world_obstacle_t *o = &w->obs[i];
		switch (o->kind) {
		case WORLD_CIRCLE:
			fprintf(f, "circle %s %s %s", num(o->cx, a), num(o->cy, b), num(o->r, c));
			break;
		case WORLD_BOX:
			fprintf(f, "box %s %s %s %s", num(o->x0, a), num(o->y0, b), num(o->x1, c),
			        num(o->y1, d));
			break;
		case WORLD_WALL:
			fprintf(f, "wall %s %s %s %s %s", num(o->x0, a), num(o->y0, b), num(o->x1, c),
			        num(o->y1, d), num(o->thick, e));
			break;
		}
		world_surface_words(o->surface, sw, sizeof sw);
		fprintf(f, "%s%s\n", sw[0] ? " " : "", sw);
	}
	for (int i = 0; i < w->n_movers; i++) {
		const world_mover_t *m = &w->movers[i];
		fprintf(f, "mover %s %s", num(m->r, a), num(m->speed, b));
		for (int k = 0; k < m->n; k++)
			fprintf(f, " %s %s", num(m->p[k].x, a), num(m->p[k].y, b));
		world_surface_words(m->surface, sw, sizeof sw);
		fprintf(f, "%s%s\n", sw[0] ? " " : "", sw);
	}
	return ferror(f) ? -1 : 0;
}

int world_save(const char *path, const world_t *w, const char *comment)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return -1;
	int rc = world_write(f, w, comment);
	if (fclose(f) != 0)
		rc = -1;
	return rc;
}
