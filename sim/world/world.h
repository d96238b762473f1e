/*
 * world.h: the simulator's world (README: world files): a start pose, a goal with its tolerance, and
 * obstacles (circles, axis-aligned boxes, thick wall segments), read from world files.
 *
 * World file format, one item a line, `#` starts a comment, blank lines ignored, fields
 * separated by spaces or tabs, numbers are decimals (e.g. `-12`, `3.5`, `.5`, `1e2`):
 *
 *     start X Y HEADING        # required, once; cm, cm, degrees (-360..360)
 *     goal X Y [TOLERANCE]     # required, once; tolerance default 10 cm
 *     circle X Y R             # obstacle: centre, radius
 *     box X0 Y0 X1 Y1          # obstacle: two opposite corners, any order
 *     wall X0 Y0 X1 Y1 [THICK] # obstacle: a rectangle THICK wide (default 2) centred on
 *                              # the segment, ending square at its endpoints
 *     map FILE.yaml [SURFACE]  # an occupancy-grid map (world_map.h), FILE relative to the
 *                              # world file; SURFACE words apply to all of it
 *     mover R SPEED X0 Y0 X1 Y1 [X2 Y2 ...]
 *                              # a moving obstacle (world_mover.h): a disc of radius R going
 *                              # back and forth along the polyline at SPEED cm/s, at X0 Y0
 *                              # at t = 0
 *
 * Surface words (at most one of smooth/rough, one of dark/glass), at the end of an obstacle
 * or map line: smooth (the default: specular to sound) or rough (diffuse within about 1 m);
 * dark (absorbs infrared) or glass (transparent to infrared, reflects sound).
 *
 * Anything else is an error naming the file and line: unknown keyword, missing, extra or
 * non-numeric field, NaN or infinity, a size not > 0, a value beyond the limits below, a
 * duplicate or missing start or goal, more than WORLD_MAX_OBSTACLES obstacles, a line
 * longer than WORLD_MAX_LINE, a NUL or control byte (binary file), and a start or goal where
 * the robot's body (radius WORLD_BODY_RADIUS_CM) would overlap an obstacle (the goal is a
 * point the robot must be able to stand on: its shortest path leads there exactly). Movers
 * are checked against the start at t = 0 only (the robot stands there then) and not against
 * the goal (the robot gets there at a time nobody knows; a mover crossing it is part of the
 * world).
 *
 * Obstacles may overlap each other. Boxes and walls are stored as convex CCW polygons too,
 * for the geometry (world_query.h) and the planner (path.h).
 *
 * A world owns its obstacle array, which grows as obstacles are added, and a spatial index
 * over them (world_index.h) that the queries use. Memory that is zeroed (a static world_t,
 * calloc) or set up by world_init() is an empty world; world_free() releases what a world
 * holds. world_parse(), world_load() and world_generate() release the old contents of the
 * world they fill, so they may be called again on the same world.
 */
#ifndef WORLD_H
#define WORLD_H

#include <stddef.h>
#include <stdio.h>

#include "compiler.h"
#include "robot.h"
#include "world/geom.h"

/* Obstacles a world may hold: not a limit a real world meets (a floor plan of a whole
 * building is a few ten thousand rectangles), a guard against absurd input (about 200 MB). */
#define WORLD_MAX_OBSTACLES         1000000
#define WORLD_MAX_LINE              512         /* characters a line may hold (without "\n") */
#define WORLD_MAX_FILE_BYTES        (64L << 20) /* world files larger than 64 MiB are refused */
#define WORLD_COORD_LIMIT_CM        10000.0     /* |coordinate| limit (100 m) */
#define WORLD_SIZE_LIMIT_CM         5000.0      /* radius, wall thickness and tolerance limit */
#define WORLD_HEADING_LIMIT_DEG     360.0       /* |heading| limit */
#define WORLD_GOAL_TOL_DEFAULT_CM   10.0
#define WORLD_WALL_THICK_DEFAULT_CM 2.0
#define WORLD_BODY_RADIUS_CM        (ROBOT_BODY_RADIUS_MM / 10.0)
#define WORLD_ERR_MAX               512 /* a buffer this size holds any error message */

