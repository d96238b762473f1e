/*
 * libFuzzer harness for the command link's parser (src/link/cmd.c), with ASan and UBSan.
 * Any byte stream (with the receiver's events where 0xFF 0x00 (CMD_LOST) and 0xFF 0x01
 * (CMD_STOP) appear) goes through cmd_feed():
 * every answer is one NUL-terminated line of at most CMD_REPLY_MAX - 1 characters starting
 * "ok" or "err", and the state and the settings stay within their documented ranges;
 * CMD_STOP always stops.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "motor.h"
#include "nav.h"
#include "settings.h"

static void require(int cond)
{
	if (!cond)
		abort();
}

static void report(cmd_status_t *s)
{
	memset(s, 0, sizeof *s);
}

/* Every pose the parser sets is within the link's range, its heading wrapped. */
static void set_pose(int32_t x_mm, int32_t y_mm, int16_t h_cdeg)
{
	require(h_cdeg > -18000 && h_cdeg <= 18000);
	require(x_mm >= -100000 && x_mm <= 100000);
	require(y_mm >= -100000 && y_mm <= 100000);
}

static const cmd_hooks_t hooks = { report, set_pose };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static nav_t nav;
	static cmd_t c;
	nav_init(&nav);
	settings_init(&settings, &nav);
	cmd_init(&c, &hooks);
	char reply[CMD_REPLY_MAX];
	for (size_t i = 0; i < size; i++) {
		int16_t byte = data[i];
		if (data[i] == 0xFF && i + 1 < size && data[i + 1] <= 0x01) {
			byte = data[i + 1] ? CMD_STOP : CMD_LOST;
			i++;
		}
		memset(reply, 0x55, sizeof reply);
		uint8_t n = cmd_feed(&c, byte, reply, sizeof reply);
		if (n == 0) {
			require(byte >= 0); /* the receiver's events are always answered */
			continue;
		}
		require(n < sizeof reply);
		require(reply[n] == '\0' && strlen(reply) == n);
		require(strncmp(reply, "ok", 2) == 0 || strncmp(reply, "err ", 4) == 0);
		require(memchr(reply, '\n', n) == NULL);
		require(settings.telemetry_hz <= TELEMETRY_MAX_HZ);
		require(nav.goal_x_mm >= -100000 && nav.goal_x_mm <= 100000);
		require(nav.goal_tol_mm <= 2000);
		require(!c.st.run || nav.has_goal);
		if (byte == CMD_STOP)
			require(strcmp(reply, "ok stop") == 0 && !c.st.run);
		if (byte == CMD_LOST)
			require(strcmp(reply, "err overrun") == 0);
		/* Whatever was accepted, the settings obey their rules. */
		require(nav_params_check(&nav.params));
		require(nav_bearings_check(nav.bearing_deg));
		require(motor_cal_check(&motor_cal) == MOTOR_CAL_OK);
		/* The lines after get and help fit a reply buffer. */
		for (int k = 0; k < 100; k++) {
			link_text_t t;
			link_text_init(&t, reply, sizeof reply);
			if (!cmd_more_put(&c, &t))
				break;
			require(!t.overflow);
			cmd_more_sent(&c);
		}
	}
	return 0;
}
