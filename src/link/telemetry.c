/* telemetry.c: see telemetry.h. */
#include "telemetry.h"

#include "fixmath.h"

/* 'x' for a faulty sensor (or one with no reading yet: 0 is below any range it reads),
 * '-' for no echo, 0 when sensor i has a range to show. */
static uint8_t sonar_shown(const telemetry_frame_t *f, uint8_t i)
{
	uint8_t bit = (uint8_t)(1u << i);
	if ((f->sonar->fault_mask & bit) || f->sonar->range_cm[i] < ROBOT_SONAR_MIN_CM)
		return 'x';
	if ((f->no_echo_mask & bit) || f->sonar->range_cm[i] > ROBOT_SONAR_MAX_CM)
		return '-';
	return 0;
}

uint8_t telemetry_put(link_text_t *t, const telemetry_frame_t *f)
{
	const nav_output_t *n = f->nav;
	link_text_key(t, LINK_STR("t"));
	link_text_uint(t, f->t_ms);
	link_text_key(t, LINK_STR("st"));
	link_text_str(t, nav_state_name(n->state));
	link_text_mm(t, LINK_STR("x"), f->pose->x_mm);
	link_text_mm(t, LINK_STR("y"), f->pose->y_mm);
	link_text_cdeg(t, LINK_STR("h"), fx_wrap_cdeg(f->pose->heading_cdeg));
	link_text_mm(t, LINK_STR("wl"), f->wheel_l_mm_s);
	link_text_mm(t, LINK_STR("wr"), f->wheel_r_mm_s);
	link_text_key(t, LINK_STR("s"));
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (i)
			link_text_char(t, ',');
		uint8_t show = sonar_shown(f, i);
		if (show)
			link_text_char(t, (char)show);
		else
			link_text_uint(t, f->sonar->range_cm[i]);
	}
	link_text_key(t, LINK_STR("f"));
	link_text_hex(t, n->blind_mask, 2);
	if (n->has_p) {
		link_text_mm(t, LINK_STR("d"), n->d_mm);
		link_text_cdeg(t, LINK_STR("a"), n->alpha_cdeg);
		link_text_cdeg(t, LINK_STR("th"), n->theta_cdeg);
	} else {
		link_text_str(t, LINK_STR(" d=- a=- th=-"));
	}
	link_text_key(t, LINK_STR("sd"));
	link_text_char(t, n->side == FUZZY_SIDE_L ? 'L' : 'R');
	link_text_cdeg(t, LINK_STR("hc"), n->heading_cmd_cdeg);
	if (f->has_goal)
		link_text_mm(t, LINK_STR("gd"), (int32_t)(n->goal_dist_mm & 0x7FFFFFFFu));
	else
		link_text_str(t, LINK_STR(" gd=-"));
	link_text_key(t, LINK_STR("why"));
	link_text_hex(t, n->why, 4);
	return link_text_line(t);
}

/* Ranger k's range to show (0: show the character *c instead). */
static uint8_t ir_shown(const ir_bank_t *b, uint8_t k, char *c)
{
	uint8_t cm = b->s[k].cm;
	*c = cm == IR_CM_UNUSABLE ? 'x' : cm == IR_CM_FAR ? '-' : cm == IR_NEAR_CM ? 'n' : 0;
	return *c ? 0 : cm;
}

uint8_t telemetry_put_ranges(link_text_t *t, const telemetry_frame_t *f)
{
	if (!f->ir)
		return 0;
	link_text_str(t, LINK_STR("ir="));
	for (uint8_t k = 0; k < IR_COUNT; k++) {
		char c;
		uint8_t cm = ir_shown(f->ir, k, &c);
		if (k)
			link_text_char(t, ',');
		if (c)
			link_text_char(t, c);
		else
			link_text_uint(t, cm);
	}
	const nav_sonar_t *r = f->fused;
	link_text_key(t, LINK_STR("r"));
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (i)
			link_text_char(t, ',');
		if ((r->fault_mask & bit) && !(r->partial_mask & bit))
			link_text_char(t, 'x');
		else if (r->range_cm[i] > ROBOT_SONAR_MAX_CM ||
		         ((f->no_echo_mask & bit) && r->range_cm[i] == f->sonar->range_cm[i]))
			link_text_char(t, '-'); /* the sonar's "no echo", not replaced */
		else
			link_text_uint(t, r->range_cm[i]);
	}
	return link_text_line(t);
}

