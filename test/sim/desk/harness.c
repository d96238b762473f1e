/*
 * The desk (issue 14): the real firmware in robotsim as a builder uses it.
 *  - --pty: a script types pose, goal, go, status and stop on the pseudo-terminal, as into
 *    picocom, and reads the answers; the run is paced to the wall clock; Ctrl-C ends it
 *    with the summary.
 *  - --gdb: avr-gdb in batch mode breaks in nav_step and reads the firmware's state.
 *
 *   test_desk BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-desk"

typedef struct {
	pid_t pid;
	int out; /* robotsim's stdout (and stderr, for the log) */
	char buf[8192];
	size_t len;
} child_t;

static double wall_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Starts robotsim with args (NULL-terminated, after the program); stdout in a pipe,
 * stderr into TMP/NAME.err. */
static int spawn(child_t *c, const char *name, const char *const *args)
{
	memset(c, 0, sizeof *c);
	int p[2];
	if (pipe(p) != 0)
		return -1;
	if (system("mkdir -p " TMP) != 0)
		return -1;
	char err_path[256];
	snprintf(err_path, sizeof err_path, TMP "/%s.err", name);
	c->pid = fork();
	if (c->pid < 0)
		return -1;
	if (c->pid == 0) {
		dup2(p[1], STDOUT_FILENO);
		int e = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		if (e >= 0)
			dup2(e, STDERR_FILENO);
		close(p[0]);
		const char *argv[32];
		int n = 0;
		argv[n++] = robotsim_path();
		argv[n++] = "--firmware";
		argv[n++] = robotsim_firmware();
		while (*args && n < 31)
			argv[n++] = *args++;
		argv[n] = NULL;
		execv(argv[0], (char *const *)argv);
		_exit(127);
	}
	close(p[1]);
	c->out = p[0];
	return 0;
}

/* The next line from fd (without "\r\n") within timeout_s, kept in buf/len between calls.
 * Returns 1, or 0 on timeout or end of file. */
static int read_line(int fd, char *buf, size_t *len, size_t cap, char *line, size_t line_cap,
                     double timeout_s)
{
	double end = wall_s() + timeout_s;
	for (;;) {
		char *nl = memchr(buf, '\n', *len);
		if (nl) {
			size_t n = (size_t)(nl - buf);
			size_t k = n;
			while (k > 0 && buf[k - 1] == '\r')
				k--;
			if (k >= line_cap)
				k = line_cap - 1;
			memcpy(line, buf, k);
			line[k] = '\0';
			memmove(buf, nl + 1, *len - n - 1);
			*len -= n + 1;
			return 1;
		}
		double left = end - wall_s();
		if (left <= 0 || *len >= cap)
			return 0;
		struct pollfd pf = { fd, POLLIN, 0 };
		if (poll(&pf, 1, (int)(left * 1000) + 1) <= 0)
			continue;
		ssize_t r = read(fd, buf + *len, cap - *len);
		if (r <= 0)
			return 0;
		*len += (size_t)r;
	}
}

static int child_line(child_t *c, char *line, size_t cap, double timeout_s)
{
	return read_line(c->out, c->buf, &c->len, sizeof c->buf, line, cap, timeout_s);
}

/* Waits for the child's exit (at most timeout_s); its exit status, or -1. */
static int child_wait(child_t *c, double timeout_s)
{
	double end = wall_s() + timeout_s;
	int status;
	while (wall_s() < end) {
		pid_t r = waitpid(c->pid, &status, WNOHANG);
		if (r == c->pid)
			return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
		usleep(20000);
	}
	kill(c->pid, SIGKILL);
	waitpid(c->pid, &status, 0);
	return -1;
}

/* The last "result=" line among the child's remaining output. */
static void child_summary(child_t *c, robotsim_result_t *r, double timeout_s)
{
	char line[512];
	memset(r, 0, sizeof *r);
	while (child_line(c, line, sizeof line, timeout_s))
		if (strncmp(line, "result=", 7) == 0) {
			snprintf(r->summary, sizeof r->summary, "%.255s", line);
			robotsim_parse_summary(line, r);
		}
	printf("  %s\n", r->summary[0] ? r->summary : "(no summary line)");
}

/* ---- the pseudo-terminal -------------------------------------------------------------- */

typedef struct {
	int fd;
	char buf[4096];
	size_t len;
} term_t;

static int term_open(term_t *t, const char *path)
{
	memset(t, 0, sizeof *t);
	t->fd = open(path, O_RDWR | O_NOCTTY);
	if (t->fd < 0)
		return -1;
	struct termios tio;
	if (tcgetattr(t->fd, &tio) == 0) {
		cfmakeraw(&tio);
		tcsetattr(t->fd, TCSANOW, &tio);
	}
	return 0;
}

/* Types a command and returns its answer (the first line starting "ok " or "err "; other
 * lines, e.g. telemetry, are skipped). */
