/*
 * logview: a real robot's log seen like a simulated run.
 *
 *   build/host/logview LOG [--svg FILE] [--html FILE]
 *
 * LOG is what the robot sent on its link while `telemetry HZ` was on, as recorded from the
 * serial port (`cat /dev/ttyUSB0 > run.log`, a terminal's log file) or by robotsim's
 * --uart-log: one key=value telemetry line per period, with or without a time stamp in
 * front (anything before the line's own "t=" is ignored; the robot's t= is the clock),
 * "\r\n" or "\n" line ends. Answers (ok/err), events (ev=), the boot banner and
 * robotsim's "#" notes are other lines, used where they help (the goal from "ok goal" or
 * "ok status", the end from ev=). Anything else, or a telemetry line without a valid t, x,
 * y, h and five sonar fields, is a bad line: counted and skipped, never fatal.
 *
 * --svg draws the odometry path, the outline once a second, the sonar hits (each reading
 * on its sensor's axis from the pose of that line) and the goal; --html is the replay page
 * of robotsim --html on the same data, with the plots of d, α, θ and the wheel speeds.
 * A reset of the robot (t= going back) continues the time line where it was.
 *
 * Plot-mode logs (`telemetry HZ plot`: ">name:value" lines) are read too: a frame is the
 * lines from one ">t:" to the next.
 *
 * Prints "logview: LOG: N telemetry frames (T s), M other lines, K bad lines skipped".
 * Exit 0; 1 when LOG holds no telemetry line; 3 for a bad command line or an unreadable
 * LOG or output file.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "desk/replay.h"
#include "ir.h"
#include "nav.h"
#include "robot.h"
#include "sonar_config.h"
#include "world/svg.h"
#include "world/world.h"

#define LINE_MAX_CHARS 1024 /* longer lines are bad lines (telemetry is under 170) */
#define PI             3.14159265358979323846

typedef struct {
	desk_frame_t *frames;
	int n, cap;
	geom_vec_t *hits;
	int n_hits, cap_hits;
	long other, bad;
	int has_goal;
	double goal_x, goal_y, goal_tol;
	int reached;
	double t_offset_s, last_t_s; /* the time line across resets */
	/* Plot mode (">name:value" lines): the frame being gathered since its ">t:". */
	desk_frame_t plot;
	double plot_t_ms;
	unsigned plot_have; /* PLOT_* bits of what it has */
} log_t;

enum { PLOT_OPEN = 1, PLOT_X = 2, PLOT_Y = 4, PLOT_H = 8, PLOT_D = 16, PLOT_A = 32, PLOT_TH = 64 };

static int grow(void **p, int *cap, int n, size_t size)
{
	if (n < *cap)
		return 0;
	int c = *cap ? 2 * *cap : 1024;
	void *q = realloc(*p, (size_t)c * size);
	if (!q)
		return -1;
	*p = q;
	*cap = c;
	return 0;
}

/* The value of key in a key=value line ("" when the key is absent). */
static const char *value(const char *line, const char *key, char *buf, size_t size)
{
	size_t k = strlen(key);
	for (const char *p = line; (p = strstr(p, key)); p++) {
		if ((p == line || p[-1] == ' ') && p[k] == '=') {
			size_t n = strcspn(p + k + 1, " ");
			if (n >= size)
				n = size - 1;
			memcpy(buf, p + k + 1, n);
			buf[n] = '\0';
			return buf;
		}
	}
	buf[0] = '\0';
	return buf;
}

