/* drive: see drive.h; the numbers and their sources are in docs/simulator.md. */
#include "physics/drive.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "robot.h"

#define G 9.81

void drive_params_nominal(drive_params_t *p, int harsh)
{
	memset(p, 0, sizeof *p);
	for (int i = 0; i < 2; i++) {
		p->motor[i].gain_fwd = p->motor[i].gain_rev = 1.0;
		p->motor[i].deadband = 0.10;
		p->motor[i].tau_s = 0.1;
		p->motor[i].wheel_mm = ROBOT_WHEEL_DIAMETER_UM / 1000.0;
	}
	/* Two Li-ion cells (7.4 V); 0.35 ohm for cells, holder, switch and wires. */
	p->battery_v = 7.4;
	p->battery_ohm = harsh ? 0.8 : 0.35;
	/* L298N: source plus sink saturation, 1.6 V at 0.5 A, 1.9 V at 1 A, 2.5 V at 2 A. */
	p->bridge_v = 1.3;
	p->bridge_ohm = 0.6;
	/* TT-class gear motor: 6 ohm armature, 0.15 A free-running. */
	p->motor_ohm = 6.0;
	p->no_load_a = 0.15;
	p->full_speed_mm_s = ROBOT_MAX_WHEEL_SPEED_MM_S;
	p->mass_kg = 0.8;
	p->yaw_inertia_kgm2 = 0.5 * 0.8 * 0.1 * 0.1; /* a 10 cm disc */
	p->track_m = ROBOT_TRACK_MM / 1000.0;
	p->reflected_kg = 0.22;
	/* Rubber on a hard floor, 75 % of the weight on the drive wheels. */
	double mu = harsh ? 0.5 : 0.8;
	p->traction_n = mu * 0.75 * p->mass_kg * G / 2.0;
	/* Grip by slip ratio, as a rubber tyre's on a hard floor: 76 % of the limit at 5 % slip
	 * (a brush tyre that slides fully at about 13 %), taken at no less than 2 cm/s. */
	p->slip_ratio = 0.05;
	p->slip_floor_m_s = 0.02;
	p->rolling_n = 0.02 * p->mass_kg * G;
	p->scrub_nm = (harsh ? 0.35 : 0.25) * p->traction_n * p->track_m;
	/* Rolling, the contact patches renew before they twist far: on a curve of radius R the
	 * scrub is that of a twist of about track / R (a brush tyre's turn slip), nearly all of
	 * it within a track's radius, a tenth of it on a 1.6 m curve. */
	p->scrub_curve = 0.5;
}

/* splitmix64: a robot's numbers from its seed. */
static uint64_t next(uint64_t *s)
{
	uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	return z ^ (z >> 31);
}

/* Uniform in [-1, 1]. */
static double spread(uint64_t *s)
{
	return 2.0 * ((double)(next(s) >> 11) / 9007199254740992.0) - 1.0;
}

void drive_params_robot(drive_params_t *p, int harsh, uint64_t robot_seed)
{
	drive_params_nominal(p, harsh);
	uint64_t s = robot_seed;
	for (int i = 0; i < 2; i++) {
		drive_motor_t *m = &p->motor[i];
		double gain = 1.0 + (harsh ? 0.08 : 0.05) * spread(&s);
		double asym = (harsh ? 0.05 : 0.03) * spread(&s);
		m->gain_fwd = gain * (1.0 + 0.5 * asym);
		m->gain_rev = gain * (1.0 - 0.5 * asym);
		m->deadband = 0.10 + (harsh ? 0.04 : 0.02) * spread(&s);
		m->tau_s = 0.1 * (1.0 + 0.2 * spread(&s));
		m->wheel_mm = ROBOT_WHEEL_DIAMETER_UM / 1000.0 * (1.0 + 0.01 * spread(&s));
	}
}

double drive_full_volts(const drive_params_t *p)
{
	/* Both motors cruising: each draws its no-load current. */
	double bus = p->battery_v - p->battery_ohm * 2.0 * p->no_load_a;
	return bus - (p->bridge_v + p->bridge_ohm * p->no_load_a);
}

