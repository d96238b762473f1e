/*
 * drive: the robot's drive train for the `real` and `harsh` profiles: the battery and the
 * L298N that feed the two motor channels (sim/parts/motor_hbridge.h), each robot's spread
 * of motors and wheels, and the wheels' grip on the floor, from which the body moves.
 *
 *   battery (open-circuit V, internal R) --+-- L298N channel (drop V0 + R x I) -- motor L
 *                                          +-- L298N channel                   -- motor R
 *
 * Electrical: a motor draws I = (drive x V_channel - E) / R_a, with back-EMF E in
 * proportion to its speed; the battery sags by R x (sum of the supply currents) and each
 * channel loses the bridge's drop, so starting or reversing both motors at once (large
 * currents) lowers what both get. The motor part turns the channel voltage into speed
 * (its `battery` factor is channel volts / the volts of full speed).
 *
 * Ground contact: each wheel pushes the body with a grip force that grows with the slip
 * ratio (wheel surface minus ground, over the faster of the two) up to the traction limit
 * mu x N; the body (mass, yaw inertia, rolling resistance, scrub of caster and tyres when
 * it turns) moves from those forces, and the forces load the motors back. Hard acceleration and spins slip by
 * a few %; the encoders count the wheels' true rotation, the body moves over the ground.
 * Solved implicitly each step (stable at the 1 ms physics step).
 *
 * Units: SI inside (m, s, N, V, A), mm/s for wheel speeds at the interface.
 */
#ifndef DRIVE_H
#define DRIVE_H

#include <stdint.h>

#include "parts/motor_hbridge.h"

/* One motor and its wheel, as this robot's came out of the box. */
typedef struct {
	double gain_fwd, gain_rev; /* full speed forward / reverse, x nominal */
	double deadband;           /* drive share below which the wheel does not turn */
	double tau_s;              /* speed lag of the unloaded motor */
	double wheel_mm;           /* true wheel diameter */
} drive_motor_t;

typedef struct {
	drive_motor_t motor[2]; /* 0 = left, 1 = right */
	/* Supply. */
	double battery_v;            /* open-circuit voltage */
	double battery_ohm;          /* internal resistance (cells, holder, switch, wiring) */
	double bridge_v, bridge_ohm; /* L298N drop per channel: bridge_v + bridge_ohm x I */
	double motor_ohm;            /* armature resistance */
	double no_load_a;            /* current of a freely turning motor (gearbox friction) */
	double full_speed_mm_s;      /* nominal wheel speed at full drive on the nominal supply */
	/* Body and ground. */
	double mass_kg;
	double yaw_inertia_kgm2;
	double track_m;        /* between the wheels' contact points */
	double reflected_kg;   /* each motor's rotor and gearbox, as a mass at the wheel rim */
	double traction_n;     /* grip limit of each wheel (mu x its load) */
	double slip_ratio;     /* slip ratio at which grip reaches 76 % of the limit */
	double slip_floor_m_s; /* least speed a slip ratio is taken of (a tyre at rest) */
	double rolling_n;      /* rolling resistance of the body */
	double scrub_nm;       /* torque that resists turning in place (caster, tyre scrub) */
	/* curve (half track / radius) at which the scrub of a rolling turn reaches 76 % of scrub_nm */
	double scrub_curve;
} drive_params_t;

/* The drive state a simulator keeps. */
typedef struct {
	double v_m_s, omega_rad_s; /* body: forward speed, yaw rate */
	double current_a[2];       /* motor currents after the last step */
	double channel_v[2];       /* what each bridge channel delivered */
	double bus_v;              /* battery terminal voltage */
	double slip_m_s[2];        /* wheel surface minus ground speed */
	double force_n[2];         /* grip forces */
} drive_state_t;

/* Nominal parameters (no spread) of the `real` (harsh = 0) or `harsh` (1) robot. */
void drive_params_nominal(drive_params_t *p, int harsh);
/* The same robot with its per-unit spread drawn from robot_seed (any value; the same seed,
 * the same robot): gains within +-5 % (harsh +-8 %), direction asymmetry +-3 % (+-5 %),
 * dead band 10 +- 2 % (+- 4 %), lag 0.1 s +- 20 %, wheel diameters +-1 %. */
void drive_params_robot(drive_params_t *p, int harsh, uint64_t robot_seed);
/* The channel volts that give full speed on the nominal supply (the motor parts' scale). */
double drive_full_volts(const drive_params_t *p);

/* Electrical step: from each channel's drive share (-1..1) and the motor speeds (mm/s of
 * wheel rim, nominal diameter), the currents, the battery and channel voltages. */
void drive_electrical(const drive_params_t *p, drive_state_t *s, const double drive[2],
                      const double motor_mm_s[2]);
/* Ground step over dt: wheel rim speeds motor_mm_s[] (nominal diameter; updated with the
 * load of the grip forces), the body speeds updated. Returns nothing; see s. */
void drive_ground(const drive_params_t *p, drive_state_t *s, double motor_mm_s[2], double dt_s);
/* Gives bridge channel m (0 left, 1 right) this robot's motor: full speeds, dead band, lag. */
void drive_setup_motor(const drive_params_t *p, int i, motor_hbridge_t *m);
/* Starts a drive state at rest on a nominal supply. */
void drive_state_init(const drive_params_t *p, drive_state_t *s);
/* One physics step of dt of the whole train with channels m[0], m[1]: their supply from the
 * last currents, their motors, the new currents, the grip and the body. travel_mm: each
 * wheel's rotation over the step (nominal-diameter mm: what its encoder sees); *ds_cm and
 * *dth_rad: the body's forward travel and turn over the step. */
void drive_step(const drive_params_t *p, drive_state_t *s, motor_hbridge_t *const m[2], double dt_s,
                double travel_mm[2], double *ds_cm, double *dth_rad);

/* One line describing the robot's true parameters (for --robot-info). */
int drive_describe(const drive_params_t *p, char *buf, unsigned size);

#endif
