/* telemetry.c: see telemetry.h. */
#include "telemetry.h"

#include "fixmath.h"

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
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		uint16_t r = f->sonar->range_cm[i];
		if (i)
			link_text_char(t, ',');
		if (r > ROBOT_SONAR_MAX_CM)
			link_text_char(t, '-');
		else
			link_text_uint(t, r);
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

uint8_t telemetry_format_event(char *buf, uint8_t size, uint32_t t_ms, uint8_t state,
                               uint16_t why)
{
	link_text_t t;
	link_text_init(&t, buf, size);
	return telemetry_put_event(&t, t_ms, state, why);
}