static int term_ask(term_t *t, const char *cmd, char *answer, size_t cap)
{
	char line[512];
	if (write(t->fd, cmd, strlen(cmd)) < 0 || write(t->fd, "\n", 1) < 0)
		return 0;
	while (read_line(t->fd, t->buf, &t->len, sizeof t->buf, line, sizeof line, 3.0)) {
		if (strncmp(line, "ok ", 3) == 0 || strncmp(line, "err ", 4) == 0) {
			snprintf(answer, cap, "%s", line);
			printf("  > %-22s < %s\n", cmd, answer);
			return 1;
		}
	}
	printf("  > %-22s < (no answer)\n", cmd);
	answer[0] = '\0';
	return 0;
}

static double field(const char *line, const char *key)
{
	char pat[32];
	snprintf(pat, sizeof pat, " %s=", key);
	const char *p = strstr(line, pat);
	return p ? atof(p + strlen(pat)) : NAN;
}

TEST(test_desk_pty_session_from_a_script)
{
	child_t c;
	const char *args[] = { "--pty", "--timeout", "60", "worlds/open_field.world", NULL };
	CHECK(spawn(&c, "pty", args) == 0);
	char line[512] = "";
	CHECK_MSG(child_line(&c, line, sizeof line, 10.0), "no first line from robotsim --pty");
	CHECK_MSG(strncmp(line, "pty: /dev/", 10) == 0, "first line: '%s'", line);
	term_t t;
	CHECK_MSG(term_open(&t, line + 5) == 0, "cannot open %s: %s", line + 5, strerror(errno));
	if (testlib_current_failures()) {
		kill(c.pid, SIGKILL);
		child_wait(&c, 5);
		return;
	}
	char a[512];
	/* The banner came before anyone listened; the robot answers from the first command. */
	term_ask(&t, "status", a, sizeof a);
	CHECK_MSG(strncmp(a, "ok status st=idle", 17) == 0, "%s", a);
	term_ask(&t, "pose 0 0 0", a, sizeof a);
	CHECK_MSG(strcmp(a, "ok pose x=0.0 y=0.0 h=0.0") == 0, "%s", a);
	term_ask(&t, "goal 300 0 10", a, sizeof a);
	CHECK_MSG(strcmp(a, "ok goal x=300.0 y=0.0 tol=10.0") == 0, "%s", a);
	term_ask(&t, "go", a, sizeof a);
	CHECK_MSG(strcmp(a, "ok go") == 0, "%s", a);
	double t_go = wall_s();
	usleep(2500000);
	term_ask(&t, "status", a, sizeof a);
	double x_driving = field(a, "x");
	CHECK_MSG(strstr(a, "st=drive") != NULL, "not driving 2.5 s after go: %s", a);
	term_ask(&t, "stop", a, sizeof a);
	CHECK_MSG(strcmp(a, "ok stop") == 0, "%s", a);
	double t_stop = wall_s();
	usleep(1000000);
	term_ask(&t, "status", a, sizeof a);
	double x_stopped = field(a, "x");
	CHECK_MSG(strstr(a, "st=idle") != NULL, "%s", a);
	usleep(800000);
	term_ask(&t, "status", a, sizeof a);
	CHECK_MSG(fabs(field(a, "x") - x_stopped) < 0.05, "moving after stop: %s", a);
	term_ask(&t, "frobnicate", a, sizeof a);
	CHECK_MSG(strcmp(a, "err unknown-command") == 0, "%s", a);
	/* Real time: 2.5 s of driving at up to 25 cm/s is at most ~65 cm, and well over 10. */
	printf("  drove %.1f cm in %.1f s of wall time\n", x_driving, t_stop - t_go);
	CHECK_MSG(x_driving > 10 && x_driving < 80,
	          "x=%.1f cm after 2.5 s: not paced to the wall clock", x_driving);

	/* Ctrl-C ends the run with its summary. */
	double t_int = wall_s();
	kill(c.pid, SIGINT);
	robotsim_result_t r;
	child_summary(&c, &r, 5.0);
	int rc = child_wait(&c, 5.0);
	CHECK_EQ(rc, 130);
	CHECK_MSG(strcmp(r.result, "interrupted") == 0, "%s", r.summary);
	CHECK_MSG(wall_s() - t_int < 3.0, "robotsim took %.1f s to end after Ctrl-C", wall_s() - t_int);
	/* Simulated time went at the wall clock's pace. */
	double wall = t_int - t_go;
	CHECK_MSG(r.time_s > 0.8 * wall && r.time_s < wall + 6.0,
	          "simulated %.2f s in about %.2f s of wall time", r.time_s, wall);
	CHECK_MSG(r.path_cm > 10 && r.min_clearance_cm > 0, "%s", r.summary);
	close(t.fd);
	close(c.out);
}

