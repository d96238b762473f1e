/*
 * eeprom_file: the simulated MCU's EEPROM kept in a file between runs (robotsim --eeprom),
 * and the Intel HEX EEPROM images that avrdude writes to a real one (make eeprom).
 *
 * A file holds either a raw image (exactly the EEPROM's size in bytes) or Intel HEX (its
 * first non-blank character is ':'; data records, an end record, extended address records
 * of 0 only), the format avrdude reads for `-U eeprom:w:FILE:i` and writes for `:r`. A
 * missing or empty file is an erased EEPROM (every byte 0xFF); cells a HEX file does not
 * name are erased too.
 */
#ifndef EEPROM_FILE_H
#define EEPROM_FILE_H

#include <stddef.h>
#include <stdint.h>

#include <sim_avr.h>

typedef enum { EEPROM_FILE_RAW = 0, EEPROM_FILE_HEX = 1 } eeprom_file_format_t;

/* Reads path into img (size bytes; erased first). *format is what the file holds (for a
 * missing or empty file: HEX when its name ends in .eep or .hex, else raw). Returns 0, or
 * -1 with a one-line message in err ("FILE:LINE: what is wrong" for HEX). */
int eeprom_file_load(const char *path, uint8_t *img, size_t size, eeprom_file_format_t *format,
                     char *err, size_t errlen);

/* Writes img[from..to) to path: raw (from must be 0, to the size) or Intel HEX with 16
 * bytes a record and an end record. Returns 0, or -1 with a message in err. */
int eeprom_file_save(const char *path, const uint8_t *img, size_t from, size_t to,
                     eeprom_file_format_t format, char *err, size_t errlen);

/* The simulated MCU's EEPROM (simavr's own array, which survives MCU resets) and its size;
 * NULL when the core has none. */
uint8_t *eeprom_file_mcu(avr_t *avr, size_t *size);

#endif
