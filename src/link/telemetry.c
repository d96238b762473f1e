/* telemetry.c: see telemetry.h. */
#include "telemetry.h"

#include "fixmath.h"
#include "link_text.h"

/* mm -> cm with one decimal is the mm value printed with one decimal. */
static void put_mm(link_text_t *t, const FLASH char *key, int32_t mm)
{
	link_text_key(t, key);
	link_text_fixed(t, mm, 1);
}

/* cdeg (or cdeg/s) -> degrees with one decimal, rounded half away from zero. */
static void put_cdeg(link_text_t *t, const FLASH char *key, int32_t cdeg)
{
	link_text_key(t, key);
	link_text_fixed(t, (cdeg >= 0) ? (cdeg + 5) / 10 : -((-cdeg + 5) / 10), 1);
}

static uint8_t finish(link_text_t *t)
{
	link_text_char(t, '\r');
	link_text_char(t, '\n');
	return t->overflow ? 0 : t->len;
}

uint8_t telemetry_format(char *buf, uint8_t size, const telemetry_frame_t *f)
{
	const nav_output_t *n = f->nav;
	link_text_t t;
	link_text_init(&t, buf, size);
	link_text_key(&t, LINK_STR("t"));
	link_text_uint(&t, f->t_ms);
	link_text_key(&t, LINK_STR("st"));
	link_text_str(&t, nav_state_name(n->state));
	put_mm(&t, LINK_STR("x"), f->pose->x_mm);
	put_mm(&t, LINK_STR("y"), f->pose->y_mm);
	put_cdeg(&t, LINK_STR("h"), fx_wrap_cdeg(f->pose->heading_cdeg));
	put_mm(&t, LINK_STR("wl"), f->wheel_l_mm_s);
	put_mm(&t, LINK_STR("wr"), f->wheel_r_mm_s);
	link_text_key(&t, LINK_STR("s"));
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		uint16_t r = f->sonar->range_cm[i];
		if (i)
			link_text_char(&t, ',');
		if (r > ROBOT_SONAR_MAX_CM)
			link_text_char(&t, '-');
		else
			link_text_int(&t, r);
	}
	link_text_key(&t, LINK_STR("f"));
	link_text_hex(&t, n->blind_mask, 2);
	if (n->has_p) {
		put_mm(&t, LINK_STR("d"), n->d_mm);
		put_cdeg(&t, LINK_STR("a"), n->alpha_cdeg);
		put_cdeg(&t, LINK_STR("th"), n->theta_cdeg);
	} else {
		link_text_str(&t, LINK_STR(" d=- a=- th=-"));
	}
	link_text_key(&t, LINK_STR("sd"));
	link_text_char(&t, n->side == FUZZY_SIDE_L ? 'L' : 'R');
	put_cdeg(&t, LINK_STR("hc"), n->heading_cmd_cdeg);
	if (f->has_goal)
		put_mm(&t, LINK_STR("gd"), (int32_t)(n->goal_dist_mm & 0x7FFFFFFFu));
	else
		link_text_str(&t, LINK_STR(" gd=-"));
	link_text_key(&t, LINK_STR("why"));
	link_text_hex(&t, n->why, 4);
	return finish(&t);
}

uint8_t telemetry_format_event(char *buf, uint8_t size, uint32_t t_ms, uint8_t state,
                               uint16_t why)
{
	link_text_t t;
	link_text_init(&t, buf, size);
	link_text_key(&t, LINK_STR("ev"));
	link_text_str(&t, nav_state_name(state));
	link_text_key(&t, LINK_STR("t"));
	link_text_uint(&t, t_ms);
	link_text_key(&t, LINK_STR("why"));
	link_text_hex(&t, why, 4);
	return finish(&t);
}