TEST(test_desk_refusals_before_the_run)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/open_field.world", "--pty --uart /dev/null", &r) != 0);
	CHECK_EQ(r.exit_code, 3);
	CHECK(robotsim_run("worlds/open_field.world", "--html /nonexistent/dir/run.html", &r) != 0);
	CHECK_EQ(r.exit_code, 3);
	/* A port already taken. */
	int s = socket(AF_INET, SOCK_STREAM, 0);
	struct sockaddr_in a;
	memset(&a, 0, sizeof a);
	a.sin_family = AF_INET;
	socklen_t len = sizeof a;
	CHECK(s >= 0 && bind(s, (struct sockaddr *)&a, sizeof a) == 0 && listen(s, 1) == 0 &&
	      getsockname(s, (struct sockaddr *)&a, &len) == 0);
	char opt[64];
	snprintf(opt, sizeof opt, "--gdb %u", ntohs(a.sin_port));
	CHECK(robotsim_run("worlds/open_field.world", opt, &r) != 0);
	CHECK_EQ(r.exit_code, 3);
	if (s >= 0)
		close(s);
}

/* ---- the debugger --------------------------------------------------------------------- */

/* A TCP port nobody listens on now (the kernel's choice). */
static unsigned free_port(void)
{
	int s = socket(AF_INET, SOCK_STREAM, 0);
	struct sockaddr_in a;
	memset(&a, 0, sizeof a);
	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	socklen_t len = sizeof a;
	unsigned port = 0;
	if (s >= 0 && bind(s, (struct sockaddr *)&a, sizeof a) == 0 &&
	    getsockname(s, (struct sockaddr *)&a, &len) == 0)
		port = ntohs(a.sin_port);
	if (s >= 0)
		close(s);
	return port;
}

TEST(test_desk_gdb_breaks_in_nav_step_and_reads_the_firmware)
{
	if (system("command -v avr-gdb >/dev/null 2>&1") != 0) {
		testlib_skip("avr-gdb is not installed (tools/ensure-deps.sh --with-gdb installs gdb-avr)");
		return;
	}
	unsigned port = free_port();
	CHECK(port > 0);
	char port_s[16];
	snprintf(port_s, sizeof port_s, "%u", port);
	child_t c;
	const char *args[] = {
		"--gdb", port_s, "--timeout", "2", "--uart-log", TMP "/gdb.log", "worlds/dead_ahead.world",
		NULL
	};
	CHECK(spawn(&c, "gdb", args) == 0);
	char line[512] = "";
	CHECK_MSG(child_line(&c, line, sizeof line, 10.0), "no first line from robotsim --gdb");
	CHECK_MSG(strncmp(line, "gdb: port ", 10) == 0, "first line: '%s'", line);
	/* Held at the reset vector: no simulated time passes until gdb continues. */
	usleep(300000);
	CHECK_MSG(waitpid(c.pid, NULL, WNOHANG) == 0, "robotsim did not wait for the debugger");

	char cmd[2048];
	snprintf(
			cmd, sizeof cmd,
			"avr-gdb -batch -nx -ex 'target remote :%u' -ex 'break nav_step' -ex continue -ex continue "
			"-ex 'print robot_snapshot.seq' -ex 'print nav.goal_x_mm' -ex 'print nav.has_goal' "
			"-ex 'delete' -ex 'break publish_snapshot' -ex continue -ex 'print robot_snapshot.seq' "
			"-ex 'print out->state' -ex 'delete' "
			"'%s' 2>&1",
			port, robotsim_firmware());
	FILE *g = popen(cmd, "r");
	CHECK(g != NULL);
	char all[16384] = "";
	int hits = 0;
	long values[8];
	int n_values = 0;
	while (g && fgets(line, sizeof line, g)) {
		strncat(all, line, sizeof all - strlen(all) - 1);
		if (strncmp(line, "Breakpoint 1, nav_step", 22) == 0)
			hits++;
		long v;
		if (line[0] == '$' && n_values < 8 && sscanf(strchr(line, '=') + 1, "%ld", &v) == 1)
			values[n_values++] = v;
	}
	int grc = g ? pclose(g) : -1;
	printf("%s", all);
	CHECK_MSG(grc == 0, "avr-gdb failed (%d)", grc);
	CHECK_EQ(hits, 2);
	CHECK_MSG(strstr(all, "Breakpoint 2, publish_snapshot") != NULL, "no stop in publish_snapshot");
	CHECK_EQ(n_values, 5);
	if (n_values == 5) {
		/* At the second step: one step published (seq +2 a step); the goal robotsim sent
		 * (dead_ahead: 300 cm) is in the navigation; in publish_snapshot, before it counts
		 * the step. */
		CHECK_EQ(values[0], 2);
		CHECK_EQ(values[1], 3000);
		CHECK_EQ(values[2], 1);
		CHECK_EQ(values[3], 2); /* publish_snapshot is about to count it */
		CHECK_MSG(values[4] >= 1 && values[4] <= 3, "state %ld: driving, avoiding or turning",
		          values[4]);
	}
	/* Once gdb is gone the world runs to the end of the run. */
	robotsim_result_t r;
	child_summary(&c, &r, 30.0);
	int rc = child_wait(&c, 30.0);
	CHECK_EQ(rc, 2);
	CHECK_MSG(strcmp(r.result, "timeout") == 0 && fabs(r.time_s - 2.0) < 0.01, "%s", r.summary);
	/* A halt is not a reset: the MCU sat at its reset vector, and robotsim knew why. */
	CHECK_MSG(robotsim_count(robotsim_slurp(TMP "/gdb.log"), "MCU reset") == 0,
	          "halts taken for resets");
	close(c.out);
}