typedef enum { WORLD_CIRCLE = 0, WORLD_BOX = 1, WORLD_WALL = 2 } world_kind_t;

/* Surface bits of an obstacle (0: smooth, neither dark nor glass). */
#define WORLD_SURF_ROUGH 0x1u
#define WORLD_SURF_DARK  0x2u
#define WORLD_SURF_GLASS 0x4u

typedef struct {
	world_kind_t kind;
	int line;         /* source line (0: added by program) */
	unsigned surface; /* WORLD_SURF_* bits */
	int from_map;     /* 1: a rectangle of the map of that line */
	/* As given (box corners normalised so that x0 < x1, y0 < y1): */
	double cx, cy, r;      /* circle: centre and radius */
	double x0, y0, x1, y1; /* box corners, or wall endpoints */
	double thick;          /* wall thickness */
	/* Derived by world_add_*(): */
	int n;           /* polygon vertices: 4 for box and wall, 0 for a circle */
	geom_vec_t v[4]; /* CCW */
	double bb[4];    /* bounding box: min x, min y, max x, max y */
} world_obstacle_t;

/* A moving obstacle (world_mover.h has its motion and queries). Not part of obs[]: the
 * index, the planner and everything static never see it. */
#define WORLD_MOVER_MAX_POINTS       32   /* points of a track */
#define WORLD_MAX_MOVERS             1000 /* a guard: each query tests every mover */
#define WORLD_MOVER_SPEED_LIMIT_CM_S 1000.0

typedef struct {
	int line;         /* source line (0: added by program) */
	unsigned surface; /* WORLD_SURF_* bits */
	double r;         /* disc radius, cm */
	double speed;     /* cm/s along the track, > 0 */
	int n;            /* track points, 2..WORLD_MOVER_MAX_POINTS */
	geom_vec_t p[WORLD_MOVER_MAX_POINTS];
	/* Derived by world_add_mover(): */
	double at[WORLD_MOVER_MAX_POINTS]; /* track length from p[0] to p[k] */
	double bb[4];                      /* bounding box of everywhere the disc goes */
} world_mover_t;

typedef struct {
	double x, y, heading_deg; /* start pose */
	double goal_x, goal_y, goal_tol;
	int has_start, has_goal;
	int start_line, goal_line; /* source lines (0: set by program) */
	double body_r;             /* robot body radius, cm (WORLD_BODY_RADIUS_CM) */
	int n_obstacles;
	world_obstacle_t *obs;     /* obs[0..n_obstacles-1], owned (world_free()) */
	int cap_obstacles;         /* room allocated in obs */
	struct world_index *index; /* over obs[0..n_indexed-1] (world_index.h), or NULL */
	int n_indexed;
	int n_movers;
	world_mover_t *movers; /* movers[0..n_movers-1], owned (world_free()) */
	int cap_movers;
	char name[256]; /* file name, for messages and pictures */
} world_t;

/* Makes w an empty world: no start, no goal, no obstacles, body radius from robot.h, the
 * given name. Whatever w held before is not looked at (world_free() it first). */
void world_init(world_t *w, const char *name);
/* Releases w's obstacles, movers and index (w keeps its start, goal and name and may be reused);
 * safe on a zeroed or already freed world. */
void world_free(world_t *w);
/* Makes dst (zeroed, initialised or holding a world: its contents are released) a copy of
 * src with its own storage. Returns 0, or -1 when out of memory (dst is then empty). */
int world_copy(world_t *dst, const world_t *src);
/* Sets the start pose (cm, cm, degrees). */
void world_set_start(world_t *w, double x, double y, double heading_deg);
/* Sets the goal point and tolerance radius (cm). */
void world_set_goal(world_t *w, double x, double y, double tol);
/* Obstacles, as in the file. Each returns the new obstacle's index, or -1 (nothing added)
 * when a value is invalid (not finite, a size not > 0, beyond the limits above), the world
 * already holds WORLD_MAX_OBSTACLES or memory runs out. The source line is 0; the parser
 * sets it. Removing the last obstacles (n_obstacles--) is allowed; the index follows. */