void drive_electrical(const drive_params_t *p, drive_state_t *s, const double drive[2],
                      const double motor_mm_s[2])
{
	double vfull = drive_full_volts(p);
	/* Currents and voltages depend on each other (the loop gain is about 0.2): a few
	 * fixed-point rounds settle them within the step. */
	for (int round = 0; round < 4; round++) {
		double supply = 0.0;
		for (int i = 0; i < 2; i++) {
			/* Back-EMF: the motor turning at full speed gives back what full speed took. */
			double emf = motor_mm_s[i] / p->full_speed_mm_s * vfull;
			double d = drive[i];
			double i_a = 0.0;
			if (d != 0.0) {
				/* Mean terminal voltage d x V over the PWM period; the gearbox's
				 * friction current on top while the wheel turns. */
				i_a = (d * s->channel_v[i] - emf) / p->motor_ohm;
				if (motor_mm_s[i] != 0.0)
					i_a += copysign(p->no_load_a, motor_mm_s[i]);
			}
			s->current_a[i] = i_a;
			supply += fabs(d) * fabs(i_a); /* the bridge draws from the battery while on */
		}
		s->bus_v = p->battery_v - p->battery_ohm * supply;
		for (int i = 0; i < 2; i++) {
			double ch = s->bus_v - (p->bridge_v + p->bridge_ohm * fabs(s->current_a[i]));
			s->channel_v[i] = ch > 0.0 ? ch : 0.0;
		}
	}
}

/* Grip per slip speed of a wheel at slip speed slip_m_s when its slip ratio is taken of
 * speed_m_s: the slip-ratio law's force over that slip (its secant), traction / (slip_ratio
 * x speed) for small slips, falling as the grip saturates. */
static double grip_per_slip(const drive_params_t *p, double slip_m_s, double speed_m_s)
{
	double z = slip_m_s / (p->slip_ratio * speed_m_s);
	double shape = fabs(z) < 1e-6 ? 1.0 : tanh(z) / z;
	return p->traction_n / (p->slip_ratio * speed_m_s) * shape;
}

void drive_ground(const drive_params_t *p, drive_state_t *s, double motor_mm_s[2], double dt_s)
{
	double b2 = 0.5 * p->track_m;
	double m = p->mass_kg, I = p->yaw_inertia_kgm2, M = p->reflected_kg;
	/* Resistances from the present motion (smoothed Coulomb friction). */
	double f_roll = p->rolling_n * tanh(s->v_m_s / 0.005);
	/* The scrub of caster and tyres against a turn: whole in a turn in place, less the wider
	 * the curve the body rolls on (curve = half track / radius, over the grip's floor speed
	 * at rest: a turn in place is the tightest curve). */
	double curve = fabs(s->omega_rad_s) * b2 / fmax(fabs(s->v_m_s), p->slip_floor_m_s);
	double m_scrub = p->scrub_nm * tanh(s->omega_rad_s / 0.05) * tanh(curve / p->scrub_curve);
	double kd[2], vw[2], speed[2], slip[2];
	for (int i = 0; i < 2; i++) {
		kd[i] = p->motor[i].wheel_mm / (ROBOT_WHEEL_DIAMETER_UM / 1000.0);
		vw[i] = motor_mm_s[i] / 1000.0 * kd[i]; /* rim speed over the ground */
		/* The slip ratio is the slip over the faster of rim and ground (driving and braking
		 * alike), taken of no less than the floor: at rest a tyre holds as a stiff spring
		 * rather than by slip, and the ratio stays defined. */
		double ground = fabs(s->v_m_s + (i ? b2 : -b2) * s->omega_rad_s);
		speed[i] = fmax(fmax(fabs(vw[i]), ground), p->slip_floor_m_s);
		slip[i] = s->slip_m_s[i];
	}
	/* Implicit grip: F_i = k_i x (vw_i - dt F_i / M - g_i(new body speeds)), with g_l = v - w b/2,
	 * g_r = v + w b/2 and the body accelerated by F_l + F_r, (F_r - F_l) b/2: linear in F_l,
	 * F_r for given k_i, A F = c. k_i is the law's secant at the slip of the last pass (of
	 * the last step on the first), so a steady slip gets exactly the law's force; the
	 * passes settle the stiffness of a changing slip monotonically (no chatter however
	 * stiff the grip, as at rest). */
	double v0 = s->v_m_s + dt_s * (-f_roll) / m, w0 = s->omega_rad_s + dt_s * (-m_scrub) / I;
	double a_v = dt_s / m, a_w = dt_s * b2 / I;
	double u_l = vw[0] - v0 + b2 * w0, u_r = vw[1] - v0 - b2 * w0; /* slips before the grip */
	double self = dt_s / M + a_v + b2 * a_w, cross = a_v - b2 * a_w;
	double F[2];
	for (int pass = 0; pass < 2; pass++) {
		double k_l = grip_per_slip(p, slip[0], speed[0]), k_r = grip_per_slip(p, slip[1], speed[1]);
		double s_l = 1.0 + k_l * self, s_r = 1.0 + k_r * self;
		double det = s_l * s_r - k_l * k_r * cross * cross; /* > 0: self > |cross| */
		F[0] = k_l * (s_r * u_l - k_r * cross * u_r) / det;
		F[1] = k_r * (s_l * u_r - k_l * cross * u_l) / det;
		for (int i = 0; i < 2; i++) {
			/* A slip that grew within the step is held to the limit. */
			F[i] = fmax(-p->traction_n, fmin(p->traction_n, F[i]));
			slip[i] = (i ? u_r : u_l) - self * F[i] - cross * F[1 - i];
		}
	}
	for (int i = 0; i < 2; i++) {
		s->force_n[i] = F[i];
		motor_mm_s[i] -= dt_s * F[i] / M * 1000.0 / kd[i];
	}
	s->v_m_s = v0 + a_v * (F[0] + F[1]);
	s->omega_rad_s = w0 + a_w * (F[1] - F[0]);
	for (int i = 0; i < 2; i++) {
		double g = s->v_m_s + (i ? b2 : -b2) * s->omega_rad_s;
		s->slip_m_s[i] = motor_mm_s[i] / 1000.0 * kd[i] - g;
	}
}

