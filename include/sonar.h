/*
 * sonar.h: the bank of five HC-SR04 rangers (docs/design.md §10), fired one at a time, their echoes
 * through a 74HC151 multiplexer into ICP3 (board.h).
 *
 * Two layers:
 *  - The core (src/sonar/sonar.c, portable, host-tested): conversion of echo widths to cm
 *    with temperature correction, the per-sensor median filter, the fault state machine,
 *    the firing order and the checks of a configuration. It takes raw results and times as
 *    arguments; it never touches hardware or reads a clock.
 *  - The driver (src/sonar/sonar_avr.c, AVR only): Timer3 ISRs run the slots (mux select,
 *    trigger pulse, echo capture, timeouts) and post one raw result per slot to a mailbox;
 *    sonar_poll(), called from the main loop, feeds them to the core.
 *
 * Use (main loop):
 *     clock_init(); sonar_init(NULL); sei();
 *     for (;;) {
 *         sonar_sleep_until_fresh();             // idle until a slot has finished
 *         uint8_t fresh = sonar_poll();          // bit i: sensor i has a new result
 *         const sonar_bank_t *b = sonar_bank();
 *         for (i = 0; i < ROBOT_SONAR_COUNT; i++)
 *             if (b->r[i].state == SONAR_STATE_OK)  use b->r[i].cm, age clock_ms() - b->r[i].t_ms
 *     }
 *
 * Formats
 *  - Ranges: uint16_t cm, rounded to nearest; valid readings are SONAR_MIN_CM..max_cm[i].
 *    A reading is the median of the echoes among the last filter_len results; a window
 *    without any echo reads "no echo" (sonar_bank_t.no_echo; cm is then how far it
 *    listened, max_cm[i] or a little less, see sonar_bank_feed()). No echo is not free
 *    space: open space, a smooth wall met at a grazing angle, a target closer than the
 *    2 cm minimum and a lost ping all sound the same.
 *  - Times: uint32_t ms of clock_ms() (wraps after 49.7 days; subtract, never compare).
 *  - Echo widths: uint16_t Timer3 ticks of 1 / SONAR_TICKS_PER_US us (0.5 us).
 *  - Temperature: int16_t tenths of a degree Celsius (200 = 20.0 °C).
 *  - Sensor i: index 0..4 = bearing -60, -30, 0, +30, +60 degrees (robot.h), right to left.
 */
#ifndef SONAR_H
#define SONAR_H

#include <stdint.h>

#include "robot.h"
#include "sonar_config.h"

/* What went wrong with a configuration or a request (0 = accepted, nothing changed else). */
typedef enum {
	SONAR_OK = 0,
	/* order empty, too long, names a sensor >= ROBOT_SONAR_COUNT, or leaves one out */
	SONAR_ERR_ORDER = -1,
	SONAR_ERR_RANGE = -2, /* a max range outside SONAR_MIN_CM+1 .. SONAR_MAX_CM_LIMIT */
	/* a slot outside SONAR_SLOT_US_MIN..LIMIT, or too short for its sensor's max-range echo
	 * (SONAR_SLOT_NEED_US) */
	SONAR_ERR_SLOT = -3,
	/* the order fires a sensor again sooner than SONAR_REVISIT_MIN_US after its previous trigger */
	SONAR_ERR_REVISIT = -4,
	SONAR_ERR_TIMING = -5, /* trigger not 10..100 us, or rise timeout out of range */
	/* filter length not 1, 3 or 5, or above SONAR_FILTER_LEN (the windows' size) */
	SONAR_ERR_FILTER = -6,
	SONAR_ERR_TEMPERATURE = -7 /* outside SONAR_TEMP_MIN_DC..SONAR_TEMP_MAX_DC */
} sonar_err_t;

/* A sensor's state, as navigation should read it. */
typedef enum {
	SONAR_STATE_NO_DATA = 0, /* no reading yet: its median window is still filling */
	SONAR_STATE_OK = 1,      /* cm is a filtered reading of a working sensor */
	SONAR_STATE_DEAD = 2,    /* the echo never rose after a trigger: disconnected or dead */
	SONAR_STATE_STUCK = 3    /* the echo was already high when the sensor was due */
} sonar_state_t;

/* What one slot found (the ISRs' raw result). */
typedef enum {
	SONAR_RAW_ECHO = 0, /* echo rose and fell: ticks = its width */
	/* echo rose and was still high at the end of the window: nothing within range; ticks = the
	 * window listened */
	SONAR_RAW_NO_ECHO = 1,
	SONAR_RAW_DEAD = 2, /* no rise within the rise timeout (ticks = 0) */
	SONAR_RAW_STUCK = 3 /* echo high when due; not triggered (ticks = 0) */
} sonar_raw_kind_t;

