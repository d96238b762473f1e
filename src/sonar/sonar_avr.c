/*
 * sonar_avr.c: the sonar bank's driver (sonar.h) on the board's sonar timer (board.h: on the
 * ATmega128, Timer3 and its input capture ICP3).
 *
 * Timer3 runs free in normal mode at F_CPU / 8 (0.5 us a tick, 32.77 ms a period); its
 * compare A is a one-shot alarm that steps each slot through its phases, its input capture
 * on ICP3 = PE7 (the 74HC151's output) timestamps the echo's edges in hardware:
 *
 *   IDLE --compare (slot start)--> echo already high? post STUCK, next slot
 *                                  else trigger high, alarm in trig + 1 tick   --> TRIG
 *   TRIG --compare--> trigger low, capture rising edges, alarm in rise timeout  --> RISE
 *   RISE --capture--> t_rise = ICR3, capture falling edges,
 *                     alarm at t_rise + echo window (cut at the slot's guard)   --> FALL
 *   RISE --compare--> post DEAD, next slot
 *   FALL --capture--> post ECHO (ICR3 - t_rise), next slot
 *   FALL --compare--> post NO_ECHO (the window listened), next slot
 *   next slot: select the next sensor's mux channel now (it settles for the rest of the
 *              slot), alarm at slot start + slot: the slot grid never moves, whatever
 *              the sensors do.
 *
 * The ISRs only move that state machine and post raw results to a mailbox (a single-producer,
 * single-consumer ring: no locking); sonar_poll() does the arithmetic in the main loop.
 *
 * Hardware notes
 *  - Flags: "write 1 to clear" ETIFR is written only with bits this driver owns (ICF3, OCF3A).
 *    simavr 1.6 clears every set Timer3 flag on any ETIFR write (docs/simavr.md, trap 4); this driver
 *    uses no other Timer3 flag, and every such write follows a fresh OCR3A, so none is lost.
 *  - After the edge select (ICES3) changes, ICF3 is cleared, as the datasheet asks.
 *  - ICNC3, the capture noise canceller, is on: it delays both edges by 4 cycles alike and
 *    rejects glitches shorter than that (simavr does not model it).
 *  - PE7 has no pull-up (docs/simavr.md, trap 7), and INT7, which shares the pin, is set to an edge
 *    mode and left disabled (trap 3).
 *  - Shared ports: the ISRs own PA0-4 and PC0-2 and update them read-modify-write. Code
 *    that writes other bits of PORTA or PORTC from the main loop must do so with interrupts
 *    off (or with single-bit sbi/cbi writes), or it can undo a mux select or a trigger.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>

#include "clock.h"
#include "fixmath.h"
#include "board.h"
#include "sleep_idle.h"
#include "sonar.h"

#if F_CPU / SONAR_TIMER_PRESCALER != SONAR_TICKS_PER_US * 1000000UL
#error "sonar_avr.c: F_CPU / SONAR_TIMER_PRESCALER must give SONAR_TICKS_PER_US ticks a microsecond"
#endif
#if PIN_MUX_SEL_BIT0 > 5 || PIN_SONAR_TRIG_BIT0 + ROBOT_SONAR_COUNT > 8
#error "sonar_avr.c: mux select or trigger bits do not fit their port"
#endif

#define TRIG_PORT   PORT_REG(PIN_SONAR_TRIG_PORT)
#define TRIG_DDR    DDR_REG(PIN_SONAR_TRIG_PORT)
#define TRIG_MASK   ((uint8_t)(((1u << ROBOT_SONAR_COUNT) - 1u) << PIN_SONAR_TRIG_BIT0))
#define SEL_PORT    PORT_REG(PIN_MUX_SEL_PORT)
#define SEL_DDR     DDR_REG(PIN_MUX_SEL_PORT)
#define SEL_MASK    ((uint8_t)(7u << PIN_MUX_SEL_BIT0))
#define ECHO_MASK   ((uint8_t)(1u << PIN_ECHO_BIT))
#define ECHO_HIGH() ((PIN_REG(PIN_ECHO_PORT) & ECHO_MASK) != 0)

#define LEAD_TICKS  16u  /* least distance of a new alarm from now (8 us) */
#define START_TICKS 200u /* first slot 100 us after sonar_init(): the mux settles */

enum { PH_OFF, PH_IDLE, PH_TRIG, PH_RISE, PH_FALL };

