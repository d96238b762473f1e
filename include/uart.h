/*
 * uart.h: the command link's USART (pins.h: LINK_USART_NUM = 1, LINK_BAUD = 38400, 8N1),
 * interrupt driven with two rings (link_config.h: UART_RX_SIZE, UART_TX_SIZE). AVR only
 * (src/link/uart_avr.c); the portable parser (cmd.h) takes its bytes.
 *
 * Baud rate: UBRR = 25 in normal speed (U2X = 0): 16 MHz / (16 · 26) = 38461.5 baud, +0.16 %
 * from 38400. U2X = 1 (UBRR = 51) gives the same rate, so the receiver keeps its 16 samples
 * a bit, the more tolerant of a sender's clock error.
 *
 * Nothing here blocks. Receiving: the RX interrupt stores each byte; a byte it cannot store
 * (ring full, framing error) or that the USART lost (data overrun) is counted, and
 * uart_getc() returns UART_LOST at that point of the stream, before the next byte stored:
 * the parser then refuses the line with the gap, and no truncated command runs. Sending:
 * uart_write() queues a whole line or nothing (dropped and counted), and the
 * data-register-empty interrupt sends it. A line can also be built in place in the TX ring
 * (uart_text_begin(), uart_text_send()), so that the main loop needs no line buffer.
 */
#ifndef UART_H
#define UART_H

#include <stdint.h>

#include "link_config.h"
#include "link_text.h"

#define UART_NONE (-1)   /* uart_getc(): nothing received */
#define UART_LOST (-2)   /* uart_getc(): input was lost here (== CMD_LOST) */

/* Sets up USART1 for LINK_BAUD 8N1 with the RX interrupt; interrupts must be on (sei). */
void uart_init(void);

/* Next received byte (0..255), UART_LOST once where input was lost, or UART_NONE. */
int16_t uart_getc(void);

/* What uart_getc() would return next, without taking it. */
int16_t uart_peek(void);

/* 1 when uart_getc() has something to return. Two byte reads: safe with interrupts off,
 * e.g. to decide whether to sleep until the next interrupt. */
uint8_t uart_rx_pending(void);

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
