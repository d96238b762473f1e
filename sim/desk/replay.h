/*
 * replay.h: one self-contained HTML page that replays a run (robotsim --html, logview
 * --html): no network, no external script or style, everything inline.
 *
 * The page draws the world from above (x right, y up), the path driven, the shortest path
 * and the sonar hits; at the chosen time the robot (its body and outline, heading tick),
 * each sonar's beam with its reading (grey and dashed when the sensor is faulty), the
 * collision point P, the deflection θ and the heading command, with σ, the state and the
 * reason bits beside it; play/pause, a speed choice and a time slider; and under the map
 * plots of d, α, θ and the wheel speed commands against time, with a cursor at the time.
 * Movers: their tracks, and in a simulation each one's disc where it is at the time shown
 * (the page holds their positions at every control step).
 *
 * A URL fragment "#t=SECONDS" opens the page paused at that time. The page writes what it
 * shows into the element <output id="pose">: data-t, data-x, data-y, data-heading (the
 * pose drawn, cm and degrees) and data-px, data-py (where the body's centre is drawn, in
 * the map canvas' pixels), with data-scale, data-ox, data-oy (px = ox + x·scale,
 * py = oy - y·scale), and for each mover k data-mKx, data-mKy (its centre, cm) and data-mKpx,
 * data-mKpy (where it is drawn): a test reads them back with a headless browser.
 */
#ifndef REPLAY_H
#define REPLAY_H

#include "desk/desk.h"
#include "world/geom.h"
#include "world/world.h"

/* The robot's body is filled with this colour and nothing else is: a screenshot test finds
 * the body by it. */
#define REPLAY_BODY_FILL  "#1e6fd9"
#define REPLAY_BODY_RGB   0x1e6fd9
/* The same for the movers' discs. */
#define REPLAY_MOVER_FILL "#9b30c8"
#define REPLAY_MOVER_RGB  0x9b30c8

typedef struct {
	const char *title;          /* e.g. robotsim's summary line; may be NULL */
	const desk_frame_t *frames; /* control steps, in time order */
	int n_frames;
	/* 1: frames hold the true pose (simulation); 0: the odometry only (a real robot's log) */
	int truth;
	const geom_vec_t *hits; /* sonar hit points; may be NULL */
	int n_hits;
	const geom_vec_t *shortest; /* the shortest path; may be NULL */
	int n_shortest;
	int has_goal; /* the firmware's goal (its odometry frame) */
	double goal_x, goal_y;
} replay_run_t;

/* Writes the page for run in world w (w may be NULL: no obstacles, no start) to path.
 * Returns 0, or -1 when the file cannot be written. */
int replay_save_html(const char *path, const world_t *w, const replay_run_t *run);

#endif
