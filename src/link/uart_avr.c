/*
 * uart_avr.c: the command link's USART, interrupt driven (see uart.h).
 *
 * Lost input is marked where it happened: a byte the RX interrupt cannot store (ring full,
 * framing error) or one the USART dropped before it (data overrun) sets rx_gap, and the
 * next byte stored carries a mark (one bit per ring slot, rx_marks). uart_getc() returns
 * UART_LOST before a marked byte, so every gap is reported at its place in the stream, and
 * the parser refuses any line with a gap in it: a truncated command never runs.
 *
 * Ownership: rx_head, rx_gap, rx_marks and rx_lost_count are written by the RX interrupt
 * (which writes only the free slot's mark), rx_tail and gap_reported by the main loop;
 * tx_head by the main loop, tx_tail by the UDRE interrupt. Indices are single bytes, so each
 * read or write of one is atomic; the 16-bit counter and the UCSR1B read-modify-write are
 * done with interrupts off.
 *
 * Time budget (avr-gcc 5.4 -Os, counted from the listing, entry, prologue and reti
 * included): RX interrupt about 95 cycles (6 µs) for a byte stored, UDRE interrupt about 60
 * cycles (4 µs); at 38400 baud each runs at most every 260 µs: 4 % of the CPU together, at
 * most, while the link is saturated both ways. No calls in either (a call would make the
 * prologue save every call-clobbered register).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "flash.h"
#include "pins_avr.h"
#include "uart.h"

/* The registers are USART1's by name: pasting LINK_USART_NUM onto avr-libc's bit names
 * does not work (several of them, e.g. RXCIE and UCSZ1, are macros themselves). */
#if LINK_USART_NUM != 1
#error "uart_avr.c drives USART1: update it together with pins.h's LINK_USART_NUM"
#endif

/* The receive pin gets the pull-up, so that an unconnected link idles high instead of
 * receiving noise. USART1's pins are fixed by the chip: RXD1 = PD2 (pins.h's table). */
#ifndef PIN_LINK_RX_PORT
#define PIN_LINK_RX_PORT D
#define PIN_LINK_RX_BIT  2
#endif

/* Normal speed (U2X = 0), UBRR rounded to nearest; refuse more than 2 % baud error. */
#define LINK_UBRR ((F_CPU + 8UL * LINK_BAUD) / (16UL * LINK_BAUD) - 1UL)
#define LINK_BAUD_REAL (F_CPU / (16UL * (LINK_UBRR + 1UL)))
#if LINK_BAUD_REAL * 50UL > LINK_BAUD * 51UL || LINK_BAUD_REAL * 50UL < LINK_BAUD * 49UL
#error "uart_avr.c: LINK_BAUD cannot be made within 2 % from this F_CPU"
#endif

#define RX_MASK ((uint8_t)(UART_RX_SIZE - 1))

static volatile uint8_t rx_buf[UART_RX_SIZE];
static volatile uint8_t rx_marks[UART_RX_SIZE / 8]; /* bit: input was lost before this slot */
static volatile uint8_t rx_head, rx_tail;
static volatile uint8_t rx_gap;          /* input lost since the last byte stored */
static volatile uint16_t rx_lost_count;
static uint8_t gap_reported;             /* UART_LOST returned for the slot at rx_tail */

static const FLASH uint8_t bit_mask[8] = { 1, 2, 4, 8, 16, 32, 64, 128 };

/* Not volatile: the main loop fills bytes beyond tx_head, then publishes them by moving
 * tx_head after a compiler barrier (tx_commit); the ISR reads only below tx_head. */
static char tx_buf[UART_TX_SIZE];
static volatile uint8_t tx_head, tx_tail; /* wrap at 256 by themselves */
static uint16_t tx_drop_count;

void uart_init(void)
{
	PORT_REG(PIN_LINK_RX_PORT) |= (uint8_t)(1u << PIN_LINK_RX_BIT);
	UBRR1H = (uint8_t)(LINK_UBRR >> 8);
	UBRR1L = (uint8_t)LINK_UBRR;
	UCSR1A = 0;                                                   /* U2X off */
	UCSR1C = (1 << UCSZ11) | (1 << UCSZ10); /* 8N1 */
	UCSR1B = (1 << RXCIE1) | (1 << RXEN1) | (1 << TXEN1);
}

