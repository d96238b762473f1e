/*
 * Host tests of the command link's receive ring and line discipline (include/link_rx.h,
 * src/link/link_rx.c): the producer (the RX interrupt's link_rx_put / link_rx_lost) and the
 * consumer (the main loop) played in turn.
 *
 * What must hold: a line the ring kept whole is delivered exactly, in order; input that was
 * lost reads as LINK_RX_LOST events that end the damaged line, so that the next line is
 * clean, and never more events than lines lost; a `stop` line that arrived whole is never
 * swallowed: it is delivered as text or as LINK_RX_STOP; link_rx_take_stop() reports it as
 * its '\n' arrives, and link_rx_stop_ahead() holds from then until the reader has read it.
 * A random test checks all of it against the lines sent, under random reading patterns.
 */
#include <stdlib.h>
#include <string.h>

#include "link_rx.h"
#include "testlib.h"

static link_rx_t rx;

static void put_str(const char *s)
{
	for (; *s; s++)
		link_rx_put(&rx, (uint8_t)*s);
}

/* Reads everything now readable into out (events as '#' for LOST, '!' for STOP). */
static void drain(char *out, size_t size)
{
	size_t n = 0;
	int16_t c;
	while ((c = link_rx_get(&rx)) != LINK_RX_NONE && n + 1 < size)
		out[n++] = c == LINK_RX_LOST ? '#' : c == LINK_RX_STOP ? '!' : (char)c;
	out[n] = '\0';
}

TEST(test_link_rx_delivers_lines_and_bytes_as_sent)
{
	link_rx_init(&rx);
	char out[128];
	put_str("goal 1 2\r\n\tx\x01\n");
	CHECK(link_rx_pending(&rx));
	CHECK_EQ(link_rx_peek(&rx), 'g');
	drain(out, sizeof out);
	CHECK(strcmp(out, "goal 1 2\r\n\tx\x01\n") == 0);
	CHECK(!link_rx_pending(&rx));
	CHECK_EQ(link_rx_peek(&rx), LINK_RX_NONE);
	/* The two values the ring uses for its events arrive as another bad byte. */
	link_rx_put(&rx, 0xFF);
	link_rx_put(&rx, 0xFE);
	CHECK_EQ(link_rx_get(&rx), LINK_RX_BAD);
	CHECK_EQ(link_rx_get(&rx), LINK_RX_BAD);
	CHECK_EQ(rx.lost, 0);
	CHECK(!link_rx_take_stop(&rx));
}

/* The ring full: the rest of the line that did not fit is dropped to its line end, and the
 * stretch reads as one LOST once the reader reaches it, without waiting for more input. */
TEST(test_link_rx_overflow_is_one_lost_ending_the_line)
{
	link_rx_init(&rx);
	char out[256];
	for (int i = 0; i < 20; i++)
		put_str("status\n"); /* 140 bytes into 63 */
	drain(out, sizeof out);
	/* Nine whole lines fill the ring to its last byte; then the event: nothing after it. */
	CHECK(strcmp(out, "status\nstatus\nstatus\nstatus\nstatus\n"
	                  "status\nstatus\nstatus\nstatus\n#") == 0);
	CHECK_EQ(rx.lost, 140 - 63);
	CHECK(!link_rx_pending(&rx));
	/* The next line, seconds later, is clean. */
	put_str("stop\n");
	drain(out, sizeof out);
	CHECK(strcmp(out, "stop\n") == 0);
}

