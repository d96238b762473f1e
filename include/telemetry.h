/*
 * telemetry.h: key=value telemetry lines for the command link (portable; no printf).
 *
 * One line per call, in this order, separated by single spaces, ending "\r\n" (units of the
 * link: cm, degrees; one decimal unless said):
 *
 *   t    time since boot, ms                      st   navigation state (nav_state_name)
 *   x y  odometry position, cm                    h    odometry heading, deg (-180, 180]
 *   wl wr  wheel speed commands, cm/s (left, right; from the motion control)
 *   s    the five sonar ranges, cm, right to left (sensor 0..4), comma-separated, integers;
 *        "-" no echo (nothing within the sensor's range), "x" the sensor is faulty (dead,
 *        stuck, no reading yet)                    f    sensors faulty or stale, hex bit mask
 *   d    distance to the collision point P, cm     a    α, azimuth of P from the line, deg
 *   th   θ, the fuzzy deflection from P's bearing, deg   (d, a, th: "-" when there is no P)
 *   sd   σ, the passing side: L (θ > 0) or R       hc   heading command, deg
 *   gd   distance to the goal, cm ("-" without a goal)
 *   why  NAV_WHY_* reason bits, 4 hex digits (nav.h, README)
 *
 *   t=15020 st=avoid x=42.5 y=-3.1 h=12.4 wl=15.4 wr=21.0 s=-,120,64,-,- f=00 d=74.0 a=0.0
 *   th=31.8 sd=L hc=31.8 gd=157.5 why=2004
 *
 * Length: at most TELEMETRY_WORST_LEN characters with "\r\n" (every field at its type's
 * extreme, |x|, |y| up to 1 km), and at most 162 for anything realistic (uptime under 11 days,
 * within 100 m, wheels within 1 m/s), which leaves room in the TX ring for the widest reply
 * (link_config.h). Send a line only when uart_tx_free() >= its length + CMD_REPLY_MAX.
 */
#ifndef TELEMETRY_H
#define TELEMETRY_H

#include <stdint.h>

#include "ir.h"
#include "link_config.h"
#include "link_text.h"
#include "nav.h"

#define TELEMETRY_WORST_LEN 169

/* Everything one line shows; plain copies or pointers to the main loop's structs. */
typedef struct {
	uint32_t t_ms;
	const nav_pose_t *pose;
	const nav_sonar_t *sonar; /* the sonar's own ranges (s=) */
	const nav_output_t *nav;
	uint8_t has_goal;
	/* wheel speed commands (motion) */
	int16_t wheel_l_mm_s, wheel_r_mm_s;
	uint8_t no_echo_mask;     /* bit i: sensor i's reading is its maximum range (no echo) */
	const nav_sonar_t *fused; /* what the navigation sees (r=), sonar and infrared fused */
	const ir_bank_t *ir;      /* the infrared rangers; NULL when none are fitted */
} telemetry_frame_t;

/* Formats one line with "\r\n" into buf (NUL-terminated). Returns its length, or 0 when it
 * does not fit in size (then send nothing: a cut line would mislead). */
uint8_t telemetry_format(char *buf, uint8_t size, const telemetry_frame_t *f);

/* The same line appended to t (e.g. straight in the UART's ring, uart_text_begin()): returns
 * the text's length with "\r\n", or 0 when it was cut. */
uint8_t telemetry_put(link_text_t *t, const telemetry_frame_t *f);

/* The frame's second line when infrared rangers are fitted (f->ir not NULL), sent after
 * the first as soon as it fits:
 *   ir   the rangers' ranges, cm, right to left, integers; "n" nearer than 10 cm, "-"
 *        nothing within 80 cm, "x" faulty (unplugged, stuck, no reading yet)
 *   r    the five ranges the navigation uses, sonar and infrared fused (fusion.h), as s=;
 *        "x" a faulty cone with no infrared return in it
 *   ir=40,-,x r=-,120,40,-,-
 * At most TELEMETRY_RANGES_WORST_LEN characters with "\r\n". Returns the text's length, or
 * 0 when it was cut or no rangers are fitted. */
#define TELEMETRY_RANGES_WORST_LEN 35
uint8_t telemetry_put_ranges(link_text_t *t, const telemetry_frame_t *f);

/* Plot mode (`telemetry HZ plot`): the same values as Teleplot-style lines ">name:value"
 * (the VS Code Teleplot extension and other serial plotters read them directly), in two
 * parts that each fit beside the widest reply in the TX ring (at most
 * TELEMETRY_PLOT_WORST_LEN characters each with their line ends):
 *   part 0   >t:MS|np  >x  >y  >h  >wl  >wr  >gd (with a goal)  >st:STATE|t
 *   part 1   >s0 .. >s4 (working sensors with an echo)  >ir0 .. (infrared rangers with a
 *            range, when fitted)  >d  >a  >th (with a P)  >hc
 * Units as in the key=value line (cm, degrees, cm/s, one decimal; sonar and infrared whole
 * cm). Returns the text's length, or 0 when it was cut. */
#define TELEMETRY_PLOT_WORST_LEN 119
uint8_t telemetry_put_plot(link_text_t *t, const telemetry_frame_t *f, uint8_t part);

/* Formats an event line "ev=STATE t=MS why=XXXX\r\n", to send when the navigation state
 * changes to reached, blocked, fault or unreachable. Returns its length, or 0 when it does
 * not fit. */
uint8_t telemetry_format_event(char *buf, uint8_t size, uint32_t t_ms, uint8_t state, uint16_t why);

/* The same line appended to t; returns the text's length, or 0 when it was cut. */
uint8_t telemetry_put_event(link_text_t *t, uint32_t t_ms, uint8_t state, uint16_t why);

#endif
