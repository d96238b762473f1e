/*
 * motor_hbridge: one channel of an L298N-style H-bridge with its DC gear motor and wheel,
 * driven by the firmware's real pins (docs/design.md §10).
 *
 * Inputs (connect them to the MCU's pins with motor_hbridge_connect()):
 *   EN   enable, the PWM (L298N ENA/ENB)
 *   IN1  high with IN2 low: forward (L298N IN1 / IN3)
 *   IN2  high with IN1 low: reverse (L298N IN2 / IN4)
 * Bridge, as the L298N's truth table: EN low = coast (motor disconnected); EN high with
 * IN1 != IN2 = drive; EN high with IN1 == IN2 = brake (motor shorted, "fast motor stop").
 *
 * The part watches every edge of the three inputs and accumulates, in CPU cycles, how long
 * the bridge spent in each state since the last step: the duty is the true high time of
 * the EN pin, not a sample at step time.
 *
 * Motor, per step of dt (averaged over the PWM period, which is far shorter than the lag):
 *   drive d = (forward time - reverse time) / step time
 *   driven:     tau v' = V g(d) - v  (- brake share x v tau/tau_brake)
 *               V = full_speed_mm_s x battery, g = 0 for |d| < deadband, linear to 1 at 1
 *   not driven: v' = -(brake share / tau_brake + coast share / tau_coast) v
 * solved exactly over dt. Defaults: 500 mm/s, battery 1.0, tau 0.1 s, dead band 10 %,
 * brake 20 ms, coast 0.4 s.
 *
 * Use (the simulator steps it every <= 1 ms, from a cycle timer):
 *     motor_hbridge_t m;
 *     motor_hbridge_init(avr, &m, "motor.left");
 *     motor_hbridge_connect(&m, 'B', 5, 'C', 4, 5);        board.h names in practice
 *     m.battery = 0.7;                                     any parameter, any time
 *     ... every dt: double v = motor_hbridge_step(&m, dt);  wheel speed, mm/s, + = forward
 * The wheel's travel over the step is (v_before + v_after) / 2 x dt; feed it to the
 * wheel's encoder part (wheel_encoder_move(), which plays it out over the next dt: the
 * encoder shows the motion one step, <= 1 ms, late) and to the world.
 *
 * simavr 1.6 artefacts the part inherits (the chip does not have them): an EN pulse of one
 * cycle (duty 1/1024) or a gap of one (1023/1024) may vanish; any write to PORTB re-drives
 * a PWM'd EN pin from its PORT bit until the timer's next edge (at most one PWM period).
 */
#ifndef MOTOR_HBRIDGE_H
#define MOTOR_HBRIDGE_H

#include <stdint.h>

#include <sim_avr.h>
#include <sim_irq.h>

enum {
	MOTOR_HBRIDGE_IRQ_EN = 0,
	MOTOR_HBRIDGE_IRQ_IN1,
	MOTOR_HBRIDGE_IRQ_IN2,
	MOTOR_HBRIDGE_IRQ_COUNT
};

/* Bridge states, as accounted per step. */
enum {
	MOTOR_HBRIDGE_COAST = 0,
	MOTOR_HBRIDGE_FORWARD,
	MOTOR_HBRIDGE_REVERSE,
	MOTOR_HBRIDGE_BRAKE,
	MOTOR_HBRIDGE_STATES
};

typedef struct motor_hbridge {
	avr_irq_t *irq; /* MOTOR_HBRIDGE_IRQ_COUNT inputs */
	struct avr_t *avr;

	/* Parameters (the reference robot's defaults, docs/design.md §10; change any time). */
	double full_speed_mm_s;     /* wheel speed at full duty on a nominal battery */
	double full_speed_rev_mm_s; /* the same in reverse (0: as forward) */
	double battery;             /* factor on full_speed_mm_s (0.7 = weak battery) */
	double tau_s;               /* lag of the driven motor, s */
	double deadband;            /* |drive| below which the wheel does not turn, 0..1 */
	double tau_brake_s;         /* decay time constant when shorted, s */
	double tau_coast_s;         /* decay time constant when disconnected, s */

	/* State. */
	double speed_mm_s;          /* wheel speed after the last step, + = forward */
	uint8_t en, in1, in2;       /* input levels */
	avr_cycle_count_t t_change; /* cycle of the last input change or step */
	avr_cycle_count_t t_step;   /* cycle of the last step */
	/* cycles in each state this step */
	avr_cycle_count_t in_state[MOTOR_HBRIDGE_STATES];
	uint32_t en_rises; /* EN rising edges this step */

	/* The last step's measurements. */
	double duty;                        /* share of the step with EN high, 0..1 */
	double drive;                       /* (forward - reverse) share, -1..1 */
	double share[MOTOR_HBRIDGE_STATES]; /* share of the step in each state */
	uint32_t last_en_rises;             /* EN rising edges in the last step */
	uint64_t en_rises_total;            /* since init */
} motor_hbridge_t;

/* Sets defaults, allocates the input IRQs; the motor stands still, bridge coasting. */
void motor_hbridge_init(struct avr_t *avr, motor_hbridge_t *m, const char *name);

/* Wires the inputs to port pins: EN to (en_port, en_bit), IN1/IN2 to dir_port's bits, and
 * takes the pins' present levels. */
void motor_hbridge_connect(motor_hbridge_t *m, char en_port, int en_bit, char dir_port, int in1_bit,
                           int in2_bit);

/* Closes the accounting of the bridge states since the last step (in cycles, up to now),
 * advances the motor by dt_s, and returns the wheel speed, mm/s. */
double motor_hbridge_step(motor_hbridge_t *m, double dt_s);

#endif