static inline __attribute__((always_inline)) void count_lost(void)
{
	if (rx_lost_count != 0xFFFFu)
		rx_lost_count++;
}

/* A byte arrived: store it (marked if input was lost before it), or lose it. */
ISR(LINK_RX_vect)
{
	uint8_t status = UCSR1A;
	uint8_t b = UDR1;
	uint8_t head = rx_head, next = (uint8_t)((head + 1u) & RX_MASK);
	uint8_t gap = rx_gap;
	if (status & (1 << DOR1)) { /* the USART dropped a byte before b */
		count_lost();
		gap = 1;
	}
	if ((status & (1 << FE1)) || next == rx_tail) { /* b itself is lost */
		count_lost();
		rx_gap = 1;
		return;
	}
	uint8_t m = bit_mask[head & 7u];
	if (gap)
		rx_marks[head >> 3] |= m;
	else
		rx_marks[head >> 3] &= (uint8_t)~m;
	rx_gap = 0;
	rx_buf[head] = b;
	rx_head = next;
}

/* The data register is empty: send the next byte, or stop when there is none. */
ISR(LINK_UDRE_vect)
{
	uint8_t tail = tx_tail;
	if (tail == tx_head) {
		UCSR1B &= (uint8_t)~(1 << UDRIE1);
		return;
	}
	UDR1 = tx_buf[tail];
	tx_tail = (uint8_t)(tail + 1u);
}

int16_t uart_peek(void)
{
	uint8_t tail = rx_tail;
	if (tail == rx_head)
		return UART_NONE;
	if (!gap_reported && (rx_marks[tail >> 3] & bit_mask[tail & 7u]))
		return UART_LOST;
	return rx_buf[tail];
}

int16_t uart_getc(void)
{
	int16_t c = uart_peek();
	if (c == UART_LOST) {
		gap_reported = 1;
	} else if (c != UART_NONE) {
		gap_reported = 0;
		rx_tail = (uint8_t)((rx_tail + 1u) & RX_MASK);
	}
	return c;
}

uint8_t uart_rx_pending(void)
{
	return rx_tail != rx_head;
}

/* Publishes bytes written at tx_head.. and starts the sender. */
static void tx_commit(uint8_t head)
{
	/* The bytes must be in the ring before the UDRE interrupt can see the new head: a
	 * compiler barrier, as the ring is written through a plain pointer by uart_text_*. */
	__asm__ __volatile__("" ::: "memory");
	tx_head = head;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
	{
		UCSR1B |= (1 << UDRIE1);
	}
}

uint8_t uart_write(const char *s, uint8_t len)
{
	uint8_t head = tx_head;
	if (len > (uint8_t)(tx_tail - head - 1u)) {
		if (tx_drop_count != 0xFFFFu)
			tx_drop_count++;
		return 0;
	}
	for (uint8_t i = 0; i < len; i++)
		tx_buf[head++] = s[i];
	tx_commit(head);
	return 1;
}

void uart_text_begin(link_text_t *t, uint8_t reserve)
{
	/* The free room is tail - head - 1 bytes from head on; link_text writes its NUL inside
	 * it, never on a byte still to be sent. The ISR only moves tail, which grows the room. */
	uint8_t room = uart_tx_free();
	room = room > reserve ? (uint8_t)(room - reserve) : 0;
	link_text_init_ring(t, tx_buf, tx_head, room ? room : 1);
	if (!room)
		t->overflow = 1;
}

uint8_t uart_text_send(const link_text_t *t)
{
	if (t->overflow || !t->len)
		return 0;
	tx_commit((uint8_t)(tx_head + t->len));
	return t->len;
}

uint8_t uart_tx_free(void)
{
	return (uint8_t)(tx_tail - tx_head - 1u);
}

uint16_t uart_tx_dropped(void)
{
	return tx_drop_count;
}

uint16_t uart_rx_lost(void)
{
	uint16_t n;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
	{
		n = rx_lost_count;
	}
	return n;
}
