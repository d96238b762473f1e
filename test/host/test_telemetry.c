/*
 * Host tests of the link's text formatting (src/link/link_text.c) and telemetry lines
 * (src/link/telemetry.c): exact strings, the widest line, refusing what does not fit.
 */
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "cmd.h"
#include "link_text.h"
#include "telemetry.h"
#include "testlib.h"

static const char *fixed(int32_t v, uint8_t dec)
{
	static char buf[32];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	link_text_fixed(&t, v, dec);
	return buf;
}

TEST(test_telemetry_text_formatters)
{
	static const struct {
		int32_t v;
		uint8_t dec;
		const char *want;
	} cases[] = {
		{ 0, 0, "0" },
		{ 7, 0, "7" },
		{ -7, 0, "-7" },
		{ 1234567890, 0, "1234567890" },
		{ INT32_MAX, 0, "2147483647" },
		{ INT32_MIN, 0, "-2147483648" },
		{ 0, 1, "0.0" },
		{ 5, 1, "0.5" },
		{ -5, 1, "-0.5" },
		{ 10, 1, "1.0" },
		{ -12345, 1, "-1234.5" },
		{ 12345, 2, "123.45" },
		{ 1, 2, "0.01" },
		{ -1, 3, "-0.001" },
		{ 100000, 4, "10.0000" },
		{ INT32_MIN, 1, "-214748364.8" },
		{ 42, 9, "0.0042" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
		CHECK_MSG(strcmp(fixed(cases[i].v, cases[i].dec), cases[i].want) == 0,
		          "fixed(%d, %u) = '%s', want '%s'", cases[i].v, cases[i].dec,
		          fixed(cases[i].v, cases[i].dec), cases[i].want);

	char buf[16];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	link_text_uint(&t, 4294967295u);
	CHECK(strcmp(buf, "4294967295") == 0);
	link_text_init(&t, buf, sizeof buf);
	link_text_hex(&t, 0x2a, 2);
	link_text_char(&t, ' ');
	link_text_hex(&t, 0xBEEF, 4);
	link_text_char(&t, ' ');
	link_text_hex(&t, 0x123, 1);
	CHECK(strcmp(buf, "2a beef 3") == 0);
	link_text_init(&t, buf, sizeof buf);
	link_text_key(&t, "a");
	link_text_int(&t, 1);
	link_text_key(&t, "bb");
	link_text_int(&t, -2);
	CHECK(strcmp(buf, "a=1 bb=-2") == 0);

	/* Cut, never overrun; the flag says so. */
	char small[6];
	memset(small, 'Z', sizeof small);
	link_text_init(&t, small, 5);
	link_text_str(&t, "abcdef");
	CHECK(strcmp(small, "abcd") == 0);
	CHECK(t.overflow);
	CHECK(small[5] == 'Z');
	link_text_init(&t, small, 1);
	link_text_char(&t, 'x');
	CHECK(small[0] == '\0' && t.overflow);
}

/* What the formatters must print, from the C library: the sign, |v| / 10^dec, and dec
 * digits of |v| % 10^dec (after adding `add` and dropping `skip` digits, as cdeg does). */
static void reference(char *out, size_t size, int32_t v, uint32_t add, uint8_t dec, uint8_t skip)
{
	uint64_t m = (uint64_t)(v < 0 ? -(int64_t)v : v) + add;
	for (uint8_t k = 0; k < skip; k++)
		m /= 10;
	uint64_t scale = 1;
	for (uint8_t k = 0; k < dec; k++)
		scale *= 10;
	if (dec)
		snprintf(out, size, "%s%llu.%0*llu", v < 0 ? "-" : "", (unsigned long long)(m / scale), dec,
		         (unsigned long long)(m % scale));
	else
		snprintf(out, size, "%s%llu", v < 0 ? "-" : "", (unsigned long long)m);
}

/* Every digit count, both sides of each power of ten (where a digit loop goes wrong), the
 * 16-bit boundaries and a spread of other values, in every format the lines use. */
TEST(test_telemetry_numbers_match_the_c_library)
{
	int32_t values[160];
	unsigned n = 0;
	int64_t p = 1;
	for (int k = 0; k <= 9; k++, p *= 10)
		for (int d = -1; d <= 1; d++)
			if (p + d <= INT32_MAX && n + 2 <= 160) {
				values[n++] = (int32_t)(p + d);
				values[n++] = (int32_t)(-(p + d));
			}
	const int32_t extra[] = {
		0, 65535, 65536, -65535, -65536, 32767, -32768, INT32_MAX, INT32_MIN + 1,
	};
	for (unsigned k = 0; k < sizeof extra / sizeof extra[0]; k++)
		values[n++] = extra[k];
	uint32_t x = 12345u;
	while (n < 160) {
		x = x * 1103515245u + 12345u;
		values[n++] = (int32_t)(x >> (x & 15u));
	}
	char got[32], want[32];
	for (unsigned k = 0; k < n; k++) {
		for (uint8_t dec = 0; dec <= 4; dec++) {
			reference(want, sizeof want, values[k], 0, dec, 0);
			CHECK_MSG(strcmp(fixed(values[k], dec), want) == 0, "fixed(%d, %u) = '%s', want '%s'",
			          values[k], dec, fixed(values[k], dec), want);
		}
		link_text_t t;
		link_text_init(&t, got, sizeof got);
		link_text_cdeg(&t, "h", values[k] / 8);
		int32_t c = values[k] / 8 > -5 && values[k] / 8 < 0 ? 0 : values[k] / 8; /* no "-0.0" */
		reference(want + 2, sizeof want - 2, c, 5, 1, 1);
		want[0] = 'h';
		want[1] = '=';
		CHECK_MSG(strcmp(got, want) == 0, "cdeg(%d) = '%s', want '%s'", values[k] / 8, got, want);
		if (values[k] >= 0) {
			link_text_init(&t, got, sizeof got);
			link_text_uint(&t, (uint32_t)values[k] * 2u);
			snprintf(want, sizeof want, "%u", (unsigned)((uint32_t)values[k] * 2u));
			CHECK_MSG(strcmp(got, want) == 0, "uint(%u) = '%s'", (unsigned)values[k] * 2u, got);
		}
	}
}

typedef struct {
	nav_pose_t pose;
	nav_sonar_t sonar;
	nav_output_t nav;
	telemetry_frame_t frame;
} tfx_t;

static void tfx_init(tfx_t *f)
{
	memset(f, 0, sizeof *f);
	f->frame.pose = &f->pose;
	f->frame.sonar = &f->sonar;
	f->frame.nav = &f->nav;
}

TEST(test_telemetry_line_exact)
{
	tfx_t f;
	tfx_init(&f);
	f.frame.t_ms = 15020;
	f.frame.has_goal = 1;
	f.frame.wheel_l_mm_s = 154;
	f.frame.wheel_r_mm_s = 210;
	f.pose.x_mm = 425;
	f.pose.y_mm = -31;
	f.pose.heading_cdeg = 1244;
	uint16_t ranges[5] = { NAV_RANGE_NONE, 120, 64, 401, NAV_RANGE_NONE };
	memcpy(f.sonar.range_cm, ranges, sizeof ranges);
	f.nav.state = NAV_AVOIDING;
	f.nav.v_mm_s = 182;
	f.nav.omega_cdeg_s = 3500;
	f.nav.has_p = 1;
	f.nav.d_mm = 740;
	f.nav.alpha_cdeg = 0;
	f.nav.theta_cdeg = 3176;
	f.nav.side = FUZZY_SIDE_L;
	f.nav.heading_cmd_cdeg = 3176;
	f.nav.goal_dist_mm = 1575;
	f.nav.why = NAV_WHY_SIDE_CHOSEN | NAV_WHY_SLOW_OBST;
	char buf[TELEMETRY_LINE_MAX];
	uint8_t n = telemetry_format(buf, sizeof buf, &f.frame);
	const char *want =
			"t=15020 st=avoid x=42.5 y=-3.1 h=12.4 wl=15.4 wr=21.0 "
			"s=-,120,64,-,- f=00 d=74.0 a=0.0 th=31.8 sd=L hc=31.8 gd=157.5 why=2004\r\n";
	CHECK_MSG(strcmp(buf, want) == 0, "got  '%s'\nwant '%s'", buf, want);
	CHECK_EQ(n, strlen(want));

	/* No collision point, no goal, faults, negative values, a heading to wrap. */
	f.nav.has_p = 0;
	f.frame.has_goal = 0;
	f.nav.state = NAV_FAULT;
	f.nav.blind_mask = 0x1C;
	f.nav.side = FUZZY_SIDE_R;
	f.nav.v_mm_s = 0;
	f.nav.omega_cdeg_s = -5;
	f.nav.heading_cmd_cdeg = -17995;
	f.nav.why = NAV_WHY_FRONT_BLIND | NAV_WHY_STALE;
	f.pose.heading_cdeg = -18000; /* shown wrapped */
	f.frame.wheel_l_mm_s = -1;
	f.frame.t_ms = 4294967295u;
	n = telemetry_format(buf, sizeof buf, &f.frame);
	want = "t=4294967295 st=fault x=42.5 y=-3.1 h=180.0 wl=-0.1 wr=21.0 "
		   "s=-,120,64,-,- f=1c d=- a=- th=- sd=R hc=-180.0 gd=- why=1400\r\n";
	CHECK_MSG(strcmp(buf, want) == 0, "got  '%s'\nwant '%s'", buf, want);
	CHECK_EQ(n, strlen(want));
}

TEST(test_telemetry_sonar_no_echo_and_faulty)
{
	/* A faulty sensor shows x (whatever it last read), a reading at the sensor's range -
	 * (nothing within it), never 300 or 0. */
	tfx_t f;
	tfx_init(&f);
	uint16_t ranges[5] = { 0, 300, 64, 300, 250 };
	memcpy(f.sonar.range_cm, ranges, sizeof ranges);
	f.sonar.fault_mask = 0x01 | 0x08;
	f.frame.no_echo_mask = 0x02 | 0x08;
	char buf[TELEMETRY_LINE_MAX];
	CHECK(telemetry_format(buf, sizeof buf, &f.frame) > 0);
	CHECK_MSG(strstr(buf, " s=x,-,64,x,250 "), "%s", buf);
	/* Before its first reading a sensor's range is 0, below any it can read: x too. */
	f.sonar.fault_mask = 0;
	CHECK(telemetry_format(buf, sizeof buf, &f.frame) > 0);
	CHECK_MSG(strstr(buf, " s=x,-,64,-,250 "), "%s", buf);
	f.sonar.fault_mask = 0x01 | 0x08;
	/* The plot leaves them out. */
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	CHECK(telemetry_put_plot(&t, &f.frame, 1) > 0);
	CHECK_MSG(strcmp(buf, ">s2:64\r\n>s4:250\r\n>hc:0.0\r\n") == 0, "'%s'", buf);
}

TEST(test_telemetry_plot_lines_exact)
{
	tfx_t f;
	tfx_init(&f);
	f.frame.t_ms = 15020;
	f.frame.has_goal = 1;
	f.frame.wheel_l_mm_s = 154;
	f.frame.wheel_r_mm_s = -210;
	f.pose.x_mm = 425;
	f.pose.y_mm = -31;
	f.pose.heading_cdeg = 1244;
	uint16_t ranges[5] = { 300, 120, 64, 2, 77 };
	memcpy(f.sonar.range_cm, ranges, sizeof ranges);
	f.frame.no_echo_mask = 0x01;
	f.nav.state = NAV_AVOIDING;
	f.nav.has_p = 1;
	f.nav.d_mm = 740;
	f.nav.alpha_cdeg = -5;
	f.nav.theta_cdeg = 3176;
	f.nav.heading_cmd_cdeg = -3176;
	f.nav.goal_dist_mm = 1575;
	char buf[TELEMETRY_LINE_MAX];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	uint8_t n = telemetry_put_plot(&t, &f.frame, 0);
	const char *want = ">t:15020|np\r\n>x:42.5\r\n>y:-3.1\r\n>h:12.4\r\n>wl:15.4\r\n>wr:-21.0\r\n"
					   ">gd:157.5\r\n>st:avoid|t\r\n";
	CHECK_MSG(strcmp(buf, want) == 0, "got  '%s'\nwant '%s'", buf, want);
	CHECK_EQ(n, strlen(want));
	link_text_init(&t, buf, sizeof buf);
	n = telemetry_put_plot(&t, &f.frame, 1);
	want = ">s1:120\r\n>s2:64\r\n>s3:2\r\n>s4:77\r\n>d:74.0\r\n>a:-0.1\r\n>th:31.8\r\n>hc:-31.8\r\n";
	CHECK_MSG(strcmp(buf, want) == 0, "got  '%s'\nwant '%s'", buf, want);
	CHECK_EQ(n, strlen(want));
	/* No goal, no P: those lines go. */
	f.frame.has_goal = 0;
	f.nav.has_p = 0;
	link_text_init(&t, buf, sizeof buf);
	telemetry_put_plot(&t, &f.frame, 0);
	CHECK_MSG(strstr(buf, ">gd:") == NULL, "%s", buf);
	link_text_init(&t, buf, sizeof buf);
	telemetry_put_plot(&t, &f.frame, 1);
	CHECK_MSG(strstr(buf, ">d:") == NULL && strstr(buf, ">th:") == NULL, "%s", buf);
	/* Every line is ">name:value", a value a plotter reads (number, or text with |t). */
	for (char *p = strtok(buf, "\n"); p; p = strtok(NULL, "\n"))
		CHECK_MSG(p[0] == '>' && strchr(p, ':') && p[strlen(p) - 1] == '\r', "'%s'", p);
}

TEST(test_telemetry_plot_parts_fit_beside_a_reply)
{
	tfx_t f;
	tfx_init(&f);
	f.frame.t_ms = 4294967295u;
	f.frame.has_goal = 1;
	f.frame.wheel_l_mm_s = f.frame.wheel_r_mm_s = -32768;
	f.pose.x_mm = f.pose.y_mm = -100000000; /* the odometry's limit */
	f.pose.heading_cdeg = -17999;
	for (int i = 0; i < 5; i++)
		f.sonar.range_cm[i] = 400;
	f.nav.state = NAV_REACHED;
	f.nav.has_p = 1;
	f.nav.d_mm = 65535;
	f.nav.alpha_cdeg = f.nav.theta_cdeg = f.nav.heading_cmd_cdeg = -17999;
	f.nav.goal_dist_mm = 0xFFFFFFFFu;
	char buf[TELEMETRY_LINE_MAX];
	int widest = 0;
	for (uint8_t part = 0; part < 2; part++) {
		link_text_t t;
		link_text_init(&t, buf, sizeof buf);
		int n = telemetry_put_plot(&t, &f.frame, part);
		printf("  plot part %u at its widest: %d characters\n", part, n);
		CHECK(n > 0 && n <= TELEMETRY_PLOT_WORST_LEN);
		if (n > widest)
			widest = n;
	}
	CHECK_EQ(widest, TELEMETRY_PLOT_WORST_LEN);
	CHECK(TELEMETRY_PLOT_WORST_LEN + CMD_REPLY_MAX + 1 <= UART_TX_SIZE - 1);
}

TEST(test_telemetry_widest_line_fits)
{
	tfx_t f;
	tfx_init(&f);
	f.frame.t_ms = 4294967295u;
	f.frame.has_goal = 1;
	f.frame.wheel_l_mm_s = -32768;
	f.frame.wheel_r_mm_s = -32768;
	f.pose.x_mm = -999999; /* 1 km */
	f.pose.y_mm = -999999;
	f.pose.heading_cdeg = -17999;
	for (int i = 0; i < 5; i++)
		f.sonar.range_cm[i] = 400;
	f.nav.state = NAV_REACHED;
	f.nav.v_mm_s = -32768;
	f.nav.omega_cdeg_s = -32768;
	f.nav.has_p = 1;
	f.nav.d_mm = 65535;
	f.nav.alpha_cdeg = -17999;
	f.nav.theta_cdeg = -17999;
	f.nav.heading_cmd_cdeg = -17999;
	f.nav.goal_dist_mm = 2999999;
	f.nav.blind_mask = 0x1F;
	f.nav.why = 0xFFFF;
	char buf[TELEMETRY_LINE_MAX];
	uint8_t n = telemetry_format(buf, sizeof buf, &f.frame);
	printf("  widest line: %u characters: %s", n, buf);
	CHECK_EQ(n, TELEMETRY_WORST_LEN);
	CHECK_EQ(strlen(buf), n);
	CHECK(n < TELEMETRY_LINE_MAX);
	/* Refused, not cut, when it does not fit. */
	CHECK_EQ(telemetry_format(buf, (uint8_t)n, &f.frame), 0);
	CHECK(telemetry_format(buf, (uint8_t)(n + 1), &f.frame) == n);

	/* Realistic extremes: uptime under 11 days, within 100 m, wheels within 1 m/s, P within
	 * 4.2 m, α and θ within ±90°: room for the widest reply beside it in the TX ring. */
	f.frame.t_ms = 999999999u;
	f.frame.wheel_l_mm_s = f.frame.wheel_r_mm_s = -1000;
	f.pose.x_mm = f.pose.y_mm = -100000;
	f.nav.d_mm = 4200;
	f.nav.alpha_cdeg = f.nav.theta_cdeg = -9000;
	f.nav.goal_dist_mm = 282843;
	n = telemetry_format(buf, sizeof buf, &f.frame);
	printf("  widest realistic line: %u characters\n", n);
	CHECK(n <= 162);
	CHECK(n + CMD_REPLY_MAX + 1 <= UART_TX_SIZE - 1);
}

TEST(test_telemetry_event_line)
{
	char buf[64];
	uint8_t n = telemetry_format_event(buf, sizeof buf, 123456, NAV_REACHED, NAV_WHY_REACHED);
	CHECK(strcmp(buf, "ev=reached t=123456 why=0002\r\n") == 0);
	CHECK_EQ(n, strlen(buf));
	CHECK_EQ(telemetry_format_event(buf, 10, 1, NAV_FAULT, 0), 0);
}

/* The frame's second line on a robot with infrared rangers: their ranges (n nearer than
 * 10 cm, - nothing within 80 cm, x faulty) and the fused ranges the navigation uses. */
TEST(test_telemetry_infrared_ranges_line)
{
	tfx_t f;
	tfx_init(&f);
	nav_sonar_t fused;
	memset(&fused, 0, sizeof fused);
	static ir_bank_t ir;
	memset(&ir, 0, sizeof ir);
	uint16_t own[5] = { 300, 120, 64, 300, 250 };
	memcpy(f.sonar.range_cm, own, sizeof own);
	f.sonar.fault_mask = 0x10;
	f.frame.no_echo_mask = 0x09;
	/* Fused: 1 took an infrared return, 3 is the sonar's no echo, 4 faulty with a return
	 * (partial), 0 the sonar's no echo. */
	uint16_t fu[5] = { 300, 40, 64, 300, 33 };
	memcpy(fused.range_cm, fu, sizeof fu);
	fused.fault_mask = 0x10;
	fused.partial_mask = 0x10;
	f.frame.fused = &fused;
	char buf[TELEMETRY_LINE_MAX];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	CHECK_EQ(telemetry_put_ranges(&t, &f.frame), 0); /* no rangers fitted: no line */
	f.frame.ir = &ir;
	static const uint8_t cm[3] = { 40, IR_CM_FAR, IR_NEAR_CM };
	for (int k = 0; k < IR_COUNT; k++)
		ir.s[k].cm = cm[k];
	link_text_init(&t, buf, sizeof buf);
	uint8_t n = telemetry_put_ranges(&t, &f.frame);
	const char *want = IR_COUNT == 3   ? "ir=40,-,n r=-,40,64,-,33\r\n"
	                   : IR_COUNT == 2 ? "ir=40,- r=-,40,64,-,33\r\n"
	                                   : "ir=40 r=-,40,64,-,33\r\n";
	CHECK_MSG(strcmp(buf, want) == 0, "got  '%s'\nwant '%s'", buf, want);
	CHECK_EQ(n, strlen(want));
	/* A faulty ranger, and a faulty cone without a return. */
	ir.s[0].cm = IR_CM_UNUSABLE;
	fused.partial_mask = 0;
	link_text_init(&t, buf, sizeof buf);
	telemetry_put_ranges(&t, &f.frame);
	CHECK_MSG(strncmp(buf, "ir=x", 4) == 0 && strstr(buf, " r=-,40,64,-,x\r\n"), "'%s'", buf);
	/* The widest line. */
	for (int k = 0; k < IR_COUNT; k++)
		ir.s[k].cm = IR_MAX_CM;
	for (int i = 0; i < 5; i++)
		fused.range_cm[i] = 400;
	fused.fault_mask = 0;
	f.frame.no_echo_mask = 0;
	link_text_init(&t, buf, sizeof buf);
	n = telemetry_put_ranges(&t, &f.frame);
	printf("  ranges line at its widest: %u characters\n", n);
	CHECK_EQ(n, TELEMETRY_RANGES_WORST_LEN);
	CHECK(TELEMETRY_RANGES_WORST_LEN + CMD_REPLY_MAX + 1 <= UART_TX_SIZE - 1);
	/* Plot mode: the rangers with a range, whole cm, beside the sonar's. */
	ir.s[0].cm = 40;
	if (IR_COUNT > 1)
		ir.s[1].cm = IR_CM_FAR;
	link_text_init(&t, buf, sizeof buf);
	CHECK(telemetry_put_plot(&t, &f.frame, 1) > 0);
	CHECK_MSG(strstr(buf, ">ir0:40\r\n") && strstr(buf, ">ir1:") == NULL, "'%s'", buf);
}

TEST(test_telemetry_plot_with_infrared_fits_beside_a_reply)
{
	tfx_t f;
	tfx_init(&f);
	static ir_bank_t ir;
	memset(&ir, 0, sizeof ir);
	for (int k = 0; k < IR_COUNT; k++)
		ir.s[k].cm = IR_MAX_CM;
	f.frame.ir = &ir;
	for (int i = 0; i < 5; i++)
		f.sonar.range_cm[i] = 400;
	f.nav.has_p = 1;
	f.nav.d_mm = 65535;
	f.nav.alpha_cdeg = f.nav.theta_cdeg = f.nav.heading_cmd_cdeg = -17999;
	char buf[TELEMETRY_LINE_MAX];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	int n = telemetry_put_plot(&t, &f.frame, 1);
	printf("  plot part 1 with the rangers at its widest: %d characters\n", n);
	CHECK(n > 0 && n <= TELEMETRY_PLOT_WORST_LEN);
}
