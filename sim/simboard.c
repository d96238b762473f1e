/* simboard: see simboard.h. */
#include "simboard.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <avr_extint.h>
#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_elf.h>
#include <sim_cycle_timers.h>

#include "board.h"

#define LINK_UART_NAME ('0' + LINK_USART_NUM)

/* simavr 1.6 sleeps wall-clock time while the MCU sleeps; we want to run ahead of it. The
 * cycles the MCU spends asleep are counted instead: the firmware's CPU load. Each turn of
 * simavr's loop while asleep advances the clock by how_long + 1 cycles (up to the next cycle
 * timer, and one more): all of them asleep. Counting only how_long made every timer event
 * during sleep (tens of thousands a second) an awake cycle. */
static void no_wall_clock_sleep(avr_t *avr, avr_cycle_count_t how_long)
{
	simboard_t *b = avr->custom.data;
	if (b)
		b->sleep_cycles += how_long + 1;
}

/* simavr's default logger prints every message of the ELF loader (which has no avr to take a
 * level from) on stdout, where robotsim's summary line must come last. Errors go to stderr;
 * the rest is dropped. */
static void quiet_logger(avr_t *avr, const int level, const char *format, va_list ap)
{
	(void)avr;
	if (level <= LOG_ERROR) {
		fputs("simavr: ", stderr);
		vfprintf(stderr, format, ap);
	}
}

/* simavr polls a level-triggered INT every cycle while its pin is low (docs/simavr.md,
 * traps 3 and 17): off, at load and after every reset, as the firmware uses edges. */
static void no_level_polling(avr_t *avr)
{
	for (int i = 0; i < 8; i++)
		avr_extint_set_strict_lvl_trig(avr, i, 0);
}

/* The AVR architecture an ELF is built for (e_flags' low 7 bits: 51 = avr51, 6 = avr6), or
 * -1 when the file is not a 32-bit little-endian AVR ELF (ELF32 header: e_machine at byte
 * 18, e_flags at 36). */
static int elf_avr_arch(const char *path)
{
	unsigned char h[52];
	FILE *f = fopen(path, "rb");
	if (!f)
		return -1;
	size_t n = fread(h, 1, sizeof h, f);
	fclose(f);
	if (n != sizeof h || memcmp(h, "\177ELF", 4) != 0 || h[4] != 1 || h[5] != 1)
		return -1;
	if ((h[18] | h[19] << 8) != 83) /* EM_AVR */
		return -1;
	uint32_t flags =
			(uint32_t)h[36] | (uint32_t)h[37] << 8 | (uint32_t)h[38] << 16 | (uint32_t)h[39] << 24;
	return (int)(flags & 0x7Fu);
}

/* The board of each AVR architecture this project builds for. */
static const char *board_of_arch(int arch)
{
	return arch == 51 ? "atmega128 (avr51)" : arch == 6 ? "mega2560 (avr6)" : "another AVR";
}

int simboard_load(simboard_t *b, const char *elf_path)
{
	memset(b, 0, sizeof *b);
	/* A firmware of the other board would run in the wrong core: registers and vectors
	 * elsewhere, 2- or 3-byte return addresses. Refused before simavr reads it. */
	int arch = elf_avr_arch(elf_path);
	if (arch >= 0 && arch != BOARD_ELF_ARCH) {
		fprintf(stderr,
		        "simboard: '%s' is built for %s, this simulator for %s: build both with "
		        "the same BOARD (make BOARD=%s)\n",
		        elf_path, board_of_arch(arch), board_of_arch(BOARD_ELF_ARCH), BOARD_NAME);
		return -1;
	}
	avr_global_logger_set(quiet_logger);
	elf_firmware_t *fw = calloc(1, sizeof *fw);
	if (!fw) {
		fprintf(stderr, "simboard: out of memory\n");
		return -1;
	}
	if (elf_read_firmware(elf_path, fw) != 0 || fw->flashsize == 0) {
		fprintf(stderr, "simboard: cannot read firmware ELF '%s'\n", elf_path);
		free(fw);
		return -1;
	}
	b->avr = avr_make_mcu_by_name(BOARD_SIM_MCU);
	if (!b->avr) {
		fprintf(stderr, "simboard: simavr has no " BOARD_SIM_MCU " core\n");
		free(fw);
		return -1;
	}
	avr_init(b->avr);
	b->avr->log = LOG_ERROR;
	avr_load_firmware(b->avr, fw);
	/* The ELF carries no AVR_MCU() tag (docs/simavr.md, trap 2): set the clock here (trap 9). */
	b->avr->frequency = SIMBOARD_F_CPU;
	b->avr->sleep = no_wall_clock_sleep; /* trap 6 */
	b->avr->custom.data = b;             /* unused by simavr after avr_init(): our back pointer */
	uint32_t no_flags = 0;               /* trap 5 */
	avr_ioctl(b->avr, AVR_IOCTL_UART_SET_FLAGS('0'), &no_flags);
	avr_ioctl(b->avr, AVR_IOCTL_UART_SET_FLAGS('1'), &no_flags);
	no_level_polling(b->avr);
	b->symbols_elf = fw;
	/* avr-libc's start-up code: the vector table ends where the trampolines begin. */
	long vectors_end = simboard_symbol(b, "__trampolines_start"),
		 bad = simboard_symbol(b, "__bad_interrupt");
	b->vectors_end = vectors_end > 0 ? (uint32_t)vectors_end : 0;
	b->bad_interrupt = bad > 0 ? (uint32_t)bad : 0;
	/* The linker's _end closes .data, .bss and .noinit (which the ELF loader does not
	 * count); without the symbol, .data + .bss from SRAM's start (board.h). */
	long end = simboard_symbol(b, "_end");
	b->data_end = end > 0 ? (uint32_t)end : fw->datasize + fw->bsssize + BOARD_SRAM_START;
	return 0;
}