uint8_t telemetry_format(char *buf, uint8_t size, const telemetry_frame_t *f)
{
	link_text_t t;
	link_text_init(&t, buf, size);
	return telemetry_put(&t, f);
}

uint8_t telemetry_put_event(link_text_t *t, uint32_t t_ms, uint8_t state, uint16_t why)
{
	link_text_key(t, LINK_STR("ev"));
	link_text_str(t, nav_state_name(state));
	link_text_key(t, LINK_STR("t"));
	link_text_uint(t, t_ms);
	link_text_key(t, LINK_STR("why"));
	link_text_hex(t, why, 4);
	return link_text_line(t);
}

uint8_t telemetry_format_event(char *buf, uint8_t size, uint32_t t_ms, uint8_t state, uint16_t why)
{
	link_text_t t;
	link_text_init(&t, buf, size);
	return telemetry_put_event(&t, t_ms, state, why);
}

/* ">name:" at the start of a plot line. */
static void plot_key(link_text_t *t, const FLASH char *name)
{
	link_text_char(t, '>');
	link_text_str(t, name);
	link_text_char(t, ':');
}

static void plot_end(link_text_t *t)
{
	link_text_char(t, '\r');
	link_text_char(t, '\n');
}

/* ">name:v" with v in tenths (mm as cm, or cdeg already rounded to tenths of a degree). */
static void plot_tenths(link_text_t *t, const FLASH char *name, int32_t tenths)
{
	plot_key(t, name);
	link_text_fixed(t, tenths, 1);
	plot_end(t);
}

/* cdeg to tenths of a degree, rounded half away from zero (as the key=value line shows). */
static int32_t cdeg_tenths(int32_t cdeg)
{
	return cdeg >= 0 ? (cdeg + 5) / 10 : -((5 - cdeg) / 10);
}

uint8_t telemetry_put_plot(link_text_t *t, const telemetry_frame_t *f, uint8_t part)
{
	const nav_output_t *n = f->nav;
	if (part == 0) {
		plot_key(t, LINK_STR("t"));
		link_text_uint(t, f->t_ms);
		link_text_str(t, LINK_STR("|np")); /* the time: a value, not a curve */
		plot_end(t);
		plot_tenths(t, LINK_STR("x"), f->pose->x_mm);
		plot_tenths(t, LINK_STR("y"), f->pose->y_mm);
		plot_tenths(t, LINK_STR("h"), cdeg_tenths(fx_wrap_cdeg(f->pose->heading_cdeg)));
		plot_tenths(t, LINK_STR("wl"), f->wheel_l_mm_s);
		plot_tenths(t, LINK_STR("wr"), f->wheel_r_mm_s);
		if (f->has_goal)
			plot_tenths(t, LINK_STR("gd"), (int32_t)(n->goal_dist_mm & 0x7FFFFFFFu));
		plot_key(t, LINK_STR("st"));
		link_text_str(t, nav_state_name(n->state));
		link_text_str(t, LINK_STR("|t")); /* a text value */
	} else {
		static const FLASH char s_names[ROBOT_SONAR_COUNT][3] = { "s0", "s1", "s2", "s3", "s4" };
		for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
			if (sonar_shown(f, i))
				continue; /* no echo or faulty: no point rather than a made-up one */
			plot_key(t, s_names[i]);
			link_text_uint(t, f->sonar->range_cm[i]);
			plot_end(t);
		}
		static const FLASH char ir_names[3][4] = { "ir0", "ir1", "ir2" };
		for (uint8_t k = 0; f->ir && k < IR_COUNT; k++) {
			char c;
			uint8_t cm = ir_shown(f->ir, k, &c);
			if (c)
				continue; /* near, nothing, faulty: no point */
			plot_key(t, ir_names[k]);
			link_text_uint(t, cm);
			plot_end(t);
		}
		if (n->has_p) {
			plot_tenths(t, LINK_STR("d"), n->d_mm);
			plot_tenths(t, LINK_STR("a"), cdeg_tenths(n->alpha_cdeg));
			plot_tenths(t, LINK_STR("th"), cdeg_tenths(n->theta_cdeg));
		}
		plot_key(t, LINK_STR("hc"));
		link_text_fixed(t, cdeg_tenths(n->heading_cmd_cdeg), 1);
	}
	return link_text_line(t);
}