void drive_setup_motor(const drive_params_t *p, int i, motor_hbridge_t *m)
{
	const drive_motor_t *dm = &p->motor[i];
	m->full_speed_mm_s = p->full_speed_mm_s * dm->gain_fwd;
	m->full_speed_rev_mm_s = p->full_speed_mm_s * dm->gain_rev;
	m->deadband = dm->deadband;
	/* The motor's own lag; the body's mass on its wheel makes up the rest of tau_s. */
	m->tau_s = dm->tau_s / (1.0 + 0.5 * p->mass_kg / p->reflected_kg);
	m->tau_brake_s = m->tau_s; /* shorted through the bridge: as quick as driven */
}

void drive_state_init(const drive_params_t *p, drive_state_t *s)
{
	memset(s, 0, sizeof *s);
	s->channel_v[0] = s->channel_v[1] = drive_full_volts(p);
	s->bus_v = p->battery_v;
}

void drive_step(const drive_params_t *p, drive_state_t *s, motor_hbridge_t *const m[2], double dt_s,
                double travel_mm[2], double *ds_cm, double *dth_rad)
{
	double full_v = drive_full_volts(p), v0[2], v1[2], drive[2];
	double v_body0 = s->v_m_s, w_body0 = s->omega_rad_s;
	for (int i = 0; i < 2; i++) {
		m[i]->battery = s->channel_v[i] / full_v;
		v0[i] = m[i]->speed_mm_s;
		v1[i] = motor_hbridge_step(m[i], dt_s);
		drive[i] = m[i]->drive;
	}
	drive_electrical(p, s, drive, v1);
	drive_ground(p, s, v1, dt_s);
	for (int i = 0; i < 2; i++) {
		m[i]->speed_mm_s = v1[i];
		travel_mm[i] = 0.5 * (v0[i] + v1[i]) * dt_s;
	}
	*ds_cm = 0.5 * (v_body0 + s->v_m_s) * dt_s * 100.0;
	*dth_rad = 0.5 * (w_body0 + s->omega_rad_s) * dt_s;
}

int drive_describe(const drive_params_t *p, char *buf, unsigned size)
{
	int n = snprintf(buf, size,
	                 "battery_v=%.2f battery_ohm=%.2f bridge_drop_v=%.2f+%.2fxI motor_ohm=%.1f",
	                 p->battery_v, p->battery_ohm, p->bridge_v, p->bridge_ohm, p->motor_ohm);
	static const char *const side[2] = { "left", "right" };
	for (int i = 0; i < 2 && n >= 0 && (unsigned)n < size; i++) {
		const drive_motor_t *m = &p->motor[i];
		n += snprintf(
				buf + n, size - (unsigned)n,
				" %s_full_fwd_mm_s=%.1f %s_full_rev_mm_s=%.1f %s_deadband=%.3f %s_tau_s=%.3f %s_wheel_mm=%.3f",
				side[i], p->full_speed_mm_s * m->gain_fwd, side[i],
				p->full_speed_mm_s * m->gain_rev, side[i], m->deadband, side[i], m->tau_s, side[i],
				m->wheel_mm);
	}
	return n;
}