/* The LOST waits while the ring is full, and goes in before the next byte stored. */
TEST(test_link_rx_lost_goes_before_the_next_byte)
{
	link_rx_init(&rx);
	char out[256];
	for (int i = 0; i < 10; i++)
		put_str("abcdefghi\n"); /* 100 bytes: the ring keeps 63 */
	CHECK_EQ(rx.lost, 37);
	CHECK_EQ(link_rx_get(&rx), 'a'); /* one slot free: not enough for LOST and a byte */
	put_str("x\n");
	CHECK_EQ(rx.lost, 39); /* a new stretch, merged with the pending one */
	drain(out, sizeof out);
	CHECK(strcmp(out, "bcdefghi\nabcdefghi\nabcdefghi\n"
	                  "abcdefghi\nabcdefghi\nabcdefghi\nabc#") == 0);
	put_str("y\n");
	drain(out, sizeof out);
	CHECK(strcmp(out, "y\n") == 0);
}

/* An overrun or framing error (link_rx_lost) damages its line: refused up to its '\n'. A
 * damaged `stop` is not a stop (not every byte of it arrived). */
TEST(test_link_rx_damaged_line_is_dropped_to_its_end)
{
	link_rx_init(&rx);
	char out[128];
	put_str("goal 1");
	link_rx_lost(&rx);
	put_str("00 50\nsto");
	link_rx_lost(&rx);
	put_str("p\nstatus\n");
	drain(out, sizeof out);
	CHECK(strcmp(out, "goal 1#sto#status\n") == 0);
	CHECK(!link_rx_take_stop(&rx));
	CHECK(!link_rx_stop_ahead(&rx));
	CHECK_EQ(rx.lost, 2 + 6 + 2);
}

/* A damaged line whose '\n' was lost too ends at a pause of idle_ms with nothing received. */
TEST(test_link_rx_pause_ends_a_damaged_line)
{
	link_rx_init(&rx);
	char out[64];
	put_str("goal 1");
	link_rx_lost(&rx);
	put_str("00");
	uint8_t t = 200;
	link_rx_idle(&rx, t, 100); /* sees the activity */
	CHECK(!link_rx_pending(&rx) || link_rx_peek(&rx) == 'g');
	drain(out, sizeof out);
	CHECK(strcmp(out, "goal 1") == 0); /* the stretch is still open: no event yet */
	link_rx_idle(&rx, (uint8_t)(t + 99), 100);
	CHECK_EQ(link_rx_peek(&rx), LINK_RX_NONE);
	link_rx_idle(&rx, (uint8_t)(t + 100), 100); /* wraps past 255: 8-bit time */
	CHECK_EQ(link_rx_peek(&rx), LINK_RX_LOST);
	put_str("stop\n"); /* a clean line, and a stop */
	CHECK(link_rx_take_stop(&rx));
	drain(out, sizeof out);
	CHECK(strcmp(out, "#stop\n") == 0);
	/* A pause in a clean line changes nothing (a person typing). */
	put_str("sto");
	link_rx_idle(&rx, 0, 100);
	link_rx_idle(&rx, 250, 100);
	put_str("p\n");
	CHECK(link_rx_take_stop(&rx));
	drain(out, sizeof out);
	CHECK(strcmp(out, "stop\n") == 0);
}

/* Which lines are stops: exactly those the parser runs as `stop`. */
TEST(test_link_rx_recognises_stop_lines_as_the_parser_does)
{
	char longest[64], too_long[64];
	snprintf(longest, sizeof longest, "stop%*s\r\n", CMD_LINE_MAX - 4, "");
	snprintf(too_long, sizeof too_long, "stop%*s\n", CMD_LINE_MAX - 3, "");
	const char *const stops[] = {
		"stop\n", "STOP\n", "sToP\n", "  stop\n", "\tstop \t \n", "st\rop\r\n", longest,
	};
	const char *const others[] = {
		"stops\n", "sto p\n", "s\ntop\n",   "xstop\n", "stop x\n",
		"go\n",    "\n",      "stop\x01\n", too_long,  "st\xcfp\n",
	};
	for (size_t i = 0; i < sizeof stops / sizeof stops[0]; i++) {
		link_rx_init(&rx);
		put_str(stops[i]);
		CHECK_MSG(link_rx_take_stop(&rx), "not a stop: '%s'", stops[i]);
		CHECK(link_rx_stop_ahead(&rx));
		char out[128];
		drain(out, sizeof out);
		CHECK(!link_rx_stop_ahead(&rx));
		CHECK(!link_rx_take_stop(&rx));
	}
	for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
		link_rx_init(&rx);
		put_str(others[i]);
		CHECK_MSG(!link_rx_take_stop(&rx), "taken for a stop: '%s'", others[i]);
		CHECK(!link_rx_stop_ahead(&rx));
	}
}

