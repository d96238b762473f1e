/*
 * settings.h: every run-time setting of the robot, its link name, unit and range, and the
 * one record that keeps them in EEPROM (portable core; the EEPROM driver is
 * src/settings/settings_avr.c). docs/settings.md describes the record for a reader.
 *
 * The settings live where they are used, never twice: the navigation parameters and the
 * sonar bearings in nav_t, the wheels, track, encoder, dead bands and feed-forwards in
 * motor_cal (motor.h), the infrared rangers' calibration in ir_rangers (ir.h), the
 * telemetry rate and the air temperature here. This module knows
 * where each one is, converts it to and from the link's units, checks it (its own range and
 * the rules between settings) and writes or reads the record.
 *
 * The record (docs/settings.md): two banks of SETTINGS_BANK_BYTES in EEPROM, each
 *     commit (SETTINGS_COMMIT when valid) | format | n | seq (2) | n fields of 2 bytes | CRC (2)
 * little-endian; the CRC (CRC-16/CCITT as avr-libc's _crc_ccitt_update, from 0xFFFF)
 * covers format .. the last field. Fields are the settings in table order (settings.c),
 * append-only: a newer firmware adds its settings at the end, so n is the record's version.
 * Loading takes the valid bank with the newer seq; fields beyond n keep their defaults (an
 * upgrade), fields beyond this firmware's own count are not read (an older firmware) but a
 * save copies them over, so that they survive a downgrade and an upgrade again. A save
 * writes the other bank, commit byte first cleared and set last, so a reset at any point
 * leaves the old record or the new one, never a mix. Nothing is ever held in RAM twice:
 * a save reads each value from where it lives at the moment its bytes go out, and no
 * setting may change until it ends (SETTINGS_ERR_BUSY).
 */
#ifndef SETTINGS_H
#define SETTINGS_H

#include <stdint.h>

#include "ir.h"
#include "link_text.h"
#include "nav.h"

/* 1 builds the test's "newer firmware": two settings more at the end of the record. */
#ifndef SETTINGS_TEST_NEWER
#define SETTINGS_TEST_NEWER 0
#endif

/* EEPROM layout (bytes). The first bank starts above address 0, which the AVR's address
 * register points at after a reset: the cell a garbled write would hit most likely. */
#define SETTINGS_BANK0      64u
#define SETTINGS_BANK_BYTES 128u
#define SETTINGS_BANKS      2u
#define SETTINGS_END        (SETTINGS_BANK0 + SETTINGS_BANKS * SETTINGS_BANK_BYTES)
#define SETTINGS_HEADER     5u /* commit, format, n, seq */
#define SETTINGS_FIELDS_MAX ((SETTINGS_BANK_BYTES - SETTINGS_HEADER - 2u) / 2u)
#define SETTINGS_COMMIT     0x5Au /* the commit byte of a complete record */
#define SETTINGS_FORMAT     1u    /* changes only if the layout above ever must */

/* The settings, in record order (never reorder, never reuse: append). */
enum {
	SET_VMAX,
	SET_VMIN,
	SET_RADIUS,
	SET_MARGIN,
	SET_SLOW,
	SET_STOP,
	SET_REFLEX,
	SET_KP,
	SET_WMAX,
	SET_TOL,
	SET_TELEMETRY,
	SET_TEMP,
	SET_WHEEL_L,
	SET_WHEEL_R,
	SET_TRACK,
	SET_COUNTS,
	SET_DEADBAND_L,
	SET_DEADBAND_R,
	SET_FF_L,
	SET_FF_R,
	SET_BEARING0,
	SET_BEARING4 = SET_BEARING0 + 4,
	/* each infrared ranger's calibration, ranger 0 .. */
	SET_IR0_V80,
	SET_IR0_GAIN,
	SET_IR_LAST = SET_IR0_V80 + 2 * IR_COUNT - 1,
	SET_SPIN, /* the odometry's turn-in-place correction (motor_cal.spin_q15) */
	SET_ARC,  /* the odometry's driven-curve correction (motor_cal.arc_q15) */
#if SETTINGS_TEST_NEWER
	/* A later firmware's settings, built only for the migration test (the Makefile's
	 * robot_settings_next.elf): two navigation parameters the link does not set today. */
	SET_STALE,
	SET_GOAL_SLOW,
#endif
	SETTINGS_COUNT
};

/* Why a change was refused (0 = done). cmd.c names them on the link. */
typedef enum {
	SETTINGS_OK = 0,
	SETTINGS_ERR_RANGE,      /* outside the setting's own range */
	SETTINGS_ERR_BAD_NUMBER, /* a fraction where a whole number is needed */
	SETTINGS_ERR_VMIN_VMAX,  /* vmin would exceed vmax */
	SETTINGS_ERR_STOP_SLOW,  /* stop would not be below slow */
	SETTINGS_ERR_BEARINGS,   /* bearings would not increase from sensor 0 to 4 */
	SETTINGS_ERR_ENCODER,    /* a wheel would travel more than 2.048 mm per count */
	SETTINGS_ERR_BUSY        /* a save or a motor calibration is under way */
} settings_err_t;

/* What the main loop must apply after a change (the rest applies itself). */
enum {
	SETTINGS_EFFECT_TELEMETRY = 1u << 0,  /* telemetry_hz changed */
	SETTINGS_EFFECT_TEMPERATURE = 1u << 1 /* temperature_dC changed: tell the sonar */
};