/* ---- telemetry for plotters, and what s= shows ---------------------------------------- */

static const char *slurp(const char *path)
{
	return robotsim_slurp(path);
}

static int count(const char *hay, const char *needle)
{
	return robotsim_count(hay, needle);
}

TEST(test_desk_telemetry_plot_mode_in_the_firmware)
{
	robotsim_write_file(TMP "/plot.txt", "telemetry 10 plot\n@4 telemetry 10\n");
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/dead_ahead.world",
	                   "--timeout 6 --dead 4 --uart " TMP "/plot.txt --uart-log " TMP "/plot.log",
	                   &r) == 0);
	const char *log = slurp(TMP "/plot.log");
	CHECK_MSG(strstr(log, "ok telemetry 10 plot"), "no answer to telemetry 10 plot");
	/* 10 frames a second for about 3.7 s, each in two parts, every part whole. */
	int t = count(log, " >t:"), x = count(log, " >x:"), st = count(log, " >st:"),
		hc = count(log, " >hc:");
	int s2 = count(log, " >s2:"), s4 = count(log, " >s4:");
	printf("  plot frames: t %d, x %d, st %d, hc %d, s2 %d, s4 %d (sensor 4 dead)\n", t, x, st, hc,
	       s2, s4);
	CHECK_MSG(t >= 33 && t <= 40, "%d frames in ~3.7 s at 10 Hz", t);
	CHECK(x == t && st == t && hc >= t - 1 && hc <= t);
	CHECK_MSG(s2 >= t - 4 && s4 == 0, "s2 %d s4 %d", s2, s4); /* no reading in the first 0.3 s */
	CHECK_MSG(count(log, " >d:") > 5, "no collision point in the plot on dead_ahead");
	/* Back to key=value at 4 s: the dead sensor shows x, not 0. */
	const char *kv = strstr(log, " t=");
	CHECK_MSG(kv != NULL, "no key=value telemetry after 4 s");
	int lines = 0, x_shown = 0;
	for (const char *p = log; (p = strstr(p, " s=")); p += 3) {
		lines++;
		const char *e = strchr(p + 3, ' ');
		if (e && e - p > 4 && e[-1] == 'x' && e[-2] == ',')
			x_shown++;
	}
	CHECK_MSG(lines > 10 && x_shown == lines, "%d of %d lines show the dead sensor 4 as x", x_shown,
	          lines);
	CHECK_MSG(strstr(log, ",0 f=") == NULL && strstr(log, "=0,") == NULL, "a range of 0 shown");
}

TEST(test_desk_telemetry_no_echo_is_a_dash)
{
	robotsim_write_file(TMP "/kv.txt", "telemetry 5\n");
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/open_field.world",
	                   "--timeout 3 --uart " TMP "/kv.txt --uart-log " TMP "/kv.log", &r) == 0);
	const char *log = slurp(TMP "/kv.log");
	/* The open field: nothing within any sensor's range. */
	CHECK_MSG(count(log, " s=-,-,-,-,- ") >= 8, "open field: no echo must read -,-,-,-,-");
	for (const char *p = log; (p = strstr(p, " s=")); p += 3)
		CHECK_MSG(strncmp(p, " s=-,-,-,-,- ", 13) == 0 || strncmp(p, " s=x,x,x,x,x ", 13) == 0,
		          "%.20s: open field, before the first reading x, then -", p);
}

/* ---- the replay page in a real browser -------------------------------------------------- */

#include "desk/replay.h"
#include "world/world_mover.h"
#if DESK_HAVE_PNG
#include <png.h>
#endif

/* chromium in headless mode with the flags this machine's closed network needs, on a
 * fresh profile; extra: what to produce (--dump-dom, --screenshot=FILE). Its stdout goes to
 * out_path. Returns its exit status. */
static int chromium(const char *url, const char *extra, const char *out_path)
{
	char profile[] = "/tmp/test-desk-chromium-XXXXXX";
	if (!mkdtemp(profile))
		return -1;
	char cmd[2048];
	snprintf(
			cmd, sizeof cmd,
			"timeout 90 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
			"--disable-background-networking --disable-component-update --disable-sync "
			"--user-data-dir=%s --hide-scrollbars --window-size=1300,1100 %s '%s' >'%s' 2>/dev/null",
			profile, extra, url, out_path);
	int rc = system(cmd);
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", profile);
	if (system(cmd) != 0)
		printf("  could not remove %s\n", profile);
	return rc;
}