/* A stop behind a full ring: recognised at once, kept as STOP in its place, ahead until
 * read; a stop whose start was kept reads as that start and STOP (one line). */
TEST(test_link_rx_stop_behind_a_full_ring)
{
	link_rx_init(&rx);
	char out[256];
	for (int i = 0; i < 12; i++)
		put_str("status\n");
	put_str("go\n");
	put_str("stop\n");
	CHECK(link_rx_take_stop(&rx));
	CHECK(link_rx_stop_ahead(&rx));
	drain(out, sizeof out);
	CHECK(strcmp(out, "status\nstatus\nstatus\nstatus\nstatus\n"
	                  "status\nstatus\nstatus\nstatus\n#!") == 0);
	CHECK(!link_rx_stop_ahead(&rx));
	/* The stop's own start kept, its end lost. */
	link_rx_init(&rx);
	for (int i = 0; i < 9; i++)
		put_str("status\n"); /* 63: full */
	CHECK_EQ(link_rx_get(&rx), 's');
	CHECK_EQ(link_rx_get(&rx), 't');
	put_str("stop\n"); /* "st" fit, "op\n" does not */
	CHECK(link_rx_take_stop(&rx));
	drain(out, sizeof out);
	CHECK(strcmp(out + strlen(out) - 4, "\nst!") == 0);
	/* A go after the stop, read after it: the stop is no longer ahead by then. */
	link_rx_init(&rx);
	put_str("stop\ngo\n");
	CHECK(link_rx_stop_ahead(&rx));
	for (int i = 0; i < 5; i++)
		link_rx_get(&rx);
	CHECK(!link_rx_stop_ahead(&rx));
	CHECK_EQ(link_rx_get(&rx), 'g');
}

/* ---- random: lines sent, bytes lost, reading at random; everything checked after ---- */

#define R_LINES 400
#define R_OPS   200000

typedef struct {
	char text[64]; /* as sent, with its '\n' */
	int stop;      /* a stop line (the parser would run it) */
	int damaged;   /* a byte of it lost by the "USART" (overrun or framing error) */
	int put_nl;    /* op index at which its '\n' was put (-1: not put as such) */
} r_line_t;

typedef struct {
	char text[160]; /* what came before the end, as read */
	int end;        /* '\n', LINK_RX_LOST or LINK_RX_STOP */
	int op;         /* op index of the read that ended it */
} r_rec_t;

static r_line_t lines[R_LINES];
static r_rec_t recs[R_LINES * 2 + 8];
static int n_recs;
static unsigned char ahead_after[R_OPS]; /* link_rx_stop_ahead() after each op */

/* A unique line: stop lines differ by blanks and case, others by a number. */
static void make_line(r_line_t *l, int id)
{
	int kind = rand() % 8;
	char *t = l->text;
	l->stop = 0;
	if (kind < 3) {
		int lead = id % 4, trail = (id / 4) % 4, caps = (id / 16) % 16;
		int n = 0;
		for (int i = 0; i < lead; i++)
			t[n++] = (i & 1) ? '\t' : ' ';
		for (int i = 0; i < 4; i++)
			t[n++] = (char)("stop"[i] - (((caps >> i) & 1) ? 32 : 0));
		for (int i = 0; i < trail; i++)
			t[n++] = (i & 1) ? '\r' : ' ';
		for (int i = 0; i < (id / 256) % 8; i++)
			t[n++] = ' ';
		t[n++] = '\n';
		t[n] = '\0';
		l->stop = 1;
	} else if (kind == 3) {
		/* Not a stop: too long, or a near miss. */
		snprintf(t, 64, (id & 1) ? "stop%*s\n" : "stop %d\n", (id & 1) ? 45 + id % 10 : id, "");
	} else if (kind == 4) {
		snprintf(t, 64, "%*s\n", 1 + id % 40, ""); /* blank */
	} else if (kind == 5) {
		snprintf(t, 64, "x\xfe\xff\x01%d\n", id); /* bad bytes */
	} else {
		snprintf(t, 64, "status %d\n", id);
	}
	l->damaged = 0;
	l->put_nl = -1;
}