/* Adds the circle of centre (cx, cy) and radius r. */
int world_add_circle(world_t *w, double cx, double cy, double r);
/* Adds the axis-aligned box with opposite corners (x0, y0), (x1, y1), in any order; -1 for
 * zero width or height. */
int world_add_box(world_t *w, double x0, double y0, double x1, double y1);
/* Adds the wall from (x0, y0) to (x1, y1), thick wide; -1 for zero length. */
int world_add_wall(world_t *w, double x0, double y0, double x1, double y1, double thick);

/* Checks that start and goal exist and that the body fits at both; returns 0, or -1 with
 * a message in err (WORLD_ERR_MAX bytes suffice), "NAME:LINE: ..." when lines are known. */
int world_check(const world_t *w, char *err, size_t errlen);

/* Parses a world file held in text[0..len-1] (need not be NUL-terminated); name is used in
 * messages. Returns 0 with *w filled and checked, or -1 with "NAME:LINE: what" in err. */
int world_parse(world_t *w, const char *name, const char *text, size_t len, char *err,
                size_t errlen);
/* Reads and parses the file at path; as world_parse(), with "PATH: cannot open" etc. */
int world_load(world_t *w, const char *path, char *err, size_t errlen);
/* Reads the whole regular file at path (at most limit bytes) into *data (malloc'd, one NUL
 * byte appended, not counted in *len). Returns 0, or -1 with "PATH: why" in err: cannot
 * open, not a regular file (a directory, a pipe or a device, which could block), larger
 * than limit, read error, out of memory. */
int world_read_file(const char *path, long limit, char **data, size_t *len, char *err,
                    size_t errlen);
/* (Re)builds w's spatial index over all its obstacles; the world's own functions do this
 * themselves, a caller that fills obs[] by hand calls it. Returns 0, or -1 when out of
 * memory (the queries then look at every obstacle: slower, still right). */
int world_reindex(world_t *w);

/* Writes w in the world-file format, comment (may be NULL, may hold newlines) first as
 * `#` lines. Numbers are printed so that parsing the file gives back the same doubles.
 * Returns 0, or -1 on a write error. */
int world_write(FILE *f, const world_t *w, const char *comment);
/* As world_write() into the file at path (created or truncated). */
int world_save(const char *path, const world_t *w, const char *comment);

/* Outcome of world_parse_number(). */
enum { WORLD_NUM_OK = 0, WORLD_NUM_SYNTAX = -1, WORLD_NUM_NOT_FINITE = -2, WORLD_NUM_RANGE = -3 };
/* Parses a whole token as a decimal ([+-]digits[.digits][e[+-]digits], or [+-].digits...):
 * no blanks, hex, "inf" or "nan"; returns WORLD_NUM_OK with *v, or why not. */
int world_parse_number(const char *s, double *v);

/* Parses surface words tok[0..n-1] (see the top) into *surface. Returns 0, or -1 with the
 * offending word in err ("unknown surface word 'x' ...", "'rough' after 'smooth'"). */
int world_parse_surface(char *const *tok, int n, unsigned *surface, char *err, size_t errlen);
/* The surface words of bits (e.g. "rough dark"), "" for plain smooth; returns buf. */
const char *world_surface_words(unsigned surface, char *buf, size_t size);

/* Writes "NAME:LINE: " ("NAME: " for line 0) and the message into err (may be NULL);
 * returns -1, so that a refusal is one statement: return world_errorf(...). */
int world_errorf(char *err, size_t errlen, const char *name, int line, const char *fmt, ...)
		PRINTF_LIKE(5, 6);
/* s[0..len-1] (up to a NUL) made safe to quote in a message, into buf: at most 24
 * characters ("..." after), bytes outside printable ASCII as \xNN. Returns buf. */
const char *world_quote(const char *s, size_t len, char *buf, size_t size);

/* The keyword of a kind: "circle", "box", "wall". */
const char *world_kind_name(world_kind_t kind);
/* Bounding box of start, goal (with tolerance) and all obstacles: min x, min y, max x,
 * max y. */
void world_bounds(const world_t *w, double bb[4]);

#endif