/* data-NAME="..." of the <output id="pose"> element in a dumped DOM; NAN when absent. */
static double dom_value(const char *dom, const char *name)
{
	const char *el = strstr(dom, "<output id=\"pose\"");
	if (!el)
		return NAN;
	char pat[40];
	snprintf(pat, sizeof pat, " data-%s=\"", name);
	const char *p = strstr(el, pat);
	const char *end = strchr(el, '>');
	if (!p || (end && p > end))
		return NAN;
	return atof(p + strlen(pat));
}

/* Row `index` (0 = first after the header) of robotsim's CSV: t, x, y. */
static int csv_row_at(const char *csv, int index, double *t, double *x, double *y)
{
	const char *p = strchr(csv, '\n');
	for (int i = 0; p && i < index; i++)
		p = strchr(p + 1, '\n');
	return p && sscanf(p + 1, "%lf,%lf,%lf", t, x, y) == 3 ? 0 : -1;
}

#if DESK_HAVE_PNG
/* A PNG screenshot as RGB bytes (malloc'd), its size in *w, *h; NULL when unreadable. */
static unsigned char *png_rgb(const char *path, unsigned *w, unsigned *h)
{
	png_image im;
	memset(&im, 0, sizeof im);
	im.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&im, path))
		return NULL;
	im.format = PNG_FORMAT_RGB;
	unsigned char *px = malloc(PNG_IMAGE_SIZE(im));
	if (!px || !png_image_finish_read(&im, NULL, px, 0, NULL)) {
		free(px);
		png_image_free(&im);
		return NULL;
	}
	*w = im.width;
	*h = im.height;
	return px;
}

/* Centre of the pixels of exactly colour rgb in a PNG screenshot; returns how many. */
static long png_find_colour(const char *path, unsigned rgb, double *cx, double *cy)
{
	unsigned width, height;
	unsigned char *px = png_rgb(path, &width, &height);
	if (!px)
		return -1;
	long n = 0;
	double sx = 0, sy = 0;
	for (unsigned y = 0; y < height; y++)
		for (unsigned x = 0; x < width; x++) {
			const unsigned char *q = px + 3 * ((size_t)y * width + x);
			if (((unsigned)q[0] << 16 | (unsigned)q[1] << 8 | q[2]) == rgb) {
				n++;
				sx += x + 0.5;
				sy += y + 0.5;
			}
		}
	free(px);
	if (n) {
		*cx = sx / (double)n;
		*cy = sy / (double)n;
	}
	return n;
}

/* Pixels of exactly colour rgb within r of (cx, cy) in a PNG screenshot, of those there. */
static double png_share_near(const char *path, unsigned rgb, double cx, double cy, double r)
{
	unsigned width, height;
	unsigned char *px = png_rgb(path, &width, &height);
	if (!px)
		return -1;
	long n = 0, all = 0;
	for (unsigned y = 0; y < height; y++)
		for (unsigned x = 0; x < width; x++) {
			if (hypot(x + 0.5 - cx, y + 0.5 - cy) > r)
				continue;
			const unsigned char *q = px + 3 * ((size_t)y * width + x);
			all++;
			n += ((unsigned)q[0] << 16 | (unsigned)q[1] << 8 | q[2]) == rgb;
		}
	free(px);
	return all ? (double)n / (double)all : 0.0;
}
#endif

