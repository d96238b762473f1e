/*
 * link_rx.h: the command link's receive ring and its line discipline (portable). The
 * USART's receive interrupt is the producer (link_rx_put, link_rx_lost: inline, no calls);
 * the main loop is the consumer (link_rx_get and the rest, src/link/link_rx.c). On the host
 * the tests play both parts.
 *
 * What the reader gets, in the order the bytes arrived:
 *  - every byte the ring could hold, as it came (0xFE and 0xFF read as 0xFD: all three are
 *    bad bytes to the parser, and the two values mark the events below);
 *  - LINK_RX_LOST where input was lost: a byte the ring had no room for, a framing error,
 *    a byte the USART overran. The rest of that line is dropped up to its line end (or a
 *    pause of idle_ms, link_rx_idle()), and the whole stretch reads as one LINK_RX_LOST,
 *    which itself ends the line: the next line is clean. A truncated command never runs;
 *  - LINK_RX_STOP in place of a `stop` line that reached the receiver whole but could not
 *    be kept (the ring was full): it is still executed, in its place.
 * A stop line is recognised as its '\n' arrives, before it is stored: link_rx_take_stop()
 * tells the main loop at once (it stops the robot within one control step, however long
 * the answers in front of it take), and link_rx_stop_ahead() says that the reader has not
 * reached it yet, so that no `go` read before it starts the robot in between. A stop line
 * is what the parser executes as `stop`: blanks around the word, any case, '\r' anywhere,
 * at most CMD_LINE_MAX characters.
 *
 * Ownership: head, match and len are the producer's; tail and idle_since the consumer's;
 * flags, stop_at and lost are written by the producer, and by the consumer only with the
 * producer excluded (the AVR driver turns interrupts off around the consumer calls that
 * write: link_rx_get, link_rx_take_stop, link_rx_idle; the others only read). Indices are
 * single bytes, so that a read of one is atomic. The object is
 * not volatile: the producer, an interrupt that nothing preempts, works on it as plain
 * memory; the consumer reads and writes it through volatile pointers.
 */
#ifndef LINK_RX_H
#define LINK_RX_H

#include <stdint.h>

#include "compiler.h"
#include "fixmath.h"
#include "link_config.h"

#define LINK_RX_NONE           (-1) /* nothing to read */
#define LINK_RX_LOST           (-2) /* input lost here, up to a line end: refuse the line so far */
#define LINK_RX_STOP           (-3) /* a stop line that was not kept: drop the line so far, stop */

/* Ring slot values of the two events; received bytes with these values are kept as
 * LINK_RX_BAD. */
#define LINK_RX_CODE_LOST      0xFFu
#define LINK_RX_CODE_STOP      0xFEu
#define LINK_RX_BAD            0xFDu

/* flags */
#define LINK_RX_F_SKIP         0x01u /* dropping the rest of a damaged line */
#define LINK_RX_F_LOST_PENDING 0x02u /* a LOST to store before the next byte */
#define LINK_RX_F_STOP_PENDING 0x04u /* a STOP to store before the next byte (after a LOST) */
#define LINK_RX_F_STOP_AHEAD   0x08u /* the ring holds a stop line or STOP ending at stop_at */
#define LINK_RX_F_STOP_SEEN    0x10u /* a stop line arrived (link_rx_take_stop clears it) */
#define LINK_RX_F_ACTIVE       0x20u /* a byte arrived (link_rx_idle clears it) */

/* Stop matcher phases: blanks so far, then "s", "st", "sto", "stop" (and blanks). */
#define LINK_RX_MATCH_STOP     4u
#define LINK_RX_MATCH_FAIL     5u

#define LINK_RX_MASK           ((uint8_t)(UART_RX_SIZE - 1))

typedef struct {
	uint8_t buf[UART_RX_SIZE];
	uint8_t head, tail;
	uint8_t flags;      /* LINK_RX_F_* */
	uint8_t match;      /* stop matcher phase of the line being received */
	uint8_t len;        /* its characters so far, '\r' not counted (saturates) */
	uint8_t stop_at;    /* ring index just after the latest stop line or STOP */
	uint8_t idle_since; /* consumer: ms tick of the last activity seen (link_rx_idle) */
	uint16_t lost;      /* bytes received and not delivered as themselves (saturates) */
} link_rx_t;

/* Empties the ring: nothing pending, no stop seen. */
void link_rx_init(volatile link_rx_t *rx);

/* Producer: input was lost before the next byte (an overrun), or the byte itself (a
 * framing error; then do not put it): the line being received is damaged. */
static ALWAYS_INLINE void link_rx_lost(link_rx_t *rx)
{
	rx->flags |= LINK_RX_F_SKIP | LINK_RX_F_ACTIVE;
	rx->match = LINK_RX_MATCH_FAIL;
	rx->lost = fx_sat_inc_u16(rx->lost);
}

/* The stop matcher: the phase after character b (not '\n', not '\r'). */
static ALWAYS_INLINE uint8_t link_rx_match(uint8_t m, uint8_t b)
{
	if (b == ' ' || b == '\t')
		return (m == 0 || m == LINK_RX_MATCH_STOP) ? m : LINK_RX_MATCH_FAIL;
	uint8_t want;
	switch (m) {
	case 0:
		want = 's';
		break;
	case 1:
		want = 't';
		break;
	case 2:
		want = 'o';
		break;
	case 3:
		want = 'p';
		break;
	default:
		return LINK_RX_MATCH_FAIL;
	}
	/* b | 0x20 folds only the upper-case letter onto the lower-case one. */
	return (uint8_t)(b | 0x20u) == want ? (uint8_t)(m + 1u) : LINK_RX_MATCH_FAIL;
}