/* State of the ISRs. Written by them, and by the main loop only with interrupts off. */
static struct {
	uint8_t phase;
	uint8_t pos;         /* position in the order of the current slot */
	uint8_t cur;         /* its sensor */
	uint8_t trig_mask;   /* its trigger bit */
	uint16_t slot_start; /* SONAR_TIMER_COUNT at its start */
	uint16_t t_rise;     /* SONAR_TIMER_CAPTURE at its echo's rise */
	uint16_t t_ms;       /* clock_ms() at its start, low 16 bits */
} isr;

/* One raw result as the ISRs post it: sonar_raw_t packed into 5 bytes instead of 9. The
 * sensor is the order's at pos, and the ping time is within a few slots of sonar_poll()'s
 * clock_ms(): both are restored there. */
typedef struct {
	uint16_t t_ms; /* clock_ms() at the slot's start, low 16 bits */
	uint16_t ticks;
	uint8_t pos_kind; /* pos << 2 | kind (sonar_raw_kind_t) */
} posted_t;
_Static_assert(SONAR_ORDER_MAX <= 64 && SONAR_RAW_STUCK <= 3, "pos and kind share a byte");

static volatile posted_t mailbox[SONAR_MAILBOX_LEN];
static volatile uint8_t mb_head; /* written by the ISRs only */
static volatile uint8_t mb_tail; /* written by sonar_poll() only */
static volatile uint16_t lost_count, late_count;
static volatile uint8_t running;

/* Main-loop context, except its timing (p.slot_us, p.trig_us, p.rise_timeout_us, p.order,
 * p.order_len and echo_ticks), which the ISRs read: it changes only while the slots are
 * stopped (sonar_init) or with interrupts off (sonar_set_temperature_dC), so the ISRs need
 * no copy of their own. */
static sonar_bank_t bank;

static void mux_select(uint8_t sensor)
{
	SEL_PORT = (uint8_t)((SEL_PORT & (uint8_t)~SEL_MASK) |
	                     (uint8_t)(MUX_CHANNEL_OF_SONAR(sensor) << PIN_MUX_SEL_BIT0));
}

/* Queues the current slot's result; when the ring is full the result is dropped, counted. */
static void post(uint8_t kind, uint16_t ticks)
{
	uint8_t h = mb_head, next = (uint8_t)((h + 1u) & (SONAR_MAILBOX_LEN - 1u));
	if (next == mb_tail) {
		lost_count = fx_sat_inc_u16(lost_count);
		return;
	}
	mailbox[h].t_ms = isr.t_ms;
	mailbox[h].ticks = ticks;
	mailbox[h].pos_kind = (uint8_t)(isr.pos << 2 | kind);
	mb_head = next;
}

/* Ends the current slot: next sensor selected, alarm at the next slot's start. */
static void next_slot(void)
{
	SONAR_TIMER_INT_MASK &= (uint8_t) ~(1 << SONAR_TIMER_CAPTURE_IE);
	TRIG_PORT &= (uint8_t)~TRIG_MASK;
	uint16_t start = isr.slot_start, slot = SONAR_US_TO_TICKS(bank.p.slot_us[isr.cur]);
	if (++isr.pos >= bank.p.order_len)
		isr.pos = 0;
	isr.cur = bank.p.order[isr.pos];
	isr.trig_mask = (uint8_t)(1u << (PIN_SONAR_TRIG_BIT0 + isr.cur));
	mux_select(isr.cur);
	uint16_t now = SONAR_TIMER_COUNT, next = (uint16_t)(start + slot);
	/* Only if an ISR ran far behind (the guard is 100 us): start at once, never a period late. */
	if ((uint16_t)(now - start) > (uint16_t)(slot - LEAD_TICKS)) {
		next = (uint16_t)(now + LEAD_TICKS);
		late_count = fx_sat_inc_u16(late_count);
	}
	SONAR_TIMER_COMPARE = next;
	/* no stale capture or alarm into the new slot */
	SONAR_TIMER_INT_FLAGS = (1 << SONAR_TIMER_CAPTURE_FLAG) | (1 << SONAR_TIMER_COMPARE_FLAG);
	isr.phase = PH_IDLE;
}

/*
 * The slot's alarm, 3 calls a slot. Budget: 340 cycles (21 us) from vector to reti, checked by
 * test/sim/sonar_avr; the call to clock_ms() forces a third of it in register saves.
 */