/* A finite number making up the whole of s; 0 on success. */
static int number(const char *s, double *out)
{
	char *end;
	if (!*s)
		return -1;
	errno = 0;
	double v = strtod(s, &end);
	if (*end || errno || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

/* A number, or NAN for "-" (absent); -1 for anything else. */
static int number_or_dash(const char *s, double *out)
{
	if (strcmp(s, "-") == 0) {
		*out = NAN;
		return 0;
	}
	return number(s, out);
}

static int add_frame(log_t *g, desk_frame_t *fp, double t_ms);

/* The state named s, or NAV_STATE_COUNT (the page then shows the number). */
static uint8_t state_by_name(const char *s)
{
	for (uint8_t k = 0; k < NAV_STATE_COUNT; k++)
		if (strcmp(s, nav_state_name(k)) == 0)
			return k;
	return NAV_STATE_COUNT;
}

/* One telemetry line (from its t=); 0 when it was taken. */
static int take_telemetry(log_t *g, const char *line)
{
	char b[64];
	double t_ms, x, y, h, v;
	if (number(value(line, "t", b, sizeof b), &t_ms) || t_ms < 0 ||
	    number(value(line, "x", b, sizeof b), &x) || number(value(line, "y", b, sizeof b), &y) ||
	    number(value(line, "h", b, sizeof b), &h))
		return -1;
	desk_frame_t f;
	memset(&f, 0, sizeof f);
	/* Sonar: five fields, a range, "-" (no echo) or "x" (faulty). */
	const char *s = value(line, "s", b, sizeof b);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		size_t n = strcspn(s, ",");
		if (n == 1 && *s == 'x') {
			f.fault_mask |= (uint8_t)(1u << i);
		} else if (n == 1 && *s == '-') {
			f.sonar_cm[i] = SONAR_MAX_CM;
		} else {
			char r[16];
			if (n == 0 || n >= sizeof r)
				return -1;
			memcpy(r, s, n);
			r[n] = '\0';
			if (number(r, &v) || v < 0 || v > 65535)
				return -1;
			f.sonar_cm[i] = (uint16_t)v;
		}
		s += n;
		if (i < ROBOT_SONAR_COUNT - 1) {
			if (*s != ',')
				return -1;
			s++;
		} else if (*s) {
			return -1;
		}
	}
	double fm = strtol(value(line, "f", b, sizeof b), NULL, 16);
	f.fault_mask |= (uint8_t)fm;
	double d, a, th;
	if (number_or_dash(value(line, "d", b, sizeof b), &d) ||
	    number_or_dash(value(line, "a", b, sizeof b), &a) ||
	    number_or_dash(value(line, "th", b, sizeof b), &th))
		return -1;
	f.has_p = isfinite(d) && isfinite(a) && isfinite(th);
	f.d_cm = (float)d;
	f.alpha_deg = (float)a;
	f.theta_deg = (float)th;
	f.side = strcmp(value(line, "sd", b, sizeof b), "R") == 0;
	if (number(value(line, "hc", b, sizeof b), &v) == 0)
		f.heading_cmd_deg = (float)v;
	else
		f.heading_cmd_deg = (float)h;
	f.left_cmd = number(value(line, "wl", b, sizeof b), &v) == 0 ? (float)v : NAN;
	f.right_cmd = number(value(line, "wr", b, sizeof b), &v) == 0 ? (float)v : NAN;
	f.why = (uint16_t)strtol(value(line, "why", b, sizeof b), NULL, 16);
	f.state = state_by_name(value(line, "st", b, sizeof b));
	f.x_cm = (float)x;
	f.y_cm = (float)y;
	f.heading_deg = (float)h;
	return add_frame(g, &f, t_ms);
}

/* Appends frame f (pose in x_cm, y_cm, heading_deg) at the robot's time t_ms, on the log's
 * time line, with its sonar hits. */
static int add_frame(log_t *g, desk_frame_t *fp, double t_ms)
{
	desk_frame_t f = *fp;
	f.clearance_cm = NAN;
	double t = t_ms / 1000.0 + g->t_offset_s;
	if (g->n && t < g->last_t_s) { /* the robot restarted: go on from where it was */
		g->t_offset_s = g->last_t_s;
		t = t_ms / 1000.0 + g->t_offset_s;
	}
	g->last_t_s = t;
	f.t_s = (float)t;
	f.odo_x_cm = f.x_cm;
	f.odo_y_cm = f.y_cm;
	f.odo_heading_deg = f.heading_deg;
	if (grow((void **)&g->frames, &g->cap, g->n, sizeof *g->frames))
		return -1;
	g->frames[g->n++] = f;
	double x = f.x_cm, y = f.y_cm, h = f.heading_deg;

	/* Where each echo came from: on the sensor's axis, at its range from the rim. */
	static const int bearings[] = ROBOT_SONAR_BEARINGS_DEG;
	const double body = ROBOT_BODY_RADIUS_MM / 10.0;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if ((f.fault_mask >> i) & 1 || f.sonar_cm[i] >= SONAR_MAX_CM ||
		    f.sonar_cm[i] < ROBOT_SONAR_MIN_CM)
			continue;
		if (grow((void **)&g->hits, &g->cap_hits, g->n_hits, sizeof *g->hits))
			break;
		double b_rad = (h + bearings[i]) * PI / 180.0, r = body + f.sonar_cm[i];
		g->hits[g->n_hits++] = (geom_vec_t){ x + r * cos(b_rad), y + r * sin(b_rad) };
	}
	return 0;
}

