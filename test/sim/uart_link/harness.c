/*
 * simavr test of the command link on the ATmega128 (fw.c: uart_avr.c + cmd.c): commands sent
 * on USART1 are answered exactly; a flood of garbage neither stalls the main loop nor
 * desynchronises the parser; input lost in the RX ring costs exactly one "err overrun" and
 * the next line is clean; a stop line is recognised as it arrives however full the ring is,
 * and answered in its place; a line the USART damaged ends at a pause when its '\n' is
 * lost too; a full TX ring drops whole lines at once instead of waiting.
 *
 *   test_uart_link FIRMWARE.elf
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <avr_uart.h>

#include "cmd.h"
#include "link_flood.h"
#include "board.h"
#include "harness.h"
#include "simboard.h"
#include "testlib.h"

#define MAX_LINES 4000

typedef struct {
	simboard_t b;
	char lines[MAX_LINES][SIMBOARD_UART_LINE_MAX];
	int n;
	long a_loops, a_busy, a_burst, a_burst_ok, a_txd, a_rxl, a_pattern, a_hold, a_cli, a_stops;
	harness_bracket_t burst; /* PG0: the burst of writes */
	uint64_t burst_cycles;
	uint64_t pg1_rise; /* when PG1 (a stop line seen) went high; 0: not yet */
	uint64_t bytes_in; /* bytes handed to the MCU's USART so far */
	uint64_t mark_at;  /* bytes_in value to time (0: none), and when it was reached */
	uint64_t mark_cycle;
	/* main-loop progress sampled every 2 ms */
	uint32_t last_loops;
	uint32_t min_loops_per_sample;
	int samples;
} run_t;

static void on_line(void *ctx, const char *line)
{
	run_t *r = ctx;
	if (r->n < MAX_LINES)
		snprintf(r->lines[r->n++], SIMBOARD_UART_LINE_MAX, "%s", line);
}

static void on_pg0(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	uint64_t c;
	if (harness_bracket_edge(&r->burst, &r->b, value, &c) == HARNESS_BRACKET_CLOSED)
		r->burst_cycles += c;
}

/* The RX interrupt's cost, over every test: entry to reti, in cycles. */
static harness_isr_t rx_isr;

static void on_pg1(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	if (value && !r->pg1_rise)
		r->pg1_rise = r->b.avr->cycle;
}

/* Every byte simboard hands to the USART: counted, and the marked one timed. */
static void on_uart_in(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)value;
	run_t *r = param;
	if (++r->bytes_in == r->mark_at)
		r->mark_cycle = r->b.avr->cycle;
}

static uint32_t peek32(run_t *r, long a)
{
	return simboard_peek(&r->b, a, 4);
}

static avr_cycle_count_t sample_loops(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	run_t *r = param;
	uint32_t loops = peek32(r, r->a_loops);
	/* From the loop's first iteration on: the boot before it (nav_init() checks both fuzzy
	 * rule bases) is no main loop. */
	if (r->samples++ > 0 && r->last_loops > 0 && loops - r->last_loops < r->min_loops_per_sample)
		r->min_loops_per_sample = loops - r->last_loops;
	r->last_loops = loops;
	return when + SIMBOARD_F_CPU / 500; /* every 2 ms */
}

static run_t *start(void)
{
	static run_t run;
	run_t *r = &run;
	memset(r, 0, sizeof *r);
	r->min_loops_per_sample = UINT32_MAX;
	const char *elf = harness_firmware("build/avr/test_uart_link.elf");
	if (simboard_load(&r->b, elf) != 0)
		return NULL;
	const harness_symbol_t syms[] = {
		{ "mb_loops", &r->a_loops },     { "mb_busy_ms", &r->a_busy },
		{ "mb_burst", &r->a_burst },     { "mb_burst_ok", &r->a_burst_ok },
		{ "mb_tx_dropped", &r->a_txd },  { "mb_rx_lost", &r->a_rxl },
		{ "mb_pattern", &r->a_pattern }, { "mb_hold", &r->a_hold },
		{ "mb_cli_ms", &r->a_cli },      { "mb_stops", &r->a_stops },
	};
	if (harness_symbols(&r->b, syms, sizeof syms / sizeof syms[0], "test_uart_link", elf) != 0)
		return NULL;
	simboard_uart_listen(&r->b, on_line, r);
	avr_irq_register_notify(simboard_pin(&r->b, 'G', 0), on_pg0, r);
	avr_irq_register_notify(simboard_pin(&r->b, 'G', 1), on_pg1, r);
	harness_time_isr(&r->b, BOARD_VECTOR_LINK_RX, &rx_isr);
	avr_irq_register_notify(
			avr_io_getirq(r->b.avr, AVR_IOCTL_UART_GETIRQ('0' + LINK_USART_NUM), UART_IRQ_INPUT),
			on_uart_in, r);
	avr_cycle_timer_register(r->b.avr, SIMBOARD_F_CPU / 500, sample_loops, r);
	simboard_run(&r->b, 0.005, NULL); /* boot */
	return r;
}

