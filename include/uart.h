/*
 * uart.h: the command link's USART (board.h: LINK_USART_NUM = 1, LINK_BAUD = 38400, 8N1),
 * interrupt driven with two rings (link_config.h: UART_RX_SIZE, UART_TX_SIZE). AVR only
 * (src/link/uart_avr.c); the portable parser (cmd.h) takes its bytes.
 *
 * Baud rate: UBRR = 25 in normal speed (U2X = 0): 16 MHz / (16 · 26) = 38461.5 baud, +0.16 %
 * from 38400. U2X = 1 (UBRR = 51) gives the same rate, so the receiver keeps its 16 samples
 * a bit, the more tolerant of a sender's clock error.
 *
 * Nothing here blocks. Receiving: the RX interrupt feeds the ring of link_rx.h, which keeps
 * the line discipline: input it cannot keep (ring full, framing error, data overrun) is
 * counted and read back as one UART_LOST that ends the damaged line, so that the parser
 * refuses it and the next line is clean; a `stop` line is recognised as it arrives
 * (uart_rx_poll()) whatever the state of the ring, and one it could not keep reads as
 * UART_STOP in its place. Sending: uart_write() queues a whole line or nothing (dropped and
 * counted), and the data-register-empty interrupt sends it. A line can also be built in
 * place in the TX ring (uart_text_begin(), uart_text_send()), so that the main loop needs
 * no line buffer.
 */
#ifndef UART_H
#define UART_H

#include <stdint.h>

#include "link_config.h"
#include "link_rx.h"
#include "link_text.h"

#define UART_NONE LINK_RX_NONE /* uart_getc(): nothing received */
#define UART_LOST LINK_RX_LOST /* uart_getc(): input lost up to a line end here (== CMD_LOST) */
#define UART_STOP LINK_RX_STOP /* uart_getc(): a stop line that was not kept (== CMD_STOP) */

/* Sets up USART1 for LINK_BAUD 8N1 with the RX interrupt; interrupts must be on (sei). */
void uart_init(void);

/* Next received byte (0..255; 0xFE and 0xFF read as 0xFD), UART_LOST once where input
 * was lost, UART_STOP, or UART_NONE. */
int16_t uart_getc(void);

/* What uart_getc() would return next, without taking it. */
int16_t uart_peek(void);

/* 1 when uart_getc() has something to return. Two byte reads: safe with interrupts off,
 * e.g. to decide whether to sleep until the next interrupt. */
uint8_t uart_rx_pending(void);

/* uart_rx_poll() results. */
/* a `stop` line arrived since the last call (however far the reader is behind it) */
#define UART_RX_STOP  1u
#define UART_RX_INPUT 2u /* uart_getc() has something to return */

/* Call every main-loop pass with clock_ms8(). Ends a line damaged by lost input that has
 * received nothing for UART_RESYNC_IDLE_MS (its UART_LOST follows); returns UART_RX_*. */
uint8_t uart_rx_poll(uint8_t now_ms8);

/* 1 while a `stop` line that arrived has not been read yet: a `go` read before it must
 * not start the robot. */
uint8_t uart_stop_ahead(void);

/* Queues len bytes (a whole line, with its "\r\n") to send; returns 1, or 0 when they do not
 * all fit, in which case nothing is queued and the drop is counted. */
uint8_t uart_write(const char *s, uint8_t len);

/* Free room in the TX ring (bytes): a line of up to this length would be queued. */
uint8_t uart_tx_free(void);

/* Starts a line straight in the TX ring's free room, less `reserve` bytes kept free for
 * something more urgent (t is then empty and full when the room is smaller): no line
 * buffer is needed. Nothing is sent until uart_text_send(). Main-loop context only, and no
 * uart_write() between the two calls. */
void uart_text_begin(link_text_t *t, uint8_t reserve);

/* Queues the line built in t when it is whole (not cut) and returns its length; else
 * queues nothing and returns 0 (not counted as a drop: the caller may build it again
 * later, or count it). */
uint8_t uart_text_send(const link_text_t *t);

/* Lines uart_write() dropped, and bytes the receiver lost, since uart_init() (saturating). */
uint16_t uart_tx_dropped(void);
uint16_t uart_rx_lost(void);

#endif