/* The plot frame gathered so far becomes a frame when it has a pose; counted bad if not. */
static void plot_flush(log_t *g)
{
	unsigned need = PLOT_OPEN | PLOT_X | PLOT_Y | PLOT_H;
	if (!(g->plot_have & PLOT_OPEN))
		return;
	desk_frame_t *f = &g->plot;
	f->has_p = (g->plot_have & (PLOT_D | PLOT_A | PLOT_TH)) == (PLOT_D | PLOT_A | PLOT_TH);
	if ((g->plot_have & need) != need || add_frame(g, f, g->plot_t_ms) != 0)
		g->bad++;
	g->plot_have = 0;
}

/* One plot line ">name:value[|flags]"; 0 when it was taken. A sensor without a line in a
 * frame had no echo or was faulty (plot mode leaves both out): it shows as no echo. */
static int take_plot(log_t *g, const char *line)
{
	char name[8], val[32];
	size_t n = strcspn(line + 1, ":");
	if (n == 0 || n >= sizeof name || line[1 + n] != ':')
		return -1;
	memcpy(name, line + 1, n);
	name[n] = '\0';
	const char *v = line + 2 + n;
	size_t m = strcspn(v, "|");
	if (m >= sizeof val)
		return -1;
	memcpy(val, v, m);
	val[m] = '\0';
	desk_frame_t *f = &g->plot;
	if (strcmp(name, "st") == 0) {
		if (!(g->plot_have & PLOT_OPEN))
			return -1;
		f->state = state_by_name(val);
		return 0;
	}
	double x;
	if (number(val, &x))
		return -1;
	if (strcmp(name, "t") == 0) {
		plot_flush(g);
		if (x < 0)
			return -1;
		memset(f, 0, sizeof *f);
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
			f->sonar_cm[i] = SONAR_MAX_CM;
		f->state = NAV_STATE_COUNT;
		g->plot_t_ms = x;
		g->plot_have = PLOT_OPEN;
		return 0;
	}
	if (!(g->plot_have & PLOT_OPEN))
		return -1; /* a frame's lines without its ">t:" (the log began mid-frame) */
	static const struct {
		const char *name;
		unsigned bit;
		size_t off;
	} fields[] = {
		{ "x", PLOT_X, offsetof(desk_frame_t, x_cm) },
		{ "y", PLOT_Y, offsetof(desk_frame_t, y_cm) },
		{ "h", PLOT_H, offsetof(desk_frame_t, heading_deg) },
		{ "wl", 0, offsetof(desk_frame_t, left_cmd) },
		{ "wr", 0, offsetof(desk_frame_t, right_cmd) },
		{ "d", PLOT_D, offsetof(desk_frame_t, d_cm) },
		{ "a", PLOT_A, offsetof(desk_frame_t, alpha_deg) },
		{ "th", PLOT_TH, offsetof(desk_frame_t, theta_deg) },
		{ "hc", 0, offsetof(desk_frame_t, heading_cmd_deg) },
	};
	for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++)
		if (strcmp(name, fields[k].name) == 0) {
			*(float *)(void *)((char *)f + fields[k].off) = (float)x;
			g->plot_have |= fields[k].bit;
			return 0;
		}
	if (name[0] == 's' && name[1] >= '0' && name[1] < '0' + ROBOT_SONAR_COUNT && !name[2]) {
		if (x < 0 || x > 65535)
			return -1;
		f->sonar_cm[name[1] - '0'] = (uint16_t)x;
		return 0;
	}
	/* An infrared ranger's range (plot mode sends only rangers with one: the others show
	 * as nothing within reach). */
	if (strncmp(name, "ir", 2) == 0 && name[2] >= '0' && name[2] < '0' + SNAPSHOT_IRS && !name[3]) {
		if (x < 0 || x >= IR_CM_FAR)
			return -1;
		if (!(f->ir_flags >> SNAPSHOT_IR_VERDICT_SHIFT))
			memset(f->ir_cm, IR_CM_FAR, sizeof f->ir_cm);
		f->ir_flags = IR_BANK_PRESENT << SNAPSHOT_IR_VERDICT_SHIFT;
		f->ir_cm[name[2] - '0'] = (uint8_t)x;
		return 0;
	}
	return strcmp(name, "gd") == 0 ? 0 : -1;
}