ISR(SONAR_TIMER_COMPARE_vect)
{
	switch (isr.phase) {
	case PH_IDLE:
		isr.slot_start = SONAR_TIMER_COMPARE;
		isr.t_ms = (uint16_t)clock_ms();
		mux_select(isr.cur);           /* again, in case a main-loop write undid it */
		__builtin_avr_delay_cycles(2); /* port synchroniser + mux propagation */
		if (ECHO_HIGH()) {
			post(SONAR_RAW_STUCK, 0);
			next_slot();
			break;
		}
		TRIG_PORT |= isr.trig_mask;
		/* From now, not from the slot start: a late ISR still gives a full-length pulse. */
		SONAR_TIMER_COMPARE =
				(uint16_t)(SONAR_TIMER_COUNT + SONAR_US_TO_TICKS(bank.p.trig_us) + 1u);
		isr.phase = PH_TRIG;
		break;
	case PH_TRIG:
		TRIG_PORT &= (uint8_t)~isr.trig_mask; /* the module starts on this falling edge */
		SONAR_TIMER_COMPARE =
				(uint16_t)(SONAR_TIMER_COUNT + SONAR_US_TO_TICKS(bank.p.rise_timeout_us));
		SONAR_TIMER_CONTROL_B |= (1 << SONAR_TIMER_CAPTURE_RISING);
		SONAR_TIMER_INT_FLAGS = (1 << SONAR_TIMER_CAPTURE_FLAG);
		if (ECHO_HIGH()) { /* went high within the trigger: not an echo */
			post(SONAR_RAW_STUCK, 0);
			next_slot();
			break;
		}
		SONAR_TIMER_INT_MASK |= (1 << SONAR_TIMER_CAPTURE_IE);
		isr.phase = PH_RISE;
		break;
	case PH_RISE:
		post(SONAR_RAW_DEAD, 0);
		next_slot();
		break;
	case PH_FALL:
		post(SONAR_RAW_NO_ECHO, (uint16_t)(SONAR_TIMER_COMPARE - isr.t_rise));
		next_slot();
		break;
	default:
		break;
	}
}

/* The echo's edges, 2 calls a slot. Budget: 340 cycles (21 us), checked by test/sim/sonar_avr
 * (the longest: a contact-range echo, rise, fall and the next slot in one call). */
ISR(SONAR_TIMER_CAPTURE_vect)
{
	uint16_t t = SONAR_TIMER_CAPTURE;
	if (isr.phase == PH_RISE) {
		isr.t_rise = t;
		SONAR_TIMER_CONTROL_B &= (uint8_t) ~(1 << SONAR_TIMER_CAPTURE_RISING);
		/* Window: the echo of max range, but never past the slot's guard (cold air or a
		 * late-rising module); in 32 bits, as the window can be near a whole period. */
		uint32_t end = (uint32_t)(uint16_t)(t - isr.slot_start) + bank.echo_ticks[isr.cur];
		uint16_t limit = (uint16_t)(SONAR_US_TO_TICKS(bank.p.slot_us[isr.cur]) -
		                            SONAR_US_TO_TICKS(SONAR_GUARD_US));
		if (end > limit)
			end = limit;
		SONAR_TIMER_COMPARE = (uint16_t)(isr.slot_start + (uint16_t)end);
		/* edge switch artefact; rise-timeout race */
		SONAR_TIMER_INT_FLAGS = (1 << SONAR_TIMER_CAPTURE_FLAG) | (1 << SONAR_TIMER_COMPARE_FLAG);
		isr.phase = PH_FALL;
		if (!ECHO_HIGH()) { /* fell before the switch: too short to range */
			post(SONAR_RAW_ECHO, 0);
			next_slot();
		}
	} else if (isr.phase == PH_FALL) {
		post(SONAR_RAW_ECHO, (uint16_t)(t - isr.t_rise));
		next_slot();
	} else {
		SONAR_TIMER_INT_MASK &= (uint8_t) ~(1 << SONAR_TIMER_CAPTURE_IE);
	}
}