void simboard_free(simboard_t *b)
{
	if (b->avr)
		avr_terminate(b->avr);
	free(b->tx_queue);
	b->tx_queue = NULL;
	b->tx_head = b->tx_tail = b->tx_cap = 0;
	/* The ELF image is owned by simavr's loader once loaded; keep it until exit. */
	b->avr = NULL;
}

long simboard_symbol(const simboard_t *b, const char *name)
{
	const elf_firmware_t *fw = b->symbols_elf;
	if (!fw)
		return -1;
	for (uint32_t i = 0; i < fw->symbolcount; i++) {
		const avr_symbol_t *s = fw->symbol[i];
		if (s && strcmp(s->symbol, name) == 0) {
			/* The GNU linker puts SRAM at 0x800000 in the ELF's flat address space. */
			return (s->addr >= 0x800000u) ? (long)(s->addr - 0x800000u) : (long)s->addr;
		}
	}
	return -1;
}

#define STACK_PAINT 0xA5

void simboard_paint_stack(simboard_t *b)
{
	for (uint32_t a = b->data_end; a <= b->avr->ramend; a++)
		b->avr->data[a] = STACK_PAINT;
}

unsigned simboard_stack_peak(const simboard_t *b)
{
	uint32_t a = b->data_end;
	while (a <= b->avr->ramend && b->avr->data[a] == STACK_PAINT)
		a++;
	return (unsigned)(b->avr->ramend + 1 - a);
}

uint32_t simboard_peek(const simboard_t *b, long addr, int n)
{
	uint32_t v = 0;
	for (int k = n - 1; k >= 0; k--)
		v = (v << 8) | b->avr->data[addr + k];
	return v;
}

void simboard_poke(simboard_t *b, long addr, uint32_t v, int n)
{
	for (int k = 0; k < n; k++)
		b->avr->data[addr + k] = (uint8_t)(v >> (8 * k));
}

double simboard_time_s(const simboard_t *b)
{
	return (double)b->avr->cycle / (double)b->avr->frequency;
}