/* Producer: one received byte. Bounded: no loop, no call. */
static ALWAYS_INLINE void link_rx_put(link_rx_t *rx, uint8_t b)
{
	uint8_t flags = (uint8_t)(rx->flags | LINK_RX_F_ACTIVE);
	uint8_t match = rx->match, stop = 0;
	if (b == '\n') {
		stop = (match == LINK_RX_MATCH_STOP && rx->len <= CMD_LINE_MAX);
		rx->match = 0;
		rx->len = 0;
	} else if (b != '\r') {
		uint8_t len = rx->len;
		if (len != 0xFFu)
			rx->len = (uint8_t)(len + 1u);
		rx->match = link_rx_match(match, b);
	}
	uint8_t pend = (uint8_t)(stop ? LINK_RX_F_STOP_PENDING : LINK_RX_F_LOST_PENDING);
	if (stop)
		flags |= LINK_RX_F_STOP_SEEN;
	uint8_t head = rx->head;
	/* Room for the pending events and b, or b is lost too. */
	uint8_t need = 1;
	if (flags & LINK_RX_F_LOST_PENDING)
		need++;
	if (flags & LINK_RX_F_STOP_PENDING)
		need++;
	uint8_t room = (uint8_t)((uint8_t)(rx->tail - head - 1u) & LINK_RX_MASK);
	if ((flags & LINK_RX_F_SKIP) || room < need) {
		rx->lost = fx_sat_inc_u16(rx->lost);
		/* The stretch ends with its line: its events wait for room. */
		flags = (b == '\n') ? (uint8_t)((flags & ~LINK_RX_F_SKIP) | pend)
		                    : (uint8_t)(flags | LINK_RX_F_SKIP);
		rx->flags = flags;
		return;
	}
	if (flags & LINK_RX_F_LOST_PENDING) {
		rx->buf[head] = LINK_RX_CODE_LOST;
		head = (uint8_t)((head + 1u) & LINK_RX_MASK);
	}
	if (flags & LINK_RX_F_STOP_PENDING) {
		rx->buf[head] = LINK_RX_CODE_STOP;
		head = (uint8_t)((head + 1u) & LINK_RX_MASK);
		rx->stop_at = head;
		flags |= LINK_RX_F_STOP_AHEAD;
	}
	rx->buf[head] = b >= LINK_RX_CODE_STOP ? LINK_RX_BAD : b;
	head = (uint8_t)((head + 1u) & LINK_RX_MASK);
	if (stop) {
		rx->stop_at = head;
		flags |= LINK_RX_F_STOP_AHEAD;
	}
	rx->head = head;
	rx->flags = (uint8_t)(flags & ~(LINK_RX_F_LOST_PENDING | LINK_RX_F_STOP_PENDING));
}

/* Consumer: what link_rx_get() would return next (a byte 0..255, LINK_RX_LOST,
 * LINK_RX_STOP or LINK_RX_NONE), without taking it. Safe with the producer running: once
 * it returns an event, link_rx_get() returns the same one. */
int16_t link_rx_peek(const volatile link_rx_t *rx);

/* Consumer: takes what link_rx_peek() shows. Producer excluded. */
int16_t link_rx_get(volatile link_rx_t *rx);

/* Consumer: 1 when link_rx_get() has something to return. A few byte reads, no call: the
 * main loop asks before every sleep. */
static inline uint8_t link_rx_pending(const volatile link_rx_t *rx)
{
	if (rx->tail != rx->head)
		return 1;
	uint8_t f = rx->flags & (LINK_RX_F_SKIP | LINK_RX_F_LOST_PENDING | LINK_RX_F_STOP_PENDING);
	return f && !(f & LINK_RX_F_SKIP);
}

/* Consumer: 1 once after a stop line arrived (one or more), then 0 until the next.
 * Producer excluded. */
uint8_t link_rx_take_stop(volatile link_rx_t *rx);

/* Consumer: 1 while a stop line that arrived is not yet read (link_rx_get). */
static inline uint8_t link_rx_stop_ahead(const volatile link_rx_t *rx)
{
	return (rx->flags & (LINK_RX_F_STOP_AHEAD | LINK_RX_F_STOP_PENDING)) != 0;
}

/* Consumer, called often (at least every few ms) with the low byte of a millisecond
 * clock: a damaged line that received nothing for idle_ms (1..255) ends there, as if its
 * line end had come. Producer excluded, but only needed when link_rx_idle_due(). */
void link_rx_idle(volatile link_rx_t *rx, uint8_t now_ms8, uint8_t idle_ms);

/* Consumer: 1 when link_rx_idle() or link_rx_take_stop() has something to do (a byte came,
 * a damaged line is open, a stop arrived): one byte read. */
static inline uint8_t link_rx_idle_due(const volatile link_rx_t *rx)
{
	return (rx->flags & (LINK_RX_F_ACTIVE | LINK_RX_F_SKIP | LINK_RX_F_STOP_SEEN)) != 0;
}

#endif