/* How the settings were found at boot (the banner's settings=). */
typedef enum {
	/* no valid record (blank, corrupt), or one whose values break the rules between settings:
	 * built-in values */
	SETTINGS_BOOT_DEFAULTS = 0,
	SETTINGS_BOOT_EEPROM, /* this firmware's record, every value used */
	/* a record of another version (fewer or more settings), or one with a value this firmware
	 * does not accept: the rest used, defaults for the others, until the next save */
	SETTINGS_BOOT_MIGRATED
} settings_boot_t;

/* Flags of settings_t.flags. */
enum {
	SETTINGS_F_BANK = 1u << 0,       /* save: the bank being written */
	SETTINGS_F_SOURCE = 1u << 1,     /* save: the other bank holds a valid record */
	SETTINGS_F_DROP_TAIL = 1u << 2,  /* after defaults: a save drops a newer firmware's fields */
	SETTINGS_F_CALIBRATING = 1u << 3 /* a motor calibration runs (set by the main loop) */
};

typedef struct {
	nav_t *nav;             /* where the navigation's settings live */
	uint8_t telemetry_hz;   /* telemetry lines per second, 0..TELEMETRY_MAX_HZ */
	int16_t temperature_dC; /* air temperature for the sonar, 0.1 degC */
	uint8_t flags;          /* SETTINGS_F_* */
	uint8_t save_pos;       /* save: position of the next byte + 1 (0: no save) */
	uint16_t save_crc;      /* save: the CRC so far */
} settings_t;

/* The robot's one instance. */
extern settings_t settings;

/* Reads one EEPROM byte (the AVR's eeprom_read_byte, or a test's array). */
typedef uint8_t (*settings_read_fn)(uint16_t addr);

/* Binds s to the navigation and sets every setting to its built-in value (nav must have
 * been nav_init()ed). Returns the effects to apply. */
uint8_t settings_init(settings_t *s, nav_t *nav);

/* Every setting to its built-in value, in RAM only (a save writes them); a save after this
 * drops fields a newer firmware left. SETTINGS_ERR_BUSY while a save or calibration runs.
 * Sets *effects. */
settings_err_t settings_defaults(settings_t *s, uint8_t *effects);

/* Reads the newest valid record through rd and applies it (see settings_boot_t); returns
 * how it went, sets *effects. Takes a few thousand cycles: for boot. */
settings_boot_t settings_load(settings_t *s, settings_read_fn rd, uint8_t *effects);

/* Name of a settings_boot_t: "defaults", "eeprom" or "migrated". */
const FLASH char *settings_boot_name(uint8_t boot);

/* The setting's link name (lower case). */
const FLASH char *settings_name(uint8_t id);

/* Appends the setting's link name. */
void settings_put_name(link_text_t *t, uint8_t id);

/* Appends its current value in the link's units (e.g. "25.0"). */
void settings_put_value(link_text_t *t, const settings_t *s, uint8_t id);

/* Sets setting id from a number in thousandths of its link unit (|milli| <= 10^7: 10000
 * units), after checking its range and the rules between settings; nothing changes when
 * refused. Sets *effects. */
settings_err_t settings_set_milli(settings_t *s, uint8_t id, int32_t milli, uint8_t *effects);

/* 1 while a save or a calibration runs (no setting may change). */
uint8_t settings_busy(const settings_t *s);

/* Starts a save (SETTINGS_ERR_BUSY if one runs, or a calibration): settings are busy from
 * now until it ends. Its bytes come from settings_save_next(). */
settings_err_t settings_save_start(settings_t *s);

/* The next byte of the save under way: 1 with *addr and *value to write (the caller
 * writes it, then calls again once the EEPROM is ready), 0 when the save has ended (or none
 * runs). The first call picks the bank: the one not holding the newest valid record, which
 * the new record follows with the next seq. */
uint8_t settings_save_next(settings_t *s, settings_read_fn rd, uint16_t *addr, uint8_t *value);

/* The bank (0, 1) holding the newest valid record and its seq; -1 when none is valid. */
int8_t settings_newest(settings_read_fn rd, uint16_t *seq);

/* One step of the record's CRC (avr-libc's _crc_ccitt_update; the same on the host). */
uint16_t settings_crc_update(uint16_t crc, uint8_t byte);

/* ==== EEPROM driver (AVR only: src/settings/settings_avr.c) ============================== */

/* What settings_poll() did. */
enum {
	SETTINGS_POLL_IDLE = 0, /* no save under way */
	SETTINGS_POLL_BUSY,     /* a save under way (a byte written, or the EEPROM still busy) */
	SETTINGS_POLL_SAVED,    /* the save has just ended and its record reads back */
	SETTINGS_POLL_FAILED    /* the save has ended but its record does not read back */
};

/* eeprom_read_byte() at addr (a settings_read_fn). Waits while a write is under way: call it
 * at boot, or when the EEPROM is idle. */
uint8_t settings_ee_read(uint16_t addr);

/* Drives a save from the main loop, never waiting: when the EEPROM has finished the last
 * byte (its ready interrupt says so), writes the next one (only if it differs) and
 * returns. Returns SETTINGS_POLL_*. */
uint8_t settings_poll(settings_t *s);

#endif
