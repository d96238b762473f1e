/*
 * svg.h: a picture of one run, in the spirit of the paper's figures 4-1/4-2: the world
 * seen from above (x to the right, y up, like the world file), with
 *   - obstacles (grey; a map's cells darker, without outlines), the start (blue
 *     triangle pointing along the start heading),
 *     the goal (green cross) inside its tolerance circle (dashed green);
 *   - movers: each one's track (dotted purple), the disc where it was at t = 0 (dashed
 *     outline) and where it was at the end of the run (filled purple, with the time);
 *   - the shortest collision-free path for the body (dashed green polyline);
 *   - the robot's trajectory (blue polyline, its centre) and its outline every
 *     outline_every_s seconds (thin circle of the body radius, a tick towards its heading);
 *   - sonar hit points (small orange dots: where each echo came from);
 *   - the final pose, outlined in the colour of the result (green reached, red
 *     collision, orange timeout);
 *   - a light 50 cm grid (or coarser for large worlds), a scale bar in cm, a legend, and
 *     a title line (robotsim's summary line) above the world's name.
 * The caller hands the data over as plain arrays; nothing is kept.
 */
#ifndef SVG_H
#define SVG_H

#include <stdio.h>

#include "world/world.h"

typedef struct {
	double t_s, x, y, heading_deg; /* true pose at time t_s (cm, degrees) */
} svg_pose_t;

typedef enum { SVG_END_NONE = 0, SVG_END_REACHED, SVG_END_COLLISION, SVG_END_TIMEOUT } svg_end_t;

typedef struct {
	const char *title;      /* first line on top (e.g. the summary); may be NULL */
	const svg_pose_t *traj; /* trajectory, in time order; non-finite poses skipped */
	int n_traj;
	const geom_vec_t *hits; /* sonar hit points; non-finite ones skipped */
	int n_hits;
	const geom_vec_t *shortest; /* the shortest path's polyline (path.h), may be NULL */
	int n_shortest;
	double outline_every_s; /* robot outline period; <= 0 means 1 s */
	svg_end_t end;          /* how to mark the final pose */
} svg_run_t;

/* Writes the picture of run in world w to f (a complete SVG 1.1 document, UTF-8).
 * run may be NULL (the world alone). Returns 0, or -1 on a write error. */
int svg_write(FILE *f, const world_t *w, const svg_run_t *run);
/* As svg_write() into the file at path (created or truncated). */
int svg_save(const char *path, const world_t *w, const svg_run_t *run);

#endif
