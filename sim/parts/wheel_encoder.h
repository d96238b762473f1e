/*
 * wheel_encoder: a quadrature encoder on a wheel, producing A/B edges on the MCU's pins
 * from the wheel's motion (docs/design.md §10: 180 lines = 360 counts per revolution at the firmware's
 * 2x decoding).
 *
 * Phase convention (the same as the firmware's, motor_encoder_avr.c): forward motion makes
 * A lead B by a quarter cycle,
 *     forward:  AB = 00 -> 10 -> 11 -> 01 -> 00
 * so an A edge with A != B afterwards is one count forward. The wheel's position is kept in
 * quarter cycles (4 x lines per revolution); the pins show the quarter the wheel is in.
 * It starts in the middle of quarter 0 (A = B = 0).
 *
 * Motion comes in windows: wheel_encoder_move(e, travel_mm, dt_s) says "over the next dt_s
 * the wheel turns by travel_mm, uniformly". Each edge is emitted at its interpolated cycle
 * within that window by a cycle timer, not at the window's boundary. A new window starts
 * where the wheel is; motion of an unfinished window is carried into the new one.
 *
 * Use (the simulator calls move once per physics step, right after stepping the motor):
 *     wheel_encoder_t e;
 *     wheel_encoder_init(avr, &e, "encoder.left");
 *     wheel_encoder_connect(&e, 'E', 4, 'D', 6);        board.h names in practice
 *     ... every dt: wheel_encoder_move(&e, travel_mm, dt);
 * wheel_encoder_count(&e) is the count the pins have shown so far (A edges, signed): what a
 * correct 2x decoder must have counted.
 */
#ifndef WHEEL_ENCODER_H
#define WHEEL_ENCODER_H

#include <stdint.h>

#include <sim_avr.h>
#include <sim_irq.h>

enum { WHEEL_ENCODER_IRQ_A = 0, WHEEL_ENCODER_IRQ_B, WHEEL_ENCODER_IRQ_COUNT };

typedef struct wheel_encoder {
	avr_irq_t *irq; /* WHEEL_ENCODER_IRQ_COUNT outputs */
	struct avr_t *avr;

	/* Parameters (robot.h defaults; set before the first move). */
	double mm_per_rev; /* wheel circumference, mm */
	unsigned lines;    /* quadrature cycles per revolution */

	/* State. */
	int64_t quarter;                  /* quarter the pins show (floor of the position) */
	double q_start, q_end;            /* window: position (quarters) at its start and end */
	avr_cycle_count_t c_start, c_end; /* window: cycles */
	int64_t count;                    /* A edges shown, forward positive */
	uint64_t edges;                   /* A and B edges shown */
} wheel_encoder_t;

/* Sets the robot.h geometry, allocates the output IRQs, position = middle of quarter 0. */
void wheel_encoder_init(struct avr_t *avr, wheel_encoder_t *e, const char *name);

/* Wires A and B to port pins and drives them to the present quarter's levels. */
void wheel_encoder_connect(wheel_encoder_t *e, char a_port, int a_bit, char b_port, int b_bit);

/* The wheel turns by travel_mm (forward positive) over the next dt_s seconds. */
void wheel_encoder_move(wheel_encoder_t *e, double travel_mm, double dt_s);

/* Counts (A edges, signed) shown on the pins so far. */
int64_t wheel_encoder_count(const wheel_encoder_t *e);

/* The wheel's position now, in counts (2 per line; fractional, interpolated). */
double wheel_encoder_position(const wheel_encoder_t *e);

#endif
