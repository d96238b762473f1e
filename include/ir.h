/*
 * ir.h: the infrared rangers (Sharp GP2Y0A21YK0F class, 10-80 cm) on the ATmega128's ADC.
 *
 * Two layers, as for the sonar:
 *  - The core (src/ir/ir.c, portable, host-tested): the voltage-to-distance curve with a
 *    per-part calibration, the median filter against the part's output spikes, the
 *    fold-back latch below 10 cm, and the faults (not fitted, unplugged, stuck).
 *  - The driver (src/ir/ir_avr.c, AVR only): one burst of conversions (one per ranger) at a
 *    time, started by ir_start() and chained by the ADC interrupt; each conversion's code is
 *    stored straight in the core's filter window (ir_bank_store).
 *
 * Use (main loop, once per control step):
 *     ir_poll(heading_cdeg, hints);          // the last burst's samples -> b->s[k].cm
 *     ... use ir_bank()->s[k].cm ...
 *     ir_start();                            // samples for the next step
 *
 * Formats
 *  - ADC codes: uint8_t, 10 mV each (2.56 V internal reference, 8 bits; ir_config.h).
 *  - Ranges (ir_sensor_t.cm): uint8_t cm from the sensor on the rim: IR_CM_UNUSABLE (0: no
 *    reading, faulty, or no rangers fitted), IR_NEAR_CM (something nearer than IR_MIN_CM),
 *    IR_MIN_CM..IR_MAX_CM, or IR_CM_FAR (nothing within IR_MAX_CM).
 *  - Headings: int16_t cdeg, any value (the odometry's); kept as 1/256 turns inside.
 *  - Ranger k: index 0..IR_COUNT-1 at bearing IR_BEARINGS_DEG[k], right to left, on ADC
 *    channel PIN_IR_ADC_CH0 + k.
 */
#ifndef IR_H
#define IR_H

#include <stdint.h>

#include "ir_config.h"

#define IR_FILTER_LEN  3 /* samples in each median window */
#define IR_CM_UNUSABLE 0u
#define IR_CM_FAR      255u

/* A ranger's state (ir_sensor_t.state). */
enum {
	IR_STATE_NO_DATA = 0,   /* window not full yet, or no rangers fitted */
	IR_STATE_OK = 1,        /* cm is a reading */
	IR_STATE_UNPLUGGED = 2, /* the input reads below any output of the part */
	IR_STATE_STUCK = 3      /* the output did not change while the robot turned 90° */
};

/* Whether rangers are fitted (ir_bank_t.verdict), decided once the windows are full: a
 * bank whose every input reads below IR_FLOOR_CODE has none (the robot then works as a
 * sonar-only robot and reports no fault); otherwise each input that reads so is a ranger
 * unplugged. */
enum { IR_BANK_WAIT = 0, IR_BANK_ABSENT = 1, IR_BANK_PRESENT = 2 };

/* One ranger: 5 bytes. */
typedef struct {
	uint8_t state : 2; /* IR_STATE_* */
	uint8_t fold : 3;  /* fold-back latch: 0 off, 1 set, +1 per sweep point since */
	uint8_t still : 3; /* sweep points in a row without a change (stuck check) */
	uint8_t cm;        /* the published range (see the formats above) */
	uint8_t ref;       /* median code at the last sweep point */
	uint8_t cal_v80;   /* calibration: this part's code at 80 cm ... */
	uint8_t cal_gain;  /* ... and its gain against the typical curve, Q7 */
} ir_sensor_t;

/* The bank: filter windows (written by the driver), rangers, and the bank's own state. */
typedef struct {
	/* raw codes, the driver's ring */
	volatile uint8_t win[IR_COUNT][IR_FILTER_LEN];
	volatile uint8_t fill; /* driver: IR_FILL_SLOT, _NEW, _BUSY, _FULL */
	uint8_t verdict;       /* IR_BANK_* */
	uint8_t sweep_ref;     /* heading (1/256 turn) at the last sweep point */
	ir_sensor_t s[IR_COUNT];
} ir_bank_t;

#define IR_FILL_SLOT 0x03u /* the window slot the next burst fills */
#define IR_FILL_NEW  0x10u /* a burst has ended since the driver last took it */
#define IR_FILL_BUSY 0x40u /* the driver's: a burst is running */
#define IR_FILL_FULL 0x80u /* every window holds IR_FILTER_LEN samples */

/* The robot's one bank (the driver's, and where the settings keep the rangers'
 * calibration; the simulator finds it by this name: a firmware with it has the rangers). */
extern ir_bank_t ir_rangers;

/* ==== Core (portable) ================================================================== */

