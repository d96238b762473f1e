/*
 * fw_mailbox: the test firmware's half of the mailbox handshake with its simavr harness
 * (test/sim/fuzzy_avr, test/sim/nav_avr), on two pins of port G (AVR only):
 *   PG0 high: "give me the next request": on that edge the harness fills the mailbox
 *             (volatile variables in SRAM, found by their symbols) or sets the done flag;
 *   PG0 low:  "the answer is in the mailbox";
 *   PG1 high .. low: brackets the code measured, for the harness's cycle count
 *             (harness.h, harness_bracket_edge()). The first bracket is empty: its cycles
 *             are the pin writes' own, taken off every later bracket.
 * The harness acts inside the pin write, so the request is there when the write returns.
 *
 *     fw_mailbox_init();
 *     ... set up ...
 *     fw_mailbox_calibrate();
 *     while (!fw_mailbox_next(&mb_done)) {
 *         ... read the request ...
 *         fw_mailbox_bracket_open(); measured(); fw_mailbox_bracket_close();
 *         ... write the answer ...
 *         fw_mailbox_answered();
 *     }
 */
#ifndef FW_MAILBOX_H
#define FW_MAILBOX_H

#include <avr/io.h>
#include <stdint.h>

/* PG0 and PG1 as outputs, both low. */
static inline void fw_mailbox_init(void)
{
	DDRG = (1 << PG0) | (1 << PG1);
}

/* Starts the measured code (PG1 high). */
static inline void fw_mailbox_bracket_open(void)
{
	PORTG |= (1 << PG1);
}

/* Ends the measured code (PG1 low). */
static inline void fw_mailbox_bracket_close(void)
{
	PORTG &= (uint8_t) ~(1 << PG1);
}

/* The empty bracket, once before the first request: the bracket's own cost. */
static inline void fw_mailbox_calibrate(void)
{
	fw_mailbox_bracket_open();
	fw_mailbox_bracket_close();
}

/* Asks for the next request (PG0 high). Returns the done flag: nonzero when the harness has
 * no more requests and set it instead. */
static inline uint8_t fw_mailbox_next(volatile uint8_t *done)
{
	PORTG |= (1 << PG0);
	return *done;
}

/* Tells the harness the answer is in the mailbox (PG0 low). */
static inline void fw_mailbox_answered(void)
{
	PORTG &= (uint8_t) ~(1 << PG0);
}

#endif