/* One raw result, as the driver hands it to the core (its ISRs post it packed in 5 bytes:
 * sonar_avr.c). */
typedef struct {
	uint32_t t_ms;  /* clock_ms() at the start of the slot (the ping) */
	uint16_t ticks; /* see sonar_raw_kind_t */
	uint8_t sensor; /* 0..ROBOT_SONAR_COUNT-1 */
	uint8_t pos;    /* position of the slot in the firing order */
	uint8_t kind;   /* sonar_raw_kind_t */
} sonar_raw_t;

/* A configuration. sonar_params_default() fills it from sonar_config.h. */
typedef struct {
	uint16_t max_cm[ROBOT_SONAR_COUNT];  /* max range per sensor, cm */
	uint16_t slot_us[ROBOT_SONAR_COUNT]; /* slot per sensor, us */
	uint8_t order[SONAR_ORDER_MAX];      /* firing order (sensor indices) */
	uint8_t order_len;
	uint8_t trig_us;          /* trigger pulse, us */
	uint16_t rise_timeout_us; /* trigger to echo rise, us */
	uint8_t filter_len;       /* median window: 1, 3 or 5, at most SONAR_FILTER_LEN */
	int16_t temperature_dC;   /* air temperature at start, 0.1 °C */
} sonar_params_t;

/* What navigation reads for one sensor (8 bytes on the AVR). */
typedef struct {
	/* median of the last filter_len readings, cm. Meaningful when state == SONAR_STATE_OK; in a
	 * fault state it keeps the last good value (0 if none) while t_ms ages. */
	uint16_t cm;
	uint8_t state; /* sonar_state_t */
	uint8_t last;  /* sonar_raw_kind_t of the sensor's latest result */
	uint32_t t_ms; /* ping time of the newest reading in cm's window */
} sonar_reading_t;

/* The bank: published readings, counters, and the core's private state (filter windows,
 * derived timing). Only the core writes it; on the AVR it lives in main-loop context. */
typedef struct {
	/* ---- published ---- */
	sonar_reading_t r[ROBOT_SONAR_COUNT];
	uint16_t raw_cm[ROBOT_SONAR_COUNT]; /* latest conversion before filtering (telemetry) */
	uint16_t faults[ROBOT_SONAR_COUNT]; /* DEAD and STUCK results since init (saturating) */
	uint16_t scans;                     /* completed passes of the firing order (wraps) */
	uint8_t updated;                    /* bit i: sensor i had a result in the last poll */
	uint8_t no_echo;                    /* bit i: r[i] is "no echo" (its window held none) */
	/* echoes shorter than SONAR_MIN_CM, read as that (saturating) */
	uint16_t too_close;
	/* ---- configuration, as accepted ---- */
	sonar_params_t p;
	/* ---- derived (core private; the driver's ISRs read echo_ticks) ---- */
	uint32_t cm_q22;                        /* cm per tick, Q22, at the current temperature */
	uint16_t echo_ticks[ROBOT_SONAR_COUNT]; /* echo window: max_cm + 0.5 cm, ticks */
	/* ---- filter windows (core private) ---- */
	uint16_t win[ROBOT_SONAR_COUNT][SONAR_FILTER_LEN];
	uint8_t win_n[ROBOT_SONAR_COUNT]; /* good readings since init or the last fault */
	uint8_t win_head[ROBOT_SONAR_COUNT];
} sonar_bank_t;

/* Timer3 ticks of a time in us: the driver's slot, trigger, rise-timeout and guard times are
 * the configuration's microseconds converted by this (a shift), not stored twice. */
#define SONAR_US_TO_TICKS(us) ((uint16_t)((us) * (uint16_t)SONAR_TICKS_PER_US))

/* ==== Core (portable) ================================================================ */

/* Fills p with the defaults of sonar_config.h. */
void sonar_params_default(sonar_params_t *p);

/* Checks p and sets up b for it (no readings, every sensor NO_DATA). Returns SONAR_OK, or
 * the first sonar_err_t that applies; b is then unusable. */
sonar_err_t sonar_bank_init(sonar_bank_t *b, const sonar_params_t *p);

/* Sets the air temperature used for conversion and the echo windows; returns SONAR_OK or
 * SONAR_ERR_TEMPERATURE (nothing changed). Readings already in the windows keep their
 * conversion. */
sonar_err_t sonar_bank_set_temperature(sonar_bank_t *b, int16_t temperature_dC);