sonar_err_t sonar_init(const sonar_params_t *p)
{
	sonar_params_t def;
	if (!p) {
		sonar_params_default(&def);
		p = &def;
	}
	sonar_stop();
	sonar_err_t err = sonar_bank_init(&bank, p);
	if (err != SONAR_OK)
		return err;

	TRIG_PORT &= (uint8_t)~TRIG_MASK;
	TRIG_DDR |= TRIG_MASK;
	SEL_DDR |= SEL_MASK;
	DDR_REG(PIN_ECHO_PORT) &= (uint8_t)~ECHO_MASK;
	PORT_REG(PIN_ECHO_PORT) &= (uint8_t)~ECHO_MASK; /* no pull-up on the echo */
	/* The echo pin's external interrupt, where it has one: an edge mode, left off. */
	SONAR_ECHO_INT_EDGE_MODE();

	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		isr.pos = 0;
		isr.cur = bank.p.order[0];
		isr.trig_mask = (uint8_t)(1u << (PIN_SONAR_TRIG_BIT0 + isr.cur));
		mux_select(isr.cur);
		mb_head = mb_tail = 0;
		lost_count = late_count = 0;

		SONAR_TIMER_CONTROL_A = 0; /* normal mode, compare outputs off */
		SONAR_TIMER_CONTROL_C = 0;
		/* clk / 8, capture falling edges */
		SONAR_TIMER_CONTROL_B = (1 << SONAR_TIMER_NOISE_CANCEL) | SONAR_TIMER_CLOCK_DIV8;
		SONAR_TIMER_COMPARE = (uint16_t)(SONAR_TIMER_COUNT + START_TICKS);
		SONAR_TIMER_INT_FLAGS = (1 << SONAR_TIMER_CAPTURE_FLAG) | (1 << SONAR_TIMER_COMPARE_FLAG);
		SONAR_TIMER_INT_MASK =
				(uint8_t)((SONAR_TIMER_INT_MASK & (uint8_t) ~(1 << SONAR_TIMER_CAPTURE_IE)) |
		                  (1 << SONAR_TIMER_COMPARE_IE));
		isr.phase = PH_IDLE;
		running = 1;
	}
	return SONAR_OK;
}

void sonar_stop(void)
{
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		SONAR_TIMER_INT_MASK &=
				(uint8_t) ~((1 << SONAR_TIMER_CAPTURE_IE) | (1 << SONAR_TIMER_COMPARE_IE));
		SONAR_TIMER_CONTROL_B = 0; /* the timer stopped */
		TRIG_PORT &= (uint8_t)~TRIG_MASK;
		isr.phase = PH_OFF;
		running = 0;
	}
}

uint8_t sonar_poll(void)
{
	uint8_t mask = 0, head = mb_head; /* results posted after this read wait for next time */
	/* Every result up to head was posted before now: its age, now - t_ms in 16 bits, is a
	 * few slots (at most SONAR_MAILBOX_LEN + 1 of them, far below 65 s). */
	uint32_t now = clock_ms();
	while (mb_tail != head) {
		uint8_t t = mb_tail;
		sonar_raw_t r;
		uint8_t pk = mailbox[t].pos_kind;
		r.t_ms = now - (uint16_t)((uint16_t)now - mailbox[t].t_ms);
		r.ticks = mailbox[t].ticks;
		r.pos = (uint8_t)(pk >> 2);
		r.kind = (uint8_t)(pk & 3u);
		r.sensor = bank.p.order[r.pos];
		mb_tail = (uint8_t)((t + 1u) & (SONAR_MAILBOX_LEN - 1u)); /* entry copied: free it */
		mask |= sonar_bank_feed(&bank, &r);
	}
	bank.updated = mask;
	return mask;
}

uint16_t sonar_lost(void)
{
	uint16_t n;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		n = lost_count;
	}
	return n;
}

uint16_t sonar_late(void)
{
	uint16_t n;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		n = late_count;
	}
	return n;
}

const sonar_bank_t *sonar_bank(void)
{
	return &bank;
}

uint8_t sonar_fresh(void)
{
	return mb_head != mb_tail;
}

void sonar_sleep_until_fresh(void)
{
	set_sleep_mode(SLEEP_MODE_IDLE);
	cli();
	while (mb_head == mb_tail && running)
		sleep_idle_once();
	sei();
}

sonar_err_t sonar_set_temperature_dC(int16_t temperature_dC)
{
	uint32_t cm_q22;
	uint16_t echo[ROBOT_SONAR_COUNT];
	sonar_err_t err = sonar_bank_timing(&bank, temperature_dC, &cm_q22, echo);
	if (err == SONAR_OK) {
		/* The capture ISR reads echo_ticks: no torn 16-bit value. */
		ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
			for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
				bank.echo_ticks[i] = echo[i];
		}
		bank.cm_q22 = cm_q22;
		bank.p.temperature_dC = temperature_dC;
	}
	return err;
}