TEST(test_desk_html_replay_in_headless_chromium)
{
	if (system("command -v chromium >/dev/null 2>&1") != 0) {
		testlib_skip("chromium is not installed (tools/ensure-deps.sh --with-browser installs it; "
		             "it needs apt-get)");
		return;
	}
	robotsim_result_t r;
	/* The replay page is the point here, not the physics: the kind world reaches the goal. */
	CHECK(robotsim_run("worlds/dead_ahead.world",
	                   "--profile ideal --html " TMP "/replay.html --csv " TMP "/replay.csv",
	                   &r) == 0);
	CHECK_EQ(r.exit_code, 0);
	char *csv = strdup(robotsim_slurp(TMP "/replay.csv"));
	const char *page = robotsim_slurp(TMP "/replay.html");
	/* Self-contained: no network, no external script or style. */
	CHECK_MSG(strstr(page, "<script src") == NULL && strstr(page, "http://") == NULL &&
	                  strstr(page, "https://") == NULL && strstr(page, "<link") == NULL,
	          "the page refers to something outside itself");
	char here[1024];
	CHECK(getcwd(here, sizeof here) != NULL);
	static const double seek[] = { 3.0, 8.5 };
	double px_seen[2] = { NAN, NAN };
	for (int k = 0; k < 2; k++) {
		char url[1400];
		snprintf(url, sizeof url, "file://%s/" TMP "/replay.html#t=%.2f", here, seek[k]);
		CHECK_EQ(chromium(url, "--dump-dom", TMP "/dom.html"), 0);
		const char *dom = robotsim_slurp(TMP "/dom.html");
		double t = dom_value(dom, "t"), x = dom_value(dom, "x"), y = dom_value(dom, "y");
		int frame = (int)dom_value(dom, "frame");
		double ct, cx, cy;
		CHECK_MSG(csv_row_at(csv, frame, &ct, &cx, &cy) == 0, "no CSV row %d", frame);
		printf("  seek %.2f s: page shows t=%.3f x=%.2f y=%.2f (frame %d); CSV row t=%.3f x=%.2f y=%.2f\n",
		       seek[k], t, x, y, frame, ct, cx, cy);
		/* The page shows the last control step at or before the time asked for, where the
		 * CSV has the robot (steps are at most CONTROL_MAX_PERIOD_MS, 60 ms, apart). */
		CHECK_MSG(t <= seek[k] + 1e-6 && t > seek[k] - 0.061, "seek %.2f showed t=%.3f", seek[k],
		          t);
		CHECK_NEAR(t, ct, 0.0005);
		CHECK_NEAR(x, cx, 0.006);
		CHECK_NEAR(y, cy, 0.006);
		double s = dom_value(dom, "scale"), ox = dom_value(dom, "ox"), oy = dom_value(dom, "oy");
		double want_x = dom_value(dom, "left") + ox + cx * s,
			   want_y = dom_value(dom, "top") + oy - cy * s;
#if DESK_HAVE_PNG
		/* And it is drawn there: the body's colour in the screenshot, centred on that point. */
		char shot[1300];
		snprintf(shot, sizeof shot, "--screenshot=%s/" TMP "/shot%d.png", here, k);
		CHECK_EQ(chromium(url, shot, TMP "/shot.out"), 0);
		char png[1300];
		snprintf(png, sizeof png, "%s/" TMP "/shot%d.png", here, k);
		double bx = NAN, by = NAN;
		long n = png_find_colour(png, REPLAY_BODY_RGB, &bx, &by);
		double r_px = 10.0 * s; /* the body's radius */
		printf("  screenshot: %ld body pixels centred at (%.1f, %.1f), the CSV's pose at (%.1f, %.1f)\n",
		       n, bx, by, want_x, want_y);
		CHECK_MSG(n > 0.6 * 3.14159 * r_px * r_px,
		          "%ld body pixels, a disc of %.1f px radius has more", n, r_px);
		CHECK_MSG(hypot(bx - want_x, by - want_y) < 2.5,
		          "body drawn at (%.1f, %.1f), CSV pose at (%.1f, %.1f)", bx, by, want_x, want_y);
		px_seen[k] = bx;
#else
		(void)want_y;
		px_seen[k] = want_x;
		printf("  (no libpng at build time: the screenshot is not checked)\n");
#endif
	}
	/* Seeking moved the robot on the page. */
	CHECK_MSG(fabs(px_seen[1] - px_seen[0]) > 20,
	          "the robot was drawn at the same place at both times");
	free(csv);
}

/* Movers on the replay page (issue 17): at the time shown, each mover's disc is where the
 * world puts it then, and it is drawn there. */
TEST(test_desk_html_replay_shows_movers_where_they_are)
{
	if (system("command -v chromium >/dev/null 2>&1") != 0) {
		testlib_skip("chromium is not installed (tools/ensure-deps.sh --with-browser installs it; "
		             "it needs apt-get)");
		return;
	}
	robotsim_write_file(TMP "/movers.world",
	                    "start 0 0 0\ngoal 300 0\nmover 12 40 150 -120 150 120\n"
	                    "mover 8 25 60 100 260 100 260 160\n");
	robotsim_result_t r;
	CHECK(robotsim_run(TMP "/movers.world",
	                   "--profile ideal --timeout 8 --html " TMP "/movers.html", &r) == 0);
	CHECK_MSG(robotsim_ran(&r), "exit %d", r.exit_code);
	static world_t w;
	char err[WORLD_ERR_MAX], here[1024];
	CHECK_MSG(world_load(&w, TMP "/movers.world", err, sizeof err) == 0, "%s", err);
	CHECK(getcwd(here, sizeof here) != NULL);
	static const double seek[] = { 1.5, 4.0 };
	for (int s = 0; s < 2; s++) {
		char url[1400];
		snprintf(url, sizeof url, "file://%s/" TMP "/movers.html#t=%.2f", here, seek[s]);
		CHECK_EQ(chromium(url, "--dump-dom", TMP "/movers-dom.html"), 0);
		const char *dom = robotsim_slurp(TMP "/movers-dom.html");
		double t = dom_value(dom, "t");
		CHECK_MSG(t <= seek[s] + 1e-6 && t > seek[s] - 0.1, "seek %.2f showed t=%.3f", seek[s], t);
		double at_x[2], at_y[2];
		for (int k = 0; k < 2; k++) {
			char nx[16], ny[16];
			snprintf(nx, sizeof nx, "m%dx", k);
			snprintf(ny, sizeof ny, "m%dy", k);
			geom_vec_t want = world_mover_position(&w.movers[k], t);
			printf("  t=%.3f mover %d: page (%.1f, %.1f), world (%.2f, %.2f)\n", t, k,
			       dom_value(dom, nx), dom_value(dom, ny), want.x, want.y);
			CHECK_NEAR(dom_value(dom, nx), want.x, 0.051);
			CHECK_NEAR(dom_value(dom, ny), want.y, 0.051);
			double sc = dom_value(dom, "scale");
			at_x[k] = dom_value(dom, "left") + dom_value(dom, "ox") + want.x * sc;
			at_y[k] = dom_value(dom, "top") + dom_value(dom, "oy") - want.y * sc;
		}
#if DESK_HAVE_PNG
		char shot[1300], png[1300];
		snprintf(shot, sizeof shot, "--screenshot=%s/" TMP "/movers%d.png", here, s);
		snprintf(png, sizeof png, "%s/" TMP "/movers%d.png", here, s);
		CHECK_EQ(chromium(url, shot, TMP "/shot.out"), 0);
		double sc = dom_value(dom, "scale");
		for (int k = 0; k < 2; k++) {
			/* The disc's inner part is the movers' colour (its rim is outlined). */
			double share = png_share_near(png, REPLAY_MOVER_RGB, at_x[k], at_y[k],
			                              0.7 * w.movers[k].r * sc);
			CHECK_MSG(share > 0.9, "mover %d at %.2f s: %.0f %% of its disc drawn at (%.1f, %.1f)",
			          k, t, 100 * share, at_x[k], at_y[k]);
		}
#endif
	}
	world_free(&w);
}

