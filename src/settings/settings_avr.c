/*
 * settings_avr.c: the EEPROM under settings.h (AVR only).
 *
 * A save writes one byte per main-loop pass, and only when the EEPROM is ready: an EEPROM
 * write takes 8.5 ms on the ATmega128, during which the CPU would otherwise wait (avr-libc's
 * eeprom_write_byte() first waits for the previous one). After a byte is started the EEPROM
 * ready interrupt is enabled; it fires once the write has finished and disables itself, so
 * "ready" is EERIE and EEWE (board.h: EEPROM_READY_IE, EEPROM_WRITING) both clear, and the interrupt also wakes a sleeping main loop.
 * A byte that already holds its value is not written (no wear, no wait), so a save of
 * unchanged settings costs little. ISR: one read-modify-write of EECR, about 10 cycles.
 */
#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>

#include "board.h"
#include "settings.h"

uint8_t settings_ee_read(uint16_t addr)
{
	return eeprom_read_byte((const uint8_t *)addr);
}

/* The EEPROM is ready (level-triggered: it would fire again at once, so it turns itself off). */
ISR(EEPROM_READY_vect)
{
	EEPROM_CONTROL &= (uint8_t) ~(1 << EEPROM_READY_IE);
}

uint8_t settings_poll(settings_t *s)
{
	if (s->save_pos == 0)
		return SETTINGS_POLL_IDLE;
	if (EEPROM_CONTROL & ((1 << EEPROM_READY_IE) | (1 << EEPROM_WRITING)))
		return SETTINGS_POLL_BUSY; /* the last byte is still being written */
	uint16_t addr;
	uint8_t value;
	uint8_t bank_writing = s->flags & SETTINGS_F_BANK;
	if (!settings_save_next(s, settings_ee_read, &addr, &value)) {
		/* The commit byte has been written: the new record must now be the newest. */
		uint16_t seq;
		int8_t newest = settings_newest(settings_ee_read, &seq);
		return newest == (int8_t)bank_writing ? SETTINGS_POLL_SAVED : SETTINGS_POLL_FAILED;
	}
	if (eeprom_read_byte((const uint8_t *)addr) != value) {
		eeprom_write_byte((uint8_t *)addr, value);
		EEPROM_CONTROL |= (uint8_t)(1 << EEPROM_READY_IE);
	}
	return SETTINGS_POLL_BUSY;
}