avr_irq_t *simboard_pin(simboard_t *b, char port, int bit)
{
	return avr_io_getirq(b->avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
}

void simboard_set_pin(simboard_t *b, char port, int bit, int level)
{
	avr_raise_irq(simboard_pin(b, port, bit), level ? 1 : 0);
}

int simboard_get_pin(simboard_t *b, char port, int bit)
{
	avr_ioport_state_t st;
	if (avr_ioctl(b->avr, AVR_IOCTL_IOPORT_GETSTATE(port), &st) != 0)
		return 0;
	/* Outputs read back what PORT drives; inputs what the pin is driven to. */
	return ((st.ddr >> bit) & 1) ? ((st.port >> bit) & 1) : ((st.pin >> bit) & 1);
}

/* Batches of instructions (docs/simavr.md, trap 19). simavr's core runs instructions back
 * to back, without a turn of its loop in between, while the CPU is awake, no interrupt is
 * pending and no cycle timer is due, for at most avr->run_cycle_limit cycles (1 by default: a turn of the loop, the timers
 * and the interrupts after every instruction, most of the run's time). Between two
 * instructions of a batch the loop would have done nothing: timers still fire at the cycle
 * they are due, interrupts are taken after the same instructions, what the firmware sees is
 * the same to the cycle. What only simboard_run() looks at between two turns is kept by
 * ending a batch where it matters: after an instruction that made the line callback run
 * (it may stop the run), one instruction at a time through the interrupt vectors and
 * __bad_interrupt (a stray interrupt's jump to 0 is seen at once), and at the slice's end
 * (later only when a part arms a timer during the batch: then at that timer or the next
 * interrupt or sleep; nothing between slices depends on the exact cycle). A jump to 0 by
 * other ways (a null function pointer) is not seen at once any more. With avr-gdb attached
 * (another run function) there are no batches: it steps instruction by instruction. */
static void end_batch(avr_t *avr)
{
	/* The core goes on only while the count exceeds the instruction's cycles; the limit
	 * holds the count at 1 should a timer be armed later in the same instruction. */
	avr->run_cycle_limit = 1;
	avr->run_cycle_count = 1;
}

static void uart_output_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	simboard_t *b = param;
	char c = (char)value;
	if (c == '\r')
		return;
	if (c == '\n') {
		b->uart_line[b->uart_len] = '\0';
		if (b->on_line) {
			b->on_line(b->on_line_ctx, b->uart_line);
			end_batch(b->avr); /* it may have stopped the run */
		}
		b->uart_len = 0;
		return;
	}
	if (b->uart_len < SIMBOARD_UART_LINE_MAX - 1)
		b->uart_line[b->uart_len++] = c;
}

void simboard_uart_listen(simboard_t *b, simboard_line_fn fn, void *ctx)
{
	b->on_line = fn;
	b->on_line_ctx = ctx;
	avr_irq_register_notify(
			avr_io_getirq(b->avr, AVR_IOCTL_UART_GETIRQ(LINK_UART_NAME), UART_IRQ_OUTPUT),
			uart_output_hook, b);
}

/* One byte every 11 bit times: simavr 1.6 reads its RX FIFO at 11 (it counts a parity bit
 * even for 8N1); at 10 an unbroken stream overflows its 64-byte FIFO after ~640 bytes. */
static avr_cycle_count_t byte_cycles(const avr_t *avr)
{
	return (avr->frequency * 11u) / LINK_BAUD;
}

static avr_cycle_count_t uart_tx_tick(avr_t *avr, avr_cycle_count_t when, void *param)
{
	simboard_t *b = param;
	if (b->tx_head == b->tx_tail) {
		b->tx_head = b->tx_tail = 0;
		b->tx_timer_armed = 0;
		return 0;
	}
	uint8_t byte = b->tx_queue[b->tx_tail++];
	avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(LINK_UART_NAME), UART_IRQ_INPUT), byte);
	return when + byte_cycles(avr);
}

int simboard_uart_send(simboard_t *b, const char *bytes, size_t len)
{
	if (len == 0)
		return 0;
	if (len > b->tx_cap - b->tx_head) {
		/* Move what is left to the front, and grow when that is not room enough. */
		size_t left = b->tx_head - b->tx_tail;
		if (b->tx_tail)
			memmove(b->tx_queue, b->tx_queue + b->tx_tail, left);
		b->tx_head = left;
		b->tx_tail = 0;
		if (len > b->tx_cap - left) {
			size_t cap = b->tx_cap ? b->tx_cap : 4096;
			while (cap - left < len) {
				if (cap > ((size_t)-1) / 2) {
					fprintf(stderr, "simboard: UART send queue: %zu bytes is too many\n", len);
					return -1;
				}
				cap *= 2;
			}
			uint8_t *q = realloc(b->tx_queue, cap);
			if (!q) {
				fprintf(stderr, "simboard: UART send queue: out of memory for %zu bytes\n", cap);
				return -1;
			}
			b->tx_queue = q;
			b->tx_cap = cap;
		}
	}
	memcpy(b->tx_queue + b->tx_head, bytes, len);
	b->tx_head += len;
	if (!b->tx_timer_armed && b->tx_head != b->tx_tail) {
		b->tx_timer_armed = 1;
		avr_cycle_timer_register(b->avr, byte_cycles(b->avr), uart_tx_tick, b);
	}
	return 0;
}

size_t simboard_uart_queued(const simboard_t *b)
{
	return b->tx_head - b->tx_tail;
}

/* The reset detector: a timer that fires every SENTINEL_US while nothing clears it. */
#define SENTINEL_US 500u