/* Empties b: no samples, verdict IR_BANK_WAIT, every ranger IR_STATE_NO_DATA with the
 * typical part's calibration. */
void ir_bank_init(ir_bank_t *b);

/* Stores ranger k's sample (the driver's ADC interrupt, or a test) in the current window
 * slot. */
static inline void ir_bank_store(ir_bank_t *b, uint8_t k, uint8_t code)
{
	b->win[k][b->fill & IR_FILL_SLOT] = code;
}

/* Ends a burst (every ranger stored once): the next samples go to the next slot. */
static inline void ir_bank_burst_done(ir_bank_t *b)
{
	uint8_t f = b->fill;
	uint8_t slot = (uint8_t)((f & IR_FILL_SLOT) + 1u);
	if (slot >= IR_FILTER_LEN) {
		slot = 0;
		f |= IR_FILL_FULL;
	}
	f |= IR_FILL_NEW;
	b->fill = (uint8_t)((f & (uint8_t)~IR_FILL_SLOT) | slot);
}

/* The sonar's word on ranger k's direction (the hints of ir_bank_update(), fusion.h). */
#define IR_HINT_NEAR(k)  (1u << (k))    /* a sonar there reads nearer than IR_FOLD_SONAR_CM */
#define IR_HINT_CLEAR(k) (0x10u << (k)) /* every sonar there reads >= IR_FOLD_CLEAR_CM */

/* Once per control step, with the robot's heading (cdeg) and the sonar's hints
 * (IR_HINT_*): filters each window, judges the faults, applies the fold-back latch and
 * publishes s[k].cm. Bounded: a few hundred cycles per ranger on the AVR. */
void ir_bank_update(ir_bank_t *b, int16_t heading_cdeg, uint8_t hints);

/* Range (cm, as s[k].cm is coded, never IR_CM_UNUSABLE) of a code on the typical curve:
 * IR_NEAR_CM above the 10 cm code, IR_CM_FAR below the 80 cm code, else interpolated. */
uint8_t ir_cm_from_code(uint8_t code);

/* A part's code mapped onto the typical curve by its calibration (v80, gain Q7). */
uint8_t ir_code_calibrated(uint8_t code, uint8_t cal_v80, uint8_t cal_gain);

/* Sets ranger k's calibration: its code at 80 cm (IR_CAL_V80_MIN..MAX) and its gain Q7
 * (IR_CAL_GAIN_MIN..MAX). Returns 1, or 0 (nothing changed) for k or a value out of range. */
uint8_t ir_bank_calibrate(ir_bank_t *b, uint8_t k, uint8_t cal_v80, uint8_t cal_gain);

/* Calibrates ranger k from its current reading (the window's median) of a flat white target
 * at cm: at IR_MAX_CM that reading becomes its cal_v80 (the gain kept); at another distance
 * of the curve's table (IR_CURVE_CM) the gain follows from the reading there and cal_v80:
 * 128 x (typical code at cm - typical code at 80 cm) / (reading - cal_v80). Returns 1, or 0
 * with nothing changed for k or cm not so, a ranger without a reading (no data, faulty), or
 * a result outside the accepted calibration. */
uint8_t ir_bank_calibrate_at(ir_bank_t *b, uint8_t k, uint8_t cm);

/* Bit k: ranger k is latched near (fold-back). */
uint8_t ir_bank_latched(const ir_bank_t *b);

/* Bit k: ranger k is faulty (unplugged or stuck) in a bank with rangers fitted. */
uint8_t ir_bank_fault_mask(const ir_bank_t *b);

/* Ranger k's filtered raw code: the median of its window (0 before the first sample). */
uint8_t ir_bank_median(const ir_bank_t *b, uint8_t k);

/* Median of three codes. Exposed for tests. */
uint8_t ir_median3(uint8_t a, uint8_t b, uint8_t c);

/* ==== Driver (AVR only: src/ir/ir_avr.c) ================================================ */

/* Configures the ADC (internal 2.56 V reference, 8 bits, 125 kHz, interrupt) and the
 * rangers' pins (inputs without pull-ups), empties the bank. Needs sei() for the bursts. */
void ir_init(void);

/* Starts one burst (IR_COUNT conversions, about 0.1 ms each, chained by the interrupt)
 * when IR_SAMPLE_MS have passed since the last one began; does nothing while a burst is
 * running, too soon, or when no rangers are fitted. */
void ir_start(void);

/* ir_bank_update() on the driver's bank (see there), when a burst has ended since the last
 * call; else nothing. */
void ir_poll(int16_t heading_cdeg, uint8_t hints);

/* The bank that ir_poll() keeps; read it between polls. */
const ir_bank_t *ir_bank(void);

#endif