TEST(test_desk_csv_states_and_masks_as_the_link_shows_them)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/dead_ahead.world", "--dead 1 --timeout 8 --csv " TMP "/names.csv",
	                   &r) == 0);
	const char *csv = robotsim_slurp(TMP "/names.csv");
	CHECK_MSG(strstr(csv, ",v_cmd,omega_cmd_deg_s,state,fault_mask,why,clearance_cm"), "header");
	int rows = 0, named = 0, masked = 0, dead_empty = 0;
	for (const char *p = strchr(csv, '\n'); p && p[1]; p = strchr(p + 1, '\n')) {
		char line[1024];
		size_t n = strcspn(p + 1, "\n");
		if (n >= sizeof line)
			continue;
		memcpy(line, p + 1, n);
		line[n] = '\0';
		char *col[40];
		int k = 0;
		for (char *q = line, *e; k < 40; q = e + 1) {
			col[k++] = q;
			if (!(e = strchr(q, ',')))
				break;
			*e = '\0';
		}
		if (k < 29) /* the infrared columns may follow */
			continue;
		rows++;
		static const char *const states[] = {
			"idle",    "drive", "avoid", "turn",   "reached",
			"blocked", "fault", "yield", "follow", "unreachable"
		};
		for (int s = 0; s < (int)(sizeof states / sizeof states[0]); s++)
			named += strcmp(col[25], states[s]) == 0;
		masked += strcmp(col[26], "02") == 0 && strlen(col[27]) == 4;
		dead_empty += col[13][0] == '\0'; /* sonar1: the dead sensor */
	}
	printf("  %d rows: %d states by name, %d with fault_mask 02, %d with sonar1 empty\n", rows,
	       named, masked, dead_empty);
	CHECK(rows > 150); /* 8 s of control steps, about 25 a second */
	CHECK_EQ(named, rows);
	CHECK_EQ(masked, rows);
	CHECK_EQ(dead_empty, rows);
}

/* ---- logview: a recorded log, with bad lines ------------------------------------------ */

/* BUILD/host/logview beside BUILD/sim/robotsim. */
static const char *logview_path(void)
{
	static char p[700];
	snprintf(p, sizeof p, "%s", robotsim_path());
	char *sim = strstr(p, "sim/robotsim");
	if (sim)
		snprintf(sim, sizeof p - (size_t)(sim - p), "host/logview");
	return p;
}