/* A line that is not telemetry but one the robot (or robotsim) sends. */
static int take_other(log_t *g, const char *line)
{
	char b[64];
	double x, y, tol;
	if (strncmp(line, "ok goal ", 8) == 0 && number(value(line, "x", b, sizeof b), &x) == 0 &&
	    number(value(line, "y", b, sizeof b), &y) == 0) {
		g->has_goal = 1;
		g->goal_x = x;
		g->goal_y = y;
		g->goal_tol = number(value(line, "tol", b, sizeof b), &tol) == 0 ? tol : 10.0;
		return 0;
	}
	if (strncmp(line, "ok status ", 10) == 0 && number(value(line, "gx", b, sizeof b), &x) == 0 &&
	    number(value(line, "gy", b, sizeof b), &y) == 0) {
		if (!g->has_goal)
			g->goal_tol = 10.0;
		g->has_goal = 1;
		g->goal_x = x;
		g->goal_y = y;
		return 0;
	}
	if (strncmp(line, "ev=", 3) == 0) {
		g->reached = strncmp(line + 3, "reached", 7) == 0;
		return 0;
	}
	if (strncmp(line, "ok", 2) == 0 || strncmp(line, "err ", 4) == 0 ||
	    strncmp(line, "boot ", 5) == 0 || strncmp(line, "selftest", 8) == 0 || line[0] == '#')
		return 0;
	return -1;
}

/* The rangers' ranges of an "ir=" line (from after "ir="), into frame f; 0 when taken. */
static int take_ir(desk_frame_t *f, const char *s)
{
	uint8_t cm[SNAPSHOT_IRS] = { 0 }, faults = 0;
	for (int k = 0; k < IR_COUNT; k++) {
		size_t n = strcspn(s, ", ");
		if (n == 1 && (*s == 'x' || *s == '-' || *s == 'n')) {
			cm[k] = *s == 'x' ? IR_CM_UNUSABLE : *s == '-' ? IR_CM_FAR : IR_NEAR_CM;
			if (*s == 'x')
				faults |= (uint8_t)(1u << k);
		} else {
			char r[8];
			double v;
			if (n == 0 || n >= sizeof r)
				return -1;
			memcpy(r, s, n);
			r[n] = '\0';
			if (number(r, &v) || v < 1 || v >= IR_CM_FAR)
				return -1;
			cm[k] = (uint8_t)v;
		}
		s += n;
		if (*s != (k < IR_COUNT - 1 ? ',' : ' '))
			return -1;
		s++;
	}
	memcpy(f->ir_cm, cm, sizeof f->ir_cm);
	f->ir_flags = (uint8_t)(faults | IR_BANK_PRESENT << SNAPSHOT_IR_VERDICT_SHIFT);
	return 0;
}