/* The bytes a line's text reads back as. */
static void as_read(const char *s, char *out)
{
	for (; *s; s++, out++)
		*out = ((uint8_t)*s >= LINK_RX_CODE_STOP) ? (char)LINK_RX_BAD : *s;
	*out = '\0';
}

/* The records between two lines delivered whole (lines skipped[0..n-1] not delivered):
 * a LOST only for lost lines that are not whole stops, a STOP for every such stop. */
static void check_gap(const int *skipped, int n, int r0, int r1, int op_end)
{
	int lost_lines = 0, stop_lines = 0, lost_recs = 0, stop_recs = 0;
	for (int i = 0; i < n; i++) {
		if (lines[skipped[i]].stop && !lines[skipped[i]].damaged)
			stop_lines++;
		else
			lost_lines++;
	}
	for (int r = r0; r < r1; r++) {
		if (recs[r].end == LINK_RX_LOST)
			lost_recs++;
		else
			stop_recs++;
	}
	CHECK_MSG((lost_recs > 0) == (lost_lines > 0), "gap at record %d: %d LOST for %d lost lines",
	          r0, lost_recs, lost_lines);
	CHECK_MSG((stop_recs > 0) == (stop_lines > 0), "gap at record %d: %d STOP for %d stop lines",
	          r0, stop_recs, stop_lines);
	CHECK(lost_recs + stop_recs <= n);
	/* What an event's line had read before it is the start of a line that was lost. */
	int s = 0;
	for (int r = r0; r < r1; r++) {
		char want[64];
		while (s < n) {
			as_read(lines[skipped[s]].text, want);
			if (strncmp(want, recs[r].text, strlen(recs[r].text)) == 0)
				break;
			s++;
		}
		CHECK_MSG(s < n, "record %d: '%s' is no lost line's start", r, recs[r].text);
	}
	/* Every stop among them is ahead from its '\n' until a STOP after it is read. */
	for (int i = 0; i < n; i++) {
		const r_line_t *l = &lines[skipped[i]];
		if (!l->stop || l->damaged || l->put_nl < 0)
			continue;
		int until = op_end;
		for (int r = r0; r < r1; r++)
			if (recs[r].end == LINK_RX_STOP && recs[r].op > l->put_nl) {
				until = recs[r].op;
				break;
			}
		for (int op = l->put_nl; op < until && op < R_OPS; op++)
			CHECK_MSG(ahead_after[op], "stop line %d not ahead at op %d (read at %d)", skipped[i],
			          op, until);
	}
}