/* Runs logview; its first output line in out, its exit status returned. */
static int logview(const char *args, char *out, size_t cap)
{
	char cmd[1600];
	snprintf(cmd, sizeof cmd, "%s %s 2>&1", logview_path(), args);
	FILE *p = popen(cmd, "r");
	out[0] = '\0';
	if (!p)
		return -1;
	char line[512];
	while (fgets(line, sizeof line, p))
		if (!out[0])
			snprintf(out, cap, "%.*s", (int)strcspn(line, "\n"), line);
	int st = pclose(p);
	printf("  logview %s\n    -> %s (exit %d)\n", args, out, WEXITSTATUS(st));
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(test_desk_logview_on_a_recorded_log_with_bad_lines)
{
	/* A log as robotsim records it (time stamps in front), telemetry at 10 Hz. */
	robotsim_write_file(TMP "/tele.txt", "telemetry 10\n");
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/dead_ahead.world",
	                   "--uart " TMP "/tele.txt --uart-log " TMP "/run.log", &r) == 0);
	char *log = strdup(robotsim_slurp(TMP "/run.log"));
	int telemetry = robotsim_count(log, " t=") - robotsim_count(log, "ev=");
	/* The same as a serial capture gives it: no time stamps, "\r\n", then line noise: a line
	 * cut short, binary bytes, a line far too long, a telemetry line with a bad number, an
	 * unknown line, and a last line without its end. */
	FILE *f = fopen(TMP "/capture.log", "w");
	CHECK(f != NULL);
	if (!f) {
		free(log);
		return;
	}
	for (char *p = log; *p;) {
		size_t n = strcspn(p, "\n");
		char *text = memchr(p, ' ', n); /* after robotsim's time stamp */
		if (text && p[0] != '#' && text[1] != '#')
			fprintf(f, "%.*s\r\n", (int)(n - (size_t)(text + 1 - p)), text + 1);
		p += n + (p[n] == '\n');
	}
	fputs("t=9999 st=dri\r\n", f);
	fputs("\x01\x02\xfe\xff garbage\r\n", f);
	for (int i = 0; i < 3000; i++)
		fputc('a', f);
	fputs("\r\n", f);
	fputs("t=10000 st=drive x=12..5 y=0.0 h=0.0 wl=1.0 wr=1.0 s=-,-,-,-,- f=00 d=- a=- th=- sd=L hc=0.0 gd=- why=0000\r\n",
	      f);
	fputs("hello robot\r\n", f);
	fputs("t=10100 st=drive x=1", f);
	fclose(f);

	char out[512];
	CHECK_EQ(logview(TMP "/capture.log --svg " TMP "/capture.svg --html " TMP "/capture.html", out,
	                 sizeof out),
	         0);
	char want[128];
	snprintf(want, sizeof want, ": %d telemetry frames", telemetry);
	CHECK_MSG(strstr(out, want) != NULL, "want%s in: %s", want, out);
	CHECK_MSG(strstr(out, " 6 bad lines skipped"), "%s", out);
	const char *svg = robotsim_slurp(TMP "/capture.svg");
	CHECK_MSG(strstr(svg, "<svg") && strstr(svg, "</svg>") && strstr(svg, "polyline"),
	          "no path in the SVG");
	const char *html = robotsim_slurp(TMP "/capture.html");
	const char *ts = strstr(html, "\nt:[");
	int frames = 0;
	for (const char *p = ts; p && *p && *p != ']'; p++)
		frames += *p == ',';
	CHECK_MSG(ts && frames + 1 == telemetry, "%d frames in the page, %d telemetry lines",
	          frames + 1, telemetry);
	CHECK_MSG(strstr(html, "truth:0"), "a robot's log is drawn as odometry");

	/* The time-stamped form gives the same; an empty log or a missing one is an error. */
	CHECK_EQ(logview(TMP "/run.log", out, sizeof out), 0);
	CHECK_MSG(strstr(out, want) && strstr(out, " 0 bad lines"), "%s", out);
	robotsim_write_file(TMP "/empty.log", "boot reset=power fw=1.0\r\n");
	CHECK_EQ(logview(TMP "/empty.log", out, sizeof out), 1);
	CHECK_EQ(logview(TMP "/no-such.log", out, sizeof out), 3);
	CHECK_EQ(logview(TMP "/run.log --svg", out, sizeof out), 3);
	free(log);

	/* A log recorded in plot mode: a frame from each ">t:" to the next. Joined mid-frame
	 * (lines before the first >t:) and cut off inside a frame without its pose: bad. */
	robotsim_write_file(TMP "/teleplot.txt", "telemetry 10 plot\n");
	CHECK(robotsim_run("worlds/dead_ahead.world",
	                   "--uart " TMP "/teleplot.txt --uart-log " TMP "/plot.log", &r) == 0);
	log = strdup(robotsim_slurp(TMP "/plot.log"));
	int frames_sent = robotsim_count(log, " >t:");
	f = fopen(TMP "/plot-capture.log", "w");
	CHECK(f != NULL);
	if (f) {
		fputs(">x:12.5\r\n>y:1.0\r\n", f);
		fputs(log, f);
		fputs(">t:999999|np\r\n>x:1.0\r\n", f);
		fclose(f);
	}
	/* The run may end inside the robot's last frame (before its pose): that one is bad too. */
	const char *last = log, *at;
	while ((at = strstr(last, " >t:")) != NULL)
		last = at + 1;
	int cut = last != log && strstr(last, " >h:") == NULL;
	CHECK_EQ(logview(TMP "/plot-capture.log --html " TMP "/plot.html", out, sizeof out), 0);
	snprintf(want, sizeof want, ": %d telemetry frames", frames_sent - cut);
	char bad[32];
	snprintf(bad, sizeof bad, " %d bad lines", 3 + cut);
	CHECK_MSG(strstr(out, want) && strstr(out, bad), "want%s and%s in: %s", want, bad, out);
	free(log);
}