static void send(run_t *r, const char *s)
{
	simboard_uart_send(&r->b, s, strlen(s));
}

/* Runs for `seconds`; the firmware must neither crash nor stop. */
static int run_for(run_t *r, double seconds)
{
	int st = simboard_run(&r->b, seconds, NULL);
	return st != cpu_Crashed && st != cpu_Done;
}

TEST(test_uart_link_answers_commands)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	static const char *in = "help\r\n"
							"goal 100 50\n"
							"go\n"
							"status\n"
							"bogus\n"
							"pose 1 2\n"
							"\n"
							"set vmax 20\n"
							"get vmax\n"
							"link\n";
	static const char *want[] = {
		"ok help n=14",
		"ok goal x=100.0 y=50.0 tol=10.0",
		"ok go",
		"ok status st=idle x=0.0 y=0.0 h=0.0 gx=100.0 gy=50.0 why=0000",
		"err unknown-command",
		"err missing-argument",
		"ok set vmax=20.0",
		"ok get vmax=20.0",
		"ok link txdrop=0 rxlost=0 bad=2",
	};
	send(r, in);
	CHECK(run_for(r, 0.1));
	int nw = (int)(sizeof want / sizeof want[0]);
	CHECK_EQ(r->n, nw);
	for (int i = 0; i < nw && i < r->n; i++)
		CHECK_MSG(strcmp(r->lines[i], want[i]) == 0, "reply %d: '%s', want '%s'", i, r->lines[i],
		          want[i]);
	printf("  %d replies in %.1f ms of simulated time, main loop >= %u iterations per 2 ms\n", r->n,
	       simboard_time_s(&r->b) * 1e3, r->min_loops_per_sample);
}

/* 4000 random bytes (printable, control, 8-bit; a "\n" now and then), then three commands.
 * Sent in chunks of 400 bytes, each given 125 ms: simavr 1.6 reads its RX FIFO at 11 bit
 * times a byte (it counts a parity bit) while simboard sends at 10, so an unbroken stream of
 * more than ~640 bytes would overflow simavr's own 64-byte FIFO. */
TEST(test_uart_link_flood_keeps_sync_and_never_stalls)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	static char flood[4000];
	link_flood_fill(flood, sizeof flood, 2024);
	for (size_t at = 0; at < sizeof flood; at += 400) {
		simboard_uart_send(&r->b, flood + at, 400);
		CHECK(run_for(r, 0.125));
	}
	send(r, "\nstatus\nget vmax\nlink\n");
	CHECK(run_for(r, 0.1));
	CHECK(r->n >= 3);
	int ok = 0, err = 0, overrun = 0;
	for (int i = 0; i < r->n; i++) {
		if (strncmp(r->lines[i], "ok ", 3) == 0)
			ok++;
		else if (strncmp(r->lines[i], "err ", 4) == 0)
			err++;
		else
			CHECK_MSG(0, "reply %d is neither ok nor err: '%s'", i, r->lines[i]);
		if (strcmp(r->lines[i], "err overrun") == 0)
			overrun++;
	}
	if (r->n >= 3) {
		CHECK(strncmp(r->lines[r->n - 3], "ok status st=idle", 17) == 0);
		CHECK(strcmp(r->lines[r->n - 2], "ok get vmax=25.0") == 0);
		CHECK(strncmp(r->lines[r->n - 1], "ok link", 7) == 0);
	}
	/* The main loop kept running all along (it is ~microseconds per iteration). */
	CHECK(r->samples > 500);
	CHECK(r->min_loops_per_sample > 20);
	printf("  %d replies (%d ok, %d err, %d overrun), %u bytes lost, main loop >= %u iterations "
	       "per 2 ms\n",
	       r->n, ok, err, overrun, harness_peek16(&r->b, r->a_rxl), r->min_loops_per_sample);
	printf("  last: %s\n", r->n ? r->lines[r->n - 1] : "");
}

/* The main loop stops reading for 40 ms while 30 "telemetry 0" lines (padded to 15 bytes,
 * about as long as their answers) arrive: the RX ring (64) overflows; the damaged stretch
 * costs one "err overrun", right where it happened; every other line is answered or
 * wholly lost. */
