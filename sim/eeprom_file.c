/* eeprom_file: see eeprom_file.h. */
#include "eeprom_file.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include <avr_eeprom.h>

#include "compiler.h"

static int fail(char *err, size_t errlen, const char *fmt, ...) PRINTF_LIKE(3, 4);

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
	if (err && errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
	}
	return -1;
}

static int ends_with(const char *s, const char *tail)
{
	size_t n = strlen(s), m = strlen(tail);
	return n >= m && strcmp(s + n - m, tail) == 0;
}

static int hex_digit(char c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	if (c >= 'A' && c <= 'F')
		return c - 'A' + 10;
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	return -1;
}

/* One Intel HEX line (without its line end) into img. */
static int hex_line(const char *path, int lineno, const char *l, uint8_t *img, size_t size,
                    int *ended, char *err, size_t errlen)
{
	uint8_t b[260];
	size_t n = 0;
	if (l[0] != ':')
		return fail(err, errlen, "%s:%d: expected an Intel HEX record (\":\")", path, lineno);
	for (const char *p = l + 1; *p; p += 2) {
		int hi = hex_digit(p[0]), lo = p[1] ? hex_digit(p[1]) : -1;
		if (hi < 0 || lo < 0)
			return fail(err, errlen, "%s:%d: not a hex digit, or an odd count of them", path,
			            lineno);
		if (n == sizeof b)
			return fail(err, errlen, "%s:%d: record too long", path, lineno);
		b[n++] = (uint8_t)(hi << 4 | lo);
	}
	if (n < 5 || n != (size_t)b[0] + 5)
		return fail(err, errlen, "%s:%d: record length does not match its byte count", path,
		            lineno);
	uint8_t sum = 0;
	for (size_t i = 0; i < n; i++)
		sum = (uint8_t)(sum + b[i]);
	if (sum != 0)
		return fail(err, errlen, "%s:%d: bad checksum", path, lineno);
	if (*ended)
		return fail(err, errlen, "%s:%d: record after the end record", path, lineno);
	unsigned addr = (unsigned)b[1] << 8 | b[2], type = b[3], len = b[0];
	switch (type) {
	case 0x00:
		if (addr + len > size)
			return fail(err, errlen, "%s:%d: address 0x%04x..0x%04x beyond the %zu-byte EEPROM",
			            path, lineno, addr, addr + len - 1, size);
		memcpy(img + addr, b + 4, len);
		return 0;
	case 0x01:
		*ended = 1;
		return 0;
	case 0x02:
	case 0x04:
		if (len != 2 || b[4] || b[5])
			return fail(err, errlen, "%s:%d: an extended address beyond the EEPROM", path, lineno);
		return 0;
	default:
		return fail(err, errlen, "%s:%d: record type %02x is not for an EEPROM", path, lineno,
		            type);
	}
}

int eeprom_file_load(const char *path, uint8_t *img, size_t size, eeprom_file_format_t *format,
                     char *err, size_t errlen)
{
	memset(img, 0xFF, size);
	*format = (ends_with(path, ".eep") || ends_with(path, ".hex")) ? EEPROM_FILE_HEX
	                                                               : EEPROM_FILE_RAW;
	struct stat st;
	if (stat(path, &st) != 0) {
		if (errno == ENOENT)
			return 0; /* a new robot: erased */
		return fail(err, errlen, "%s: %s", path, strerror(errno));
	}
	if (S_ISDIR(st.st_mode))
		return fail(err, errlen, "%s: is a directory, not an EEPROM image", path);
	FILE *f = fopen(path, "rb");
	if (!f)
		return fail(err, errlen, "%s: %s", path, strerror(errno));
	int c;
	while ((c = fgetc(f)) == ' ' || c == '\t' || c == '\r' || c == '\n')
		;
	if (c == EOF) {
		fclose(f);
		return 0; /* empty: erased */
	}
	rewind(f);
	if (c != ':') {
		*format = EEPROM_FILE_RAW;
		size_t got = fread(img, 1, size, f);
		int more = fgetc(f) != EOF;
		fclose(f);
		if (got != size || more)
			return fail(err, errlen,
			            "%s: a raw EEPROM image must be exactly %zu bytes (this one has %s%zu)",
			            path, size, more ? "more than " : "", got);
		return 0;
	}
	*format = EEPROM_FILE_HEX;
	char line[600];
	int lineno = 0, ended = 0, status = 0;
	while (status == 0 && fgets(line, sizeof line, f)) {
		lineno++;
		size_t len = strcspn(line, "\r\n");
		if (line[len] == '\0' && !feof(f)) {
			status = fail(err, errlen, "%s:%d: line too long", path, lineno);
			break;
		}
		line[len] = '\0';
		if (len == 0)
			continue;
		status = hex_line(path, lineno, line, img, size, &ended, err, errlen);
	}
	if (status == 0 && ferror(f))
		status = fail(err, errlen, "%s: %s", path, strerror(errno));
	fclose(f);
	if (status == 0 && !ended)
		status = fail(err, errlen, "%s: no end record (a cut file?)", path);
	if (status != 0)
		memset(img, 0xFF, size);
	return status;
}

int eeprom_file_save(const char *path, const uint8_t *img, size_t from, size_t to,
                     eeprom_file_format_t format, char *err, size_t errlen)
{
	FILE *f = fopen(path, format == EEPROM_FILE_HEX ? "w" : "wb");
	if (!f)
		return fail(err, errlen, "%s: %s", path, strerror(errno));
	if (format == EEPROM_FILE_RAW) {
		fwrite(img + from, 1, to - from, f);
	} else {
		for (size_t a = from; a < to; a += 16) {
			size_t n = to - a < 16 ? to - a : 16;
			uint8_t sum = (uint8_t)(n + (a >> 8) + (a & 0xFF));
			fprintf(f, ":%02zX%04zX00", n, a);
			for (size_t i = 0; i < n; i++) {
				fprintf(f, "%02X", img[a + i]);
				sum = (uint8_t)(sum + img[a + i]);
			}
			fprintf(f, "%02X\n", (uint8_t)-sum);
		}
		fputs(":00000001FF\n", f);
	}
	int bad = ferror(f);
	if (fclose(f) != 0 || bad)
		return fail(err, errlen, "%s: cannot write: %s", path, strerror(errno));
	return 0;
}

uint8_t *eeprom_file_mcu(avr_t *avr, size_t *size)
{
	/* simavr hands out its own array when asked with ee = NULL (the gdb stub's way); a
	 * size-0 request passes its bounds check. Its SET ioctl would refuse the last byte and
	 * print on stdout, where robotsim's summary must come last: not used. */
	avr_eeprom_desc_t d = { .ee = NULL, .offset = 0, .size = 0 };
	avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d);
	*size = d.ee ? (size_t)(avr->e2end + 1) : 0;
	return d.ee;
}
