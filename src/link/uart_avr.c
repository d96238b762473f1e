/*
 * uart_avr.c: the command link's USART, interrupt driven (see uart.h).
 *
 * Receiving is the ring of link_rx.h: the interrupt reads the status and the byte and hands
 * them to link_rx_lost() / link_rx_put() (inline), which keep the line discipline (lost
 * input up to a line end read as one UART_LOST, `stop` lines recognised as they arrive).
 * Every consumer call but the peek runs with interrupts off, a few dozen cycles.
 *
 * Ownership: the RX interrupt writes the ring's producer side, the main loop its consumer
 * side (link_rx.h); tx_head by the main loop, tx_tail by the UDRE interrupt. Indices are
 * single bytes, so each read or write of one is atomic; the LINK_UCSRB read-modify-write is
 * done with interrupts off.
 *
 * Time: at 38400 baud each interrupt runs at most every 260 µs, so each must stay a small
 * fraction of that even while the link is saturated both ways (test/sim/uart_link measures
 * the RX interrupt over floods, bursts and overruns). No calls in either (a call would make
 * the prologue save every call-clobbered register).
 */
#include <avr/cpufunc.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "board.h"
#include "fixmath.h"
#include "uart.h"

/* The divider from avr-libc: UBRR_VALUE rounded to nearest, USE_2X when normal speed
 * misses the baud rate by more than BAUD_TOL percent. Refuse more than 2 % either way. */
#define BAUD     LINK_BAUD
#define BAUD_TOL 2
#include <util/setbaud.h>
#define LINK_BAUD_REAL (F_CPU / ((USE_2X ? 8UL : 16UL) * (UBRR_VALUE + 1UL)))
/* (defined: a static checker that does not read avr-libc's headers skips the check.) */
#if defined(UBRR_VALUE) && \
		(LINK_BAUD_REAL * 50UL > LINK_BAUD * 51UL || LINK_BAUD_REAL * 50UL < LINK_BAUD * 49UL)
#error "uart_avr.c: LINK_BAUD cannot be made within 2 % from this F_CPU"
#endif

static link_rx_t rx; /* volatile for the main loop: see link_rx.h */

/* Not volatile: the main loop fills bytes beyond tx_head, then publishes them by moving
 * tx_head after a compiler barrier (tx_commit); the ISR reads only below tx_head. */
static char tx_buf[UART_TX_SIZE];
static volatile uint8_t tx_head, tx_tail; /* wrap at 256 by themselves */
static uint16_t tx_drop_count;

void uart_init(void)
{
	link_rx_init(&rx);
	/* The receive pin (the chip's, board.h) gets the pull-up, so that an unconnected link
	 * idles high instead of receiving noise. */
	PORT_REG(PIN_LINK_RX_PORT) |= (uint8_t)(1u << PIN_LINK_RX_BIT);
	LINK_UBRRH = UBRRH_VALUE;
	LINK_UBRRL = UBRRL_VALUE;
	LINK_UCSRA = USE_2X ? (1 << LINK_U2X) : 0;          /* double speed or not */
	LINK_UCSRC = (1 << LINK_UCSZ1) | (1 << LINK_UCSZ0); /* 8N1 */
	LINK_UCSRB = (1 << LINK_RXCIE) | (1 << LINK_RXEN) | (1 << LINK_TXEN);
}

/* A byte arrived: an overrun lost one before it, a framing error loses the byte itself
 * (counted as one loss when both happen). */
ISR(LINK_RX_vect)
{
	uint8_t status = LINK_UCSRA;
	uint8_t b = LINK_UDR;
	if (status & ((1 << LINK_DOR) | (1 << LINK_FE))) {
		link_rx_lost(&rx);
		if (status & (1 << LINK_FE))
			return;
	}
	link_rx_put(&rx, b);
}

/* The data register is empty: send the next byte, or stop when there is none. */
ISR(LINK_UDRE_vect)
{
	uint8_t tail = tx_tail;
	if (tail == tx_head) {
		LINK_UCSRB &= (uint8_t) ~(1 << LINK_UDRIE);
		return;
	}
	LINK_UDR = tx_buf[tail];
	tx_tail = (uint8_t)(tail + 1u);
}

int16_t uart_peek(void)
{
	return link_rx_peek(&rx);
}

int16_t uart_getc(void)
{
	int16_t c;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		c = link_rx_get(&rx);
	}
	return c;
}

uint8_t uart_rx_pending(void)
{
	return link_rx_pending(&rx);
}

uint8_t uart_rx_poll(uint8_t now_ms8)
{
	uint8_t r = 0;
	if (link_rx_idle_due(&rx)) {
		ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
			link_rx_idle(&rx, now_ms8, UART_RESYNC_IDLE_MS);
			if (link_rx_take_stop(&rx))
				r = UART_RX_STOP;
		}
	}
	if (link_rx_pending(&rx))
		r |= UART_RX_INPUT;
	return r;
}

uint8_t uart_stop_ahead(void)
{
	return link_rx_stop_ahead(&rx);
}

/* Publishes bytes written at tx_head.. and starts the sender. */
static void tx_commit(uint8_t head)
{
	/* The bytes must be in the ring before the UDRE interrupt can see the new head: a
	 * compiler barrier, as the ring is written through a plain pointer by uart_text_*. */
	_MemoryBarrier();
	tx_head = head;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		LINK_UCSRB |= (1 << LINK_UDRIE);
	}
}

uint8_t uart_write(const char *s, uint8_t len)
{
	uint8_t head = tx_head;
	if (len > (uint8_t)(tx_tail - head - 1u)) {
		tx_drop_count = fx_sat_inc_u16(tx_drop_count);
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
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		n = rx.lost;
	}
	return n;
}
