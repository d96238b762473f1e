/*
 * simavr test of the boot banner's reset cause (firmware/main.c) on the real firmware: the
 * flags MCUCSR holds at the first instruction, as the ATmega128 leaves them, and the cause
 * the banner names.
 *
 * A cold start is PORF, and with the brown-out detector on (this project's fuses) can be
 * BORF as well: the power-on reset ends at V_POT (1.4-2.3 V), clearing the other flags,
 * while the supply is still below V_BOT (4.0 V), where the brown-out reset holds the MCU and
 * sets BORF. PORF is set by nothing else, so it decides first; BORF alone is a supply that
 * sagged during operation.
 *
 *   test_reset_cause BUILD/avr/robot.elf
 */
#include <stdio.h>
#include <string.h>

#include <avr_extint.h>

#include "harness.h"
#include "simboard.h"
#include "testlib.h"

#define MCUCSR_DATA_ADDR 0x54 /* I/O 0x34: MCUCSR on the ATmega128, MCUSR on the ATmega2560 */
enum { PORF = 1, EXTRF = 2, BORF = 4, WDRF = 8, JTRF = 16 };

static char first[SIMBOARD_UART_LINE_MAX];

static void on_line(void *ctx, const char *line)
{
	(void)ctx;
	if (!first[0])
		snprintf(first, sizeof first, "%s", line);
}

/* The banner's reset= word when the MCU starts with these flags. */
static const char *cause(uint8_t flags)
{
	static simboard_t b;
	static char word[32];
	first[0] = '\0';
	word[0] = '\0';
	const char *elf = harness_firmware("build/avr/robot.elf");
	if (simboard_load(&b, elf) != 0)
		return "(no firmware)";
	b.avr->data[MCUCSR_DATA_ADDR] = flags;
	simboard_uart_listen(&b, on_line, NULL);
	for (int i = 0; i < 50 && !first[0]; i++)
		simboard_run(&b, 0.001, NULL);
	uint8_t left = b.avr->data[MCUCSR_DATA_ADDR];
	simboard_free(&b);
	CHECK_MSG(left == 0, "MCUCSR left at %02x: the next reset would read old flags", left);
	if (sscanf(first, "boot reset=%31s", word) != 1)
		return "(no banner)";
	return word;
}

TEST(test_reset_cause_cold_start_reads_power)
{
	static const struct {
		uint8_t flags;
		const char *want;
	} cases[] = {
		{ PORF, "power" },
		{ PORF | BORF, "power" }, /* a cold start with the brown-out detector on */
		{ PORF | BORF | EXTRF, "power" },
		{ BORF, "brownout" }, /* the supply sagged below 4.0 V, not to 0 */
		{ WDRF, "watchdog" },
		{ EXTRF, "external" },
		{ JTRF, "jtag" },
		{ 0, "unknown" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const char *got = cause(cases[i].flags);
		printf("  MCUCSR %02x: reset=%s\n", cases[i].flags, got);
		CHECK_MSG(strcmp(got, cases[i].want) == 0, "MCUCSR %02x: reset=%s, want %s", cases[i].flags,
		          got, cases[i].want);
	}
}

/* simavr's reset turns strict level triggering back on (docs/simavr.md, trap 17): the
 * board turns it off again after every reset it sees, as at load. */
TEST(test_reset_cause_board_keeps_level_polling_off_after_a_reset)
{
	static simboard_t b;
	const char *elf = harness_firmware("build/avr/robot.elf");
	CHECK(simboard_load(&b, elf) == 0);
	if (!b.avr)
		return;
	CHECK_EQ(avr_extint_is_strict_lvl_trig(b.avr, 2), 0);
	simboard_run(&b, 0.01, NULL);
	avr_reset(b.avr);
	CHECK_EQ(avr_extint_is_strict_lvl_trig(b.avr, 2), 1); /* simavr's doing */
	simboard_run(&b, 0.01, NULL);
	CHECK(b.resets >= 1);
	for (int i = 0; i < 8; i++)
		CHECK_MSG(avr_extint_is_strict_lvl_trig(b.avr, (uint8_t)i) == 0,
		          "INT%d polled after the reset", i);
	simboard_free(&b);
}