/* One line of the log, without its line end. */
static void take_line(log_t *g, char *line)
{
	for (char *p = line; *p; p++)
		if ((unsigned char)*p < 0x20 || (unsigned char)*p > 0x7e) {
			g->bad++; /* binary noise: a cut line, a baud rate mismatch */
			return;
		}
	/* The telemetry starts at "t=" (after a time stamp, if any). */
	char *t = strstr(line, "t=");
	while (t && t != line && t[-1] != ' ')
		t = strstr(t + 1, "t=");
	if (t && strstr(t, " x=")) {
		if (take_telemetry(g, t) != 0)
			g->bad++;
		return;
	}
	/* Other lines may carry a time stamp too: robotsim's "12.345 ", or "[...] ". */
	char *p = line;
	while (*p == ' ')
		p++;
	if (*p == '[' && strchr(p, ']')) {
		p = strchr(p, ']') + 1;
	} else {
		char *end;
		strtod(p, &end);
		if (end != p && *end == ' ')
			p = end;
	}
	while (*p == ' ')
		p++;
	if (*p == '\0')
		return; /* blank */
	if (*p == '>') {
		if (take_plot(g, p) != 0)
			g->bad++;
		return;
	}
	/* A frame's second line on a robot with infrared rangers ("ir=... r=..."): the
	 * rangers' ranges join the frame before it (the fused ones are those drawn already:
	 * the sonar's and the rangers'). */
	if (strncmp(p, "ir=", 3) == 0 && strstr(p, " r=")) {
		if (g->n == 0 || take_ir(&g->frames[g->n - 1], p + 3) != 0)
			g->bad++;
		return;
	}
	if (take_other(g, p) == 0)
		g->other++;
	else
		g->bad++;
}

static int read_log(log_t *g, FILE *in)
{
	char line[LINE_MAX_CHARS + 2];
	int c;
	size_t n = 0;
	int too_long = 0;
	while ((c = getc(in)) != EOF) {
		if (c == '\n') {
			if (too_long)
				g->bad++;
			else {
				while (n && line[n - 1] == '\r')
					n--;
				line[n] = '\0';
				take_line(g, line);
			}
			n = 0;
			too_long = 0;
		} else if (n < LINE_MAX_CHARS) {
			line[n++] = c == '\0' ? '\x01' : (char)c; /* a NUL makes the line bad */
		} else {
			too_long = 1;
		}
	}
	if (n || too_long) { /* the last line, cut off without its end */
		if (too_long)
			g->bad++;
		else {
			line[n] = '\0';
			take_line(g, line);
		}
	}
	return ferror(in) ? -1 : 0;
}

static int write_svg(const log_t *g, const char *path, const char *log_path, const char *title)
{
	world_t *w = calloc(1, sizeof *w);
	svg_pose_t *traj = malloc((size_t)(g->n ? g->n : 1) * sizeof *traj);
	int rc = -1;
	if (w && traj) {
		world_init(w, log_path);
		world_set_start(w, g->frames[0].x_cm, g->frames[0].y_cm, g->frames[0].heading_deg);
		if (g->has_goal)
			world_set_goal(w, g->goal_x, g->goal_y, g->goal_tol);
		for (int i = 0; i < g->n; i++)
			traj[i] = (svg_pose_t){ g->frames[i].t_s, g->frames[i].x_cm, g->frames[i].y_cm,
				                    g->frames[i].heading_deg };
		svg_run_t run = {
			.title = title,
			.traj = traj,
			.n_traj = g->n,
			.hits = g->hits,
			.n_hits = g->n_hits,
			.outline_every_s = 1.0,
			.end = g->reached ? SVG_END_REACHED : SVG_END_NONE,
		};
		rc = svg_save(path, w, &run);
	}
	free(w);
	free(traj);
	return rc;
}

