/*
 * Host tests of sim/eeprom_file.c: raw and Intel HEX images written and read back exactly,
 * a partial HEX image (what make eeprom writes) leaves the rest erased, avrdude's own HEX
 * style (lower case, CRLF, segment records) reads, and a missing file is an erased EEPROM.
 * (The bad files are robotsim's test: test/sim/settings.)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eeprom_file.h"
#include "testlib.h"

#define DIR "build/test-eeprom-file"

TEST(test_eeprom_file_round_trips)
{
	CHECK(system("mkdir -p " DIR) == 0);
	static uint8_t img[4096], back[4096];
	unsigned seed = 99;
	for (size_t i = 0; i < sizeof img; i++) {
		seed = seed * 1103515245u + 12345u;
		img[i] = (uint8_t)(seed >> 16);
	}
	char err[256];
	eeprom_file_format_t fmt;
	for (int hex = 0; hex <= 1; hex++) {
		const char *path = hex ? DIR "/a.eep" : DIR "/a.bin";
		CHECK_EQ(eeprom_file_save(path, img, 0, sizeof img, hex ? EEPROM_FILE_HEX : EEPROM_FILE_RAW,
		                          err, sizeof err),
		         0);
		memset(back, 0, sizeof back);
		CHECK_MSG(eeprom_file_load(path, back, sizeof back, &fmt, err, sizeof err) == 0, "%s", err);
		CHECK_EQ(fmt, hex ? EEPROM_FILE_HEX : EEPROM_FILE_RAW);
		CHECK(memcmp(img, back, sizeof img) == 0);
	}
	/* A part only (the settings' banks): the rest reads erased. */
	CHECK_EQ(eeprom_file_save(DIR "/part.eep", img, 64, 320, EEPROM_FILE_HEX, err, sizeof err), 0);
	CHECK_EQ(eeprom_file_load(DIR "/part.eep", back, sizeof back, &fmt, err, sizeof err), 0);
	CHECK(memcmp(back + 64, img + 64, 256) == 0);
	CHECK(back[63] == 0xFF && back[320] == 0xFF && back[4095] == 0xFF);
}

TEST(test_eeprom_file_reads_avrdude_style_and_missing)
{
	FILE *f = fopen(DIR "/dude.hex", "w");
	CHECK(f != NULL);
	if (f) {
		fputs(":020000020000fc\r\n:0400400001020304b2\r\n:00000001ff\r\n", f);
		fclose(f);
	}
	static uint8_t img[4096];
	char err[256];
	eeprom_file_format_t fmt;
	CHECK_MSG(eeprom_file_load(DIR "/dude.hex", img, sizeof img, &fmt, err, sizeof err) == 0, "%s",
	          err);
	CHECK(img[0x40] == 1 && img[0x43] == 4 && img[0x44] == 0xFF && img[0] == 0xFF);
	CHECK(system("rm -f " DIR "/none.eep") == 0);
	CHECK_EQ(eeprom_file_load(DIR "/none.eep", img, sizeof img, &fmt, err, sizeof err), 0);
	CHECK_EQ(fmt, EEPROM_FILE_HEX);
	CHECK(img[0x40] == 0xFF);
}