static avr_cycle_count_t sentinel_tick(avr_t *avr, avr_cycle_count_t when, void *param)
{
	simboard_t *b = param;
	b->sentinel_cycle = when;
	return when + (avr->frequency / 1000000u) * SENTINEL_US;
}

static void arm_sentinel(simboard_t *b)
{
	b->sentinel_cycle = b->avr->cycle;
	avr_cycle_timer_register_usec(b->avr, SENTINEL_US, sentinel_tick, b);
}

void simboard_on_reset(simboard_t *b, simboard_reset_fn fn, void *ctx)
{
	b->on_reset = fn;
	b->on_reset_ctx = ctx;
}

/* After avr_reset(): no cycle timer is left, and strict level triggering is on again
 * (docs/simavr.md, trap 17). Re-arm ours, then the harness's. */
static void after_reset(simboard_t *b)
{
	b->resets++;
	no_level_polling(b->avr);
	arm_sentinel(b);
	b->tx_timer_armed = 0;
	if (b->tx_head != b->tx_tail) {
		b->tx_timer_armed = 1;
		avr_cycle_timer_register(b->avr, byte_cycles(b->avr), uart_tx_tick, b);
	}
	if (b->on_reset)
		b->on_reset(b->on_reset_ctx);
}

static void batch_until(const simboard_t *b, avr_cycle_count_t deadline)
{
	avr_t *avr = b->avr;
	if (avr->run != avr_callback_run_raw || avr->pc < b->vectors_end ||
	    avr->pc == b->bad_interrupt) {
		end_batch(avr);
		return;
	}
	avr_cycle_count_t left = deadline - avr->cycle;
	avr->run_cycle_limit = left;
	if (avr->run_cycle_count > left)
		avr->run_cycle_count = left;
}

void simboard_on_step(simboard_t *b, simboard_step_fn fn, void *ctx)
{
	b->on_step = fn;
	b->on_step_ctx = ctx;
}

/* One turn of simavr's loop, its cycles reported: asleep as no_wall_clock_sleep() counts
 * them, the rest awake, at the instruction that ran or, when the CPU was asleep, at the
 * vector it woke into (the interrupt's entry). */
static int step_counted(simboard_t *b)
{
	avr_t *avr = b->avr;
	uint32_t pc = avr->pc;
	int was_awake = avr->state == cpu_Running;
	avr_cycle_count_t cycle = avr->cycle;
	uint64_t slept = b->sleep_cycles;
	int state = avr_run(avr);
	slept = b->sleep_cycles - slept;
	uint64_t awake = (uint64_t)(avr->cycle - cycle) - slept;
	b->on_step(b->on_step_ctx, was_awake ? pc : (uint32_t)avr->pc, awake, slept);
	return state;
}

int simboard_run(simboard_t *b, double seconds, const volatile int *stop)
{
	avr_t *avr = b->avr;
	avr_cycle_count_t deadline = avr->cycle + (avr_cycle_count_t)(seconds * avr->frequency);
	avr_cycle_count_t stale = (avr->frequency / 1000000u) * SENTINEL_US * 3u;
	int state = cpu_Running;
	if (b->sentinel_cycle == 0)
		arm_sentinel(b);
	while (avr->cycle < deadline && !(stop && *stop)) {
		if (b->on_step) {
			end_batch(avr);
			state = step_counted(b);
		} else {
			batch_until(b, deadline);
			state = avr_run(avr);
		}
		/* cpu_Stopped: halted by a debugger (gdb), no cycle passes; the caller waits. */
		if (state == cpu_Done || state == cpu_Crashed || state == cpu_Stopped)
			break;
		/* A reset shows as the PC back at the vector (seen at once) or, whatever the order
		 * inside avr_run(), as the sentinel's timer gone silent. */
		if (avr->pc == 0 || avr->cycle - b->sentinel_cycle > stale)
			after_reset(b);
	}
	return state;
}

avr_t *simboard_bare_mcu(void)
{
	avr_t *avr = avr_make_mcu_by_name(BOARD_SIM_MCU);
	if (!avr)
		return NULL;
	avr_init(avr);
	avr->frequency = SIMBOARD_F_CPU;
	avr->log = LOG_ERROR;
	return avr;
}

void simboard_advance_timers(avr_t *avr, avr_cycle_count_t target)
{
	while (avr->cycle < target) {
		avr_cycle_count_t wait = avr_cycle_timer_process(avr);
		avr->cycle = (avr->cycle + wait < target) ? avr->cycle + wait : target;
	}
	avr_cycle_timer_process(avr);
}
