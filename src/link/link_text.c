/* link_text.c: see link_text.h. */
#include "link_text.h"

static const FLASH uint32_t powers_of_ten[10] = {
	1000000000UL, 100000000UL, 10000000UL, 1000000UL, 100000UL, 10000UL, 1000UL, 100UL, 10UL, 1UL,
};

void link_text_init_ring(link_text_t *t, char *ring, uint8_t start, uint8_t size)
{
	t->buf = ring;
	t->start = start;
	t->size = size;
	link_text_reset(t);
}

void link_text_init(link_text_t *t, char *buf, uint8_t size)
{
	link_text_init_ring(t, buf, 0, size);
}

void link_text_reset(link_text_t *t)
{
	t->len = 0;
	t->overflow = 0;
	t->buf[t->start] = '\0';
}

void link_text_char(link_text_t *t, char c)
{
	uint8_t len = t->len;
	if ((uint8_t)(len + 1u) >= t->size) {
		t->overflow = 1;
		return;
	}
	char *b = t->buf;
	uint8_t at = (uint8_t)(t->start + len);
	b[at] = c;
	b[(uint8_t)(at + 1u)] = '\0';
	t->len = (uint8_t)(len + 1u);
}

void link_text_str(link_text_t *t, const FLASH char *s)
{
	for (char c; (c = *s) != '\0'; s++)
		link_text_char(t, c);
}

/* m in decimal with at least min_digits digits (leading zeros), a point before the last
 * `decimals` of them when decimals > 0, and the last `skip` digits left out (m / 10^skip,
 * truncated, with no division). Digit by repeated subtraction; the powers above m that
 * print nothing are skipped, and the last four digits are taken in 16 bits (m < 10^4 there):
 * telemetry's numbers are mostly that small, and 32-bit steps cost twice as much on the AVR. */
static void put_magnitude(link_text_t *t, uint32_t m, uint8_t min_digits, uint8_t decimals,
                          uint8_t skip)
{
	uint8_t end = (uint8_t)(10 - skip), started = 0, i = 0;
	uint8_t zeros_from = (uint8_t)(end > min_digits ? end - min_digits : 0); /* shown even if 0 */
	if (m < 10000u)
		i = zeros_from < 6 ? zeros_from : 6;
	for (; i < end; i++) {
		char d = '0';
		if (i < 6) {
			uint32_t p = powers_of_ten[i];
			while (m >= p) {
				m -= p;
				d++;
			}
		} else {
			uint16_t p = (uint16_t)powers_of_ten[i], m16 = (uint16_t)m;
			while (m16 >= p) {
				m16 = (uint16_t)(m16 - p);
				d++;
			}
			m = m16;
		}
		uint8_t left = (uint8_t)(end - i); /* digits shown from here, this one included */
		if (d != '0' || left <= min_digits)
			started = 1;
		if (!started)
			continue;
		if (decimals && left == decimals)
			link_text_char(t, '.');
		link_text_char(t, d);
	}
}

/* The sign, then |v| with its last `skip` digits left out (see put_magnitude). */
static void put_signed(link_text_t *t, int32_t v, uint32_t add, uint8_t decimals, uint8_t skip)
{
	uint32_t m = (uint32_t)v;
	if (v < 0) {
		link_text_char(t, '-');
		m = 0u - m; /* exact for INT32_MIN too */
	}
	if (decimals > 4)
		decimals = 4;
	put_magnitude(t, m + add, (uint8_t)(decimals + 1), decimals, skip);
}

void link_text_int(link_text_t *t, int32_t v)
{
	put_signed(t, v, 0, 0, 0);
}

void link_text_uint(link_text_t *t, uint32_t v)
{
	put_magnitude(t, v, 1, 0, 0);
}

void link_text_fixed(link_text_t *t, int32_t v, uint8_t decimals)
{
	put_signed(t, v, 0, decimals, 0);
}

void link_text_hex(link_text_t *t, uint16_t v, uint8_t digits)
{
	if (digits < 1)
		digits = 1;
	if (digits > 4)
		digits = 4;
	for (int8_t shift = (int8_t)(4 * (digits - 1)); shift >= 0; shift -= 4) {
		uint8_t nib = (uint8_t)((v >> shift) & 0xF);
		link_text_char(t, (char)(nib < 10 ? '0' + nib : 'a' + nib - 10));
	}
}

void link_text_key(link_text_t *t, const FLASH char *key)
{
	if (t->len)
		link_text_char(t, ' ');
	link_text_str(t, key);
	link_text_char(t, '=');
}

void link_text_mm(link_text_t *t, const FLASH char *key, int32_t mm)
{
	link_text_key(t, key);
	put_signed(t, mm, 0, 1, 0);
}

void link_text_cdeg(link_text_t *t, const FLASH char *key, int32_t cdeg)
{
	/* (|cdeg| + 5) / 10 with one decimal, the division done by leaving the last digit out:
	 * |cdeg| / 10 rounded half up, after the sign, so half away from zero. -4..-1 round to
	 * 0, shown without a sign. */
	link_text_key(t, key);
	if (cdeg > -5 && cdeg < 0)
		cdeg = 0;
	put_signed(t, cdeg, 5, 1, 1);
}

uint8_t link_text_line(link_text_t *t)
{
	link_text_char(t, '\r');
	link_text_char(t, '\n');
	return t->overflow ? 0 : t->len;
}