TEST(test_link_rx_random_lines_against_what_was_sent)
{
	srand(4242);
	for (int round = 0; round < 40 && !testlib_current_failures(); round++) {
		link_rx_init(&rx);
		memset(ahead_after, 0, sizeof ahead_after);
		n_recs = 0;
		int n_lines = 50 + rand() % (R_LINES - 50);
		for (int i = 0; i < n_lines; i++)
			make_line(&lines[i], i);
		int op = 0, li = 0, pos = 0, busy = 0, stop_since_take = 0;
		int damage_next = 0;
		char cur[160];
		size_t cur_n = 0;
		int read_rate = 1 + rand() % 12; /* reads per 10 bytes, on average */
		while ((li < n_lines || link_rx_pending(&rx)) && op < R_OPS - 2) {
			int do_put = li < n_lines && (busy > 0 || rand() % 10 >= read_rate / 2);
			if (do_put) {
				r_line_t *l = &lines[li];
				uint8_t b = (uint8_t)l->text[pos];
				if (pos == 0 && damage_next) {
					l->damaged = 1;
					damage_next = 0;
				}
				int r = rand() % 400;
				if (r == 0) { /* framing error: the byte is lost */
					link_rx_lost(&rx);
					l->damaged = 1;
					if (b == '\n')
						damage_next = 1; /* its line runs on into the next */
				} else {
					if (r == 1) { /* overrun: a byte lost before this one */
						link_rx_lost(&rx);
						l->damaged = 1;
					}
					link_rx_put(&rx, b);
					if (b == '\n' && l->stop && !l->damaged) {
						l->put_nl = op;
						stop_since_take = 1;
					}
				}
				if (b == '\n') {
					li++;
					pos = 0;
				} else {
					pos++;
				}
				if (busy > 0)
					busy--;
				else if (rand() % 300 == 0)
					busy = rand() % 200; /* the main loop away: the ring fills */
			} else {
				if (rand() % 50 == 0) {
					CHECK_EQ(link_rx_take_stop(&rx), stop_since_take);
					stop_since_take = 0;
				}
				int16_t p = link_rx_peek(&rx);
				int16_t c = link_rx_get(&rx);
				CHECK_EQ(p, c);
				if (c == '\n' || c == LINK_RX_LOST || c == LINK_RX_STOP) {
					r_rec_t *rec = &recs[n_recs++];
					cur[cur_n] = '\0';
					memcpy(rec->text, cur, cur_n + 1);
					rec->end = c;
					rec->op = op;
					cur_n = 0;
				} else if (c >= 0 && cur_n < sizeof cur - 1) {
					cur[cur_n++] = (char)c;
				}
			}
			ahead_after[op++] = link_rx_stop_ahead(&rx);
			/* Sent and read: a damaged last line may still wait for its end, a pause. */
			if (li == n_lines && !link_rx_pending(&rx) && (rx.flags & LINK_RX_F_SKIP)) {
				link_rx_idle(&rx, 0, 1);
				link_rx_idle(&rx, 1, 1);
			}
		}
		CHECK(!link_rx_pending(&rx));
		CHECK(!link_rx_stop_ahead(&rx));
		CHECK_EQ(cur_n, 0);
		/* Match the records with the lines: unique texts. */
		int k = 0, r0 = 0;
		int skipped[R_LINES];
		for (int r = 0; r <= n_recs; r++) {
			int j = n_lines;
			if (r < n_recs) {
				if (recs[r].end != '\n')
					continue;
				char want[64];
				for (j = k; j < n_lines; j++) {
					as_read(lines[j].text, want);
					size_t len = strlen(want);
					if (len == strlen(recs[r].text) + 1 &&
					    strncmp(want, recs[r].text, len - 1) == 0)
						break;
				}
				CHECK_MSG(j < n_lines, "round %d: record %d '%s' is no line sent (after line %d)",
				          round, r, recs[r].text, k);
				if (j == n_lines)
					break;
				CHECK(!lines[j].damaged);
				/* A whole stop line is ahead until its '\n' is read. */
				if (lines[j].stop && lines[j].put_nl >= 0)
					for (int o = lines[j].put_nl; o < recs[r].op; o++)
						CHECK_MSG(ahead_after[o], "stop line %d not ahead at op %d", j, o);
			}
			int n = 0;
			for (int s = k; s < j; s++)
				skipped[n++] = s;
			check_gap(skipped, n, r0, r, op);
			k = j + 1;
			r0 = r + 1;
		}
		printf("  round %d: %d lines, %d records, %u bytes lost\n", round, n_lines, n_recs,
		       rx.lost);
		if (round >= 3)
			fflush(stdout);
	}
}