/* Applies one raw result to sensor r->sensor: converts (ECHO: rounded, under SONAR_MIN_CM
 * read as SONAR_MIN_CM; NO_ECHO: the window's range rounded down, at most max_cm, since a
 * window cut short by a late rise listened less far), filters (the median of the echoes in
 * the window, sonar.c), runs the fault state machine, and counts a scan when r->pos is the
 * order's last slot. A DEAD or STUCK result sets that state at once and empties the window;
 * the sensor is OK again after filter_len good results (echoes or not) in a row. Returns
 * the sensor's bit (1 << sensor), or 0 for a result naming no sensor. */
uint8_t sonar_bank_feed(sonar_bank_t *b, const sonar_raw_t *r);

/* The conversion factor (cm per tick, Q22) and the echo windows (ticks) at temperature
 * temperature_dC for b's ranges, without changing b: sonar_bank_set_temperature() is this
 * and the assignment (the driver assigns with interrupts off). SONAR_OK or
 * SONAR_ERR_TEMPERATURE (nothing written). */
sonar_err_t sonar_bank_timing(const sonar_bank_t *b, int16_t temperature_dC, uint32_t *cm_q22,
                              uint16_t echo_ticks[ROBOT_SONAR_COUNT]);

/* Range in cm, rounded to nearest, of an echo `ticks` wide at b's temperature (at most 625:
 * 65535 ticks at 85 °C). */
uint16_t sonar_cm_from_ticks(const sonar_bank_t *b, uint16_t ticks);

/* Milliseconds since sensor i's reading was pinged (now_ms - r[i].t_ms); UINT32_MAX when it
 * has none yet or i is out of range. */
uint32_t sonar_age_ms(const sonar_bank_t *b, uint8_t i, uint32_t now_ms);

/* Time of one full pass of the firing order, us. */
uint32_t sonar_scan_us(const sonar_bank_t *b);

/* Sensor i's k-th newest reading in its filter window (k = 0: the newest), cm, before the
 * median (no echo: the range it listened to), or 0 when the window holds fewer than k + 1
 * readings since the sensor's last fault. The readings are of consecutive pings of a
 * working sensor (an echo under SONAR_MIN_CM reads SONAR_MIN_CM: something at the sensor). */
uint16_t sonar_recent_cm(const sonar_bank_t *b, uint8_t i, uint8_t k);

/* Median of n values (n = 1..SONAR_FILTER_MAX, odd; even n gives the lower middle, the
 * nearer obstacle). Exposed for tests. */
uint16_t sonar_median(const uint16_t *v, uint8_t n);

/* ==== Driver (AVR only: src/sonar/sonar_avr.c) ======================================== */

/* Configures PA0-4 (triggers), PC0-2 (mux select), PE7 (echo, no pull-up) and Timer3, and
 * starts the slots; p = NULL for the defaults. Needs clock_init() and sei(). Returns the
 * sonar_bank_init() verdict; on an error nothing is started. Timer3 is the sonar's alone. */
sonar_err_t sonar_init(const sonar_params_t *p);

/* Stops the slots (triggers low, Timer3 interrupts off); results already posted stay
 * in the mailbox for sonar_poll(). */
void sonar_stop(void);

/* Feeds every result posted since the last call to the core (at most SONAR_MAILBOX_LEN,
 * each a few hundred cycles) and returns the bitmask of sensors updated (also in
 * sonar_bank()->updated). Call at least every SONAR_MAILBOX_LEN slots, else results are
 * lost (counted: sonar_lost()); a result is posted with a 16-bit ping time, which must be
 * polled within 65 s to be dated right (the main loop polls every few ms). */
uint8_t sonar_poll(void);

/* The bank that sonar_poll() keeps; valid after sonar_init(), read it between polls. */
const sonar_bank_t *sonar_bank(void);

/* Results the mailbox had no room for, and slots that started late (should stay 0), since
 * sonar_init() (saturating; the driver's counters, read with interrupts briefly off). */
uint16_t sonar_lost(void);
uint16_t sonar_late(void);

/* Non-zero when results wait for sonar_poll(). */
uint8_t sonar_fresh(void);

/* Sleeps (idle mode, so timers, the link and other interrupts keep running) until a result
 * waits for sonar_poll(); returns at once when one does or the sonar is stopped. Returns
 * with interrupts enabled, within one slot while running. */
void sonar_sleep_until_fresh(void);

/* sonar_bank_set_temperature() for the running bank; the next slot uses it. */
sonar_err_t sonar_set_temperature_dC(int16_t temperature_dC);

#endif
