/*
 * desk.h: the simulated robot on the builder's desk: its command link on a pseudo-terminal
 * (simavr's uart_pty part) paced to the wall clock, the firmware under avr-gdb (simavr's gdb
 * stub), and the recording behind robotsim's --html replay page (replay.h).
 *
 *   desk_t d; desk_init(&d);
 *   desk_open_pty(&d, &board, stdout)       prints "pty: /dev/pts/N" on its own first line
 *   desk_gdb_listen(&d, &board, 1234)       the MCU halts until avr-gdb connects and continues
 *   loop: simboard_run(...); if halted: desk_gdb_wait(); if paced: desk_pace(&d, t)
 *   desk_close(&d)                          the last bytes to the terminal, then the part stops
 *
 * simavr 1.6's uart_pty prints its own messages on stdout and its thread stops on any
 * SIGINT: desk_open_pty() keeps both away from robotsim's stdout and its Ctrl-C.
 */
#ifndef DESK_H
#define DESK_H

#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "simboard.h"
#include "snapshot.h"

/* One control step as the replay page shows it (the firmware's snapshot and the truth). */
typedef struct {
	float t_s;
	float x_cm, y_cm, heading_deg; /* true pose */
	float odo_x_cm, odo_y_cm, odo_heading_deg;
	uint16_t sonar_cm[ROBOT_SONAR_COUNT]; /* the firmware's filtered ranges */
	uint8_t fault_mask, state, has_p, side;
	uint8_t ir_cm[SNAPSHOT_IRS], ir_flags; /* the infrared rangers (snapshot.h) */
	float d_cm, alpha_deg, theta_deg, heading_cmd_deg;
	float left_cmd, right_cmd; /* wheel speed commands, cm/s */
	uint16_t why;
	float clearance_cm;
} desk_frame_t;

typedef struct {
	void *pty; /* uart_pty_t, when --pty */
	char pty_path[64];
	int gdb; /* the gdb stub listens */
	simboard_t *board;
	/* Pacing to the wall clock. */
	struct timespec wall0;
	double sim0_s;
	int paced;
	/* The recording for the replay page. */
	desk_frame_t *frames;
	int n_frames, cap_frames;
	int recording;
} desk_t;

/* Empties d: no pty, no debugger, not paced, not recording. */
void desk_init(desk_t *d);

/* Connects the firmware's link USART (board.h) to a new pseudo-terminal and prints
 * "pty: PATH" as a line of its own on out (flushed). From then on the run is paced to the
 * wall clock. Returns 0, or -1 with a message on stderr. */
int desk_open_pty(desk_t *d, simboard_t *b, FILE *out);

/* Starts simavr's gdb stub on TCP port and halts the MCU until avr-gdb attaches and
 * continues; the world runs when the MCU does. Returns 0, or -1 with a message on stderr
 * (e.g. the port is taken). */
int desk_gdb_listen(desk_t *d, simboard_t *b, unsigned port);

/* While the debugger holds the MCU: waits up to wait_ms for gdb's next packet. */
void desk_gdb_wait(desk_t *d, unsigned wait_ms);

/* Sleeps until the wall clock has caught up with sim_s (no-op unless paced). A simulation
 * that falls behind (a debugger halt, a slow host) restarts its reference: it never races
 * to catch up. */
void desk_pace(desk_t *d, double sim_s);

/* Keeps every control step (for desk_frames()); off until called. */
void desk_start_recording(desk_t *d);

/* Records one control step (when recording). */
void desk_record(desk_t *d, const robot_snapshot_t *s, double t_s, double x_cm, double y_cm,
                 double heading_deg, double clearance_cm);

/* Sends what the firmware wrote last to the terminal (up to 0.5 s), stops the pty part and
 * the gdb stub. The recording stays (free it with free(d->frames)). */
void desk_close(desk_t *d);

#endif