TEST(test_uart_link_rx_overrun_costs_one_line)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	simboard_poke(&r->b, r->a_busy, 40, 2);
	for (int i = 0; i < 30; i++)
		send(r, "telemetry 0   \n");
	CHECK(run_for(r, 0.2));
	int before = 0, overrun = 0, after = 0;
	for (int i = 0; i < r->n; i++) {
		if (strcmp(r->lines[i], "err overrun") == 0) {
			overrun++;
			continue;
		}
		CHECK_MSG(strcmp(r->lines[i], "ok telemetry 0") == 0, "reply %d: '%s'", i, r->lines[i]);
		if (overrun)
			after++;
		else
			before++;
	}
	uint16_t lost = harness_peek16(&r->b, r->a_rxl);
	printf("  %d answered before the loss, %d after, %d overrun, %u bytes lost\n", before, after,
	       overrun, lost);
	CHECK_EQ(overrun, 1);
	CHECK_EQ(before, (UART_RX_SIZE - 1) / 15); /* the lines the ring held */
	CHECK(after >= 15);
	/* Every line is answered, or is the damaged one, or was lost whole: 15 bytes each, less
	 * the damaged line's stored start. */
	int whole = 30 - before - after - 1;
	CHECK(whole >= 0);
	CHECK(lost >= 15 * whole);
	CHECK(lost <= 15 * (whole + 1));
}

/* The reported case: a burst of short commands overflows the RX ring while their answers
 * are paced; a lone `stop` seconds later must be answered `ok stop`, never `err overrun`. */
TEST(test_uart_link_lone_stop_after_a_burst_is_clean)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	for (int i = 0; i < 20; i++)
		send(r, "status\n"); /* 7 bytes in, about 55 out each */
	CHECK(run_for(r, 3.0));
	int answered = 0, overrun = 0;
	for (int i = 0; i < r->n; i++) {
		if (strncmp(r->lines[i], "ok status ", 10) == 0)
			answered++;
		else if (strcmp(r->lines[i], "err overrun") == 0)
			overrun++;
		else
			CHECK_MSG(0, "reply %d: '%s'", i, r->lines[i]);
	}
	printf("  burst of 20: %d answered, %d overrun, %u bytes lost\n", answered, overrun,
	       harness_peek16(&r->b, r->a_rxl));
	CHECK(answered >= 10 && answered < 20);
	CHECK_EQ(overrun, 1); /* reported before the stop is sent */
	int n0 = r->n;
	send(r, "stop\n");
	CHECK(run_for(r, 0.05));
	CHECK_EQ(r->n, n0 + 1);
	if (r->n == n0 + 1)
		CHECK_MSG(strcmp(r->lines[n0], "ok stop") == 0, "the lone stop: '%s'", r->lines[n0]);
	CHECK_EQ(r->b.avr->data[r->a_stops], 1);
}

/* The reader held (the main loop busy elsewhere) while 100 lines and a stop arrive: the
 * stop is recognised within a byte time of its '\n'; once the reader runs, the lines the
 * ring kept are answered, then one "err overrun" for the lost ones, then "ok stop". */
TEST(test_uart_link_stop_behind_100_lines_seen_at_once)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	r->b.avr->data[r->a_hold] = 1;
	CHECK(run_for(r, 0.01));
	for (int i = 0; i < 100; i++)
		send(r, "status\n");
	send(r, "stop\n");
	r->mark_at = r->bytes_in + 100 * 7 + 5; /* the stop's '\n' */
	CHECK(run_for(r, 0.5));
	CHECK(r->mark_cycle > 0 && r->pg1_rise > 0);
	double late_us = (double)(r->pg1_rise - r->mark_cycle) / 16.0;
	printf("  stop seen %.0f us after its line end reached the USART; %d replies while held\n",
	       late_us, r->n);
	CHECK(r->pg1_rise >= r->mark_cycle);
	CHECK(late_us < 1000.0); /* the USART's own byte time, and the loop */
	CHECK_EQ(r->n, 0);
	r->b.avr->data[r->a_hold] = 0;
	CHECK(run_for(r, 0.5));
	int status = 0;
	for (int i = 0; i < r->n; i++)
		if (strncmp(r->lines[i], "ok status ", 10) == 0)
			status++;
	CHECK_EQ(status, (UART_RX_SIZE - 1) / 7);
	CHECK_EQ(r->n, status + 2);
	if (r->n == status + 2) {
		CHECK(strcmp(r->lines[status], "err overrun") == 0);
		CHECK(strcmp(r->lines[status + 1], "ok stop") == 0);
	}
	CHECK_EQ(r->b.avr->data[r->a_stops], 1);
}

/* Interrupts off for 30 ms while a line without its end arrives: the USART overruns. The
 * damaged line, its '\n' never sent, ends at the pause that follows, so the `stop` sent
 * after the pause is a line of its own: seen, and answered after the "err overrun". */