static int write_html(const log_t *g, const char *path, const char *log_path, const char *title)
{
	world_t *w = calloc(1, sizeof *w);
	if (!w)
		return -1;
	world_init(w, log_path);
	world_set_start(w, g->frames[0].x_cm, g->frames[0].y_cm, g->frames[0].heading_deg);
	if (g->has_goal)
		world_set_goal(w, g->goal_x, g->goal_y, g->goal_tol);
	replay_run_t run = { title, g->frames, g->n,        0,         g->hits,  g->n_hits,
		                 NULL,  0,         g->has_goal, g->goal_x, g->goal_y };
	int rc = replay_save_html(path, w, &run);
	free(w);
	return rc;
}

static int usage(const char *prog)
{
	fprintf(stderr,
	        "usage: %s LOG [--svg FILE] [--html FILE]\n"
	        "  LOG: the robot's link recorded with telemetry on (e.g. cat /dev/ttyUSB0 > run.log,\n"
	        "  or robotsim --uart-log); draws the odometry path, sonar hits and plots.\n",
	        prog);
	return 3;
}

int main(int argc, char **argv)
{
	const char *log_path = NULL, *svg = NULL, *html = NULL;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
			usage(argv[0]);
			return 0;
		}
		if (strcmp(argv[i], "--svg") == 0 || strcmp(argv[i], "--html") == 0) {
			if (i + 1 >= argc || !argv[i + 1][0]) {
				fprintf(stderr, "logview: %s needs a file name\n", argv[i]);
				return 3;
			}
			const char **dst = argv[i][2] == 's' ? &svg : &html;
			if (*dst) {
				fprintf(stderr, "logview: %s given twice\n", argv[i]);
				return 3;
			}
			*dst = argv[++i];
		} else if (argv[i][0] == '-' && argv[i][1]) {
			fprintf(stderr, "logview: unknown option '%s'\n", argv[i]);
			return usage(argv[0]);
		} else if (log_path) {
			fprintf(stderr, "logview: one LOG expected, got '%s' and '%s'\n", log_path, argv[i]);
			return 3;
		} else {
			log_path = argv[i];
		}
	}
	if (!log_path)
		return usage(argv[0]);
	FILE *in = strcmp(log_path, "-") == 0 ? stdin : fopen(log_path, "rb");
	if (!in) {
		fprintf(stderr, "logview: %s: %s\n", log_path, strerror(errno));
		return 3;
	}
	log_t g;
	memset(&g, 0, sizeof g);
	int rc = read_log(&g, in);
	plot_flush(&g);
	if (in != stdin)
		fclose(in);
	if (rc != 0) {
		fprintf(stderr, "logview: %s: read error\n", log_path);
		return 3;
	}
	double span = g.n ? g.frames[g.n - 1].t_s - g.frames[0].t_s : 0.0;
	char title[512];
	snprintf(title, sizeof title,
	         "logview: %s: %d telemetry frames (%.1f s), %ld other lines, %ld bad lines skipped",
	         log_path, g.n, span, g.other, g.bad);
	printf("%s\n", title);
	if (g.n == 0) {
		fprintf(stderr,
		        "logview: %s has no telemetry (turn it on with `telemetry 10` before recording)\n",
		        log_path);
		return 1;
	}
	int status = 0;
	if (svg && write_svg(&g, svg, log_path, title) != 0) {
		fprintf(stderr, "logview: cannot write %s\n", svg);
		status = 3;
	}
	if (html && write_html(&g, html, log_path, title) != 0) {
		fprintf(stderr, "logview: cannot write %s\n", html);
		status = 3;
	}
	free(g.frames);
	free(g.hits);
	return status;
}
