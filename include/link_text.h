/*
 * link_text.h: a bounded text builder with small integer formatters, for the command link's
 * replies and telemetry (portable; no printf, no float, no division: digits come from
 * subtracting powers of ten, about 10 cycles a step on the AVR).
 *
 *   char buf[40]; link_text_t t;
 *   link_text_init(&t, buf, sizeof buf);
 *   link_text_str(&t, LINK_STR("x="));  link_text_fixed(&t, -1234, 1);   -> "x=-123.4"
 *
 * The text always ends in a NUL. Text that does not fit is cut and sets `overflow`; a
 * caller that must not send a cut line checks it.
 *
 * Ring mode: character k of the text is buf[(uint8_t)(start + k)], so a text can be built
 * straight in the free part of a 256-byte ring that begins at `start` and wraps (the UART's
 * transmit ring, uart_text_begin()): no line buffer at all. A plain buffer is start = 0 and
 * size <= 255 (link_text_init()).
 */
#ifndef LINK_TEXT_H
#define LINK_TEXT_H

#include <stdint.h>

#include "compiler.h"

/* A string literal in program memory on the AVR (function scope only), plain on the host. */
#if defined(__AVR__)
#define LINK_STR(s)                                \
	(__extension__({                               \
		static const FLASH char link_str_[] = (s); \
		&link_str_[0];                             \
	}))
#else
#define LINK_STR(s) (s)
#endif

typedef struct {
	char *buf;
	uint8_t start;    /* index in buf of the text's first character (ring mode) */
	uint8_t size;     /* capacity, with the NUL */
	uint8_t len;      /* characters written */
	uint8_t overflow; /* something did not fit */
} link_text_t;

/* Starts an empty text in buf (size >= 1). */
void link_text_init(link_text_t *t, char *buf, uint8_t size);
/* Starts an empty text at buf[start] of a 256-byte ring, with room for size - 1
 * characters (size >= 1). */
void link_text_init_ring(link_text_t *t, char *ring, uint8_t start, uint8_t size);
/* Empties the text (same buffer), clearing `overflow`. */
void link_text_reset(link_text_t *t);
/* Appends one character. */
void link_text_char(link_text_t *t, char c);
/* Appends a string from program memory (LINK_STR, or a FLASH array). */
void link_text_str(link_text_t *t, const FLASH char *s);
/* Appends a signed decimal integer. */
void link_text_int(link_text_t *t, int32_t v);
/* Appends an unsigned decimal integer. */
void link_text_uint(link_text_t *t, uint32_t v);
/* Appends v / 10^decimals with exactly `decimals` (0..4) digits after the point:
 * (-5, 1) -> "-0.5", (12345, 2) -> "123.45". */
void link_text_fixed(link_text_t *t, int32_t v, uint8_t decimals);
/* Appends v in lower-case hexadecimal, zero-padded to `digits` (1..4). */
void link_text_hex(link_text_t *t, uint16_t v, uint8_t digits);
/* Appends " key=" (no space at the start of the text): the key of a key=value pair. */
void link_text_key(link_text_t *t, const FLASH char *key);
/* Appends " key=" and mm shown as cm with one decimal (-1234 -> "-123.4"). */
void link_text_mm(link_text_t *t, const FLASH char *key, int32_t mm);
/* Appends " key=" and cdeg (or cdeg/s) shown as degrees with one decimal, rounded half
 * away from zero (-1235 -> "-12.4", 5 -> "0.1"). */
void link_text_cdeg(link_text_t *t, const FLASH char *key, int32_t cdeg);
/* Appends "\r\n" and returns the text's length, or 0 when anything was cut: a line end for
 * a line that is sent whole or not at all. */
uint8_t link_text_line(link_text_t *t);

#endif