TEST(test_uart_link_pause_ends_a_line_the_usart_damaged)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	r->b.avr->data[r->a_cli] = 30;
	CHECK(run_for(r, 0.001));
	for (int i = 0; i < 200; i++)
		send(r, "x");
	CHECK(run_for(r, 0.06 + 0.3));
	uint16_t lost = harness_peek16(&r->b, r->a_rxl);
	send(r, "stop\n");
	CHECK(run_for(r, 0.05));
	printf("  %u bytes lost; replies:", lost);
	for (int i = 0; i < r->n; i++)
		printf(" '%s'", r->lines[i]);
	printf("\n");
	CHECK(lost > 0);
	CHECK_EQ(r->n, 2);
	if (r->n == 2) {
		CHECK(strcmp(r->lines[0], "err overrun") == 0);
		CHECK(strcmp(r->lines[1], "ok stop") == 0);
	}
	CHECK_EQ(r->b.avr->data[r->a_stops], 1);
}

/* Two losses before the reader reaches the first (it stalls, reads 20 bytes, stalls again):
 * each gap is reported where it happened, so no truncated line runs. The lines' prefixes
 * are valid commands ("goal 100 5", "goal 100 50") with other meanings: any reply but the
 * full command's or "err overrun" would be a truncated command executed. */
TEST(test_uart_link_every_gap_refuses_its_line)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	r->b.avr->data[r->a_pattern] = 1;
	static const char *req = "goal 100 50 20                         \n"; /* 40 bytes */
	for (int i = 0; i < 14; i++)
		send(r, req);
	CHECK(run_for(r, 0.3));
	int ok = 0, overrun = 0;
	for (int i = 0; i < r->n; i++) {
		if (strcmp(r->lines[i], "ok goal x=100.0 y=50.0 tol=20.0") == 0)
			ok++;
		else if (strcmp(r->lines[i], "err overrun") == 0)
			overrun++;
		else
			CHECK_MSG(0, "reply %d: '%s' (a truncated command ran)", i, r->lines[i]);
	}
	uint16_t lost = harness_peek16(&r->b, r->a_rxl);
	printf("  %d ok, %d overrun, %u bytes lost\n", ok, overrun, lost);
	CHECK(overrun >= 2);
	CHECK(ok >= 5);
	CHECK(lost > 40);
}

/* Ten 62-byte lines written back to back: the 255-byte ring takes four, the other six are
 * dropped whole, counted, and the writer never waits. */
TEST(test_uart_link_tx_drops_whole_lines_without_blocking)
{
	run_t *r = start();
	CHECK(r != NULL);
	if (!r)
		return;
	r->b.avr->data[r->a_burst] = 10;
	CHECK(run_for(r, 0.1)); /* 248 bytes take 71 ms on the wire */
	CHECK_EQ(r->b.avr->data[r->a_burst_ok], 4);
	CHECK_EQ(harness_peek16(&r->b, r->a_txd), 6);
	CHECK_EQ(r->n, 4);
	for (int i = 0; i < r->n; i++) {
		char want[61];
		for (int k = 0; k < 60; k++)
			want[k] = (char)('a' + k % 26);
		want[0] = (char)('0' + i / 10);
		want[1] = (char)('0' + i % 10);
		want[60] = '\0';
		CHECK_MSG(strcmp(r->lines[i], want) == 0, "line %d: '%s'", i, r->lines[i]);
	}
	/* Ten calls, no waiting: under 1 ms, where the queued bytes need 71 ms on the wire. */
	printf("  burst of 10 writes: %llu cycles (%.1f µs)\n", (unsigned long long)r->burst_cycles,
	       r->burst_cycles / 16.0);
	CHECK(r->burst_cycles > 0 && r->burst_cycles < SIMBOARD_F_CPU / 1000);
	/* The link recovers. */
	send(r, "link\n");
	CHECK(run_for(r, 0.05));
	CHECK_EQ(r->n, 5);
	if (r->n == 5)
		CHECK(strcmp(r->lines[4], "ok link txdrop=6 rxlost=0 bad=0") == 0);
}

/* Not a check (figures are make bench's): the RX interrupt's cost over every byte above. */
TEST(test_uart_link_rx_interrupt_cost)
{
	CHECK(rx_isr.count > 5000);
	printf("  RX interrupt: %llu bytes, mean %.0f cycles, max %llu cycles (%.1f us)\n",
	       (unsigned long long)rx_isr.count,
	       rx_isr.count ? (double)rx_isr.total / rx_isr.count : 0.0, (unsigned long long)rx_isr.max,
	       rx_isr.max / 16.0);
}
