/* desk.c: see desk.h. */
#include "desk/desk.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <avr_uart.h>
#include <parts/uart_pty.h>
#include <sim_gdb.h>

#include "board.h"

#define LINK_UART_NAME ('0' + LINK_USART_NUM)
#define PACE_SLIP_S    0.1 /* behind the wall clock by more than this: restart the reference */

void desk_init(desk_t *d)
{
	memset(d, 0, sizeof *d);
}

/* Runs fn(arg) with stdout's file descriptor pointed at stderr: simavr's parts print their
 * chatter with printf, and robotsim's stdout carries only its own lines. */
static void with_stdout_on_stderr(void (*fn)(void *), void *arg)
{
	fflush(stdout);
	int saved = dup(STDOUT_FILENO);
	if (saved < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
		if (saved >= 0)
			close(saved);
		fn(arg);
		return;
	}
	fn(arg);
	fflush(stdout);
	dup2(saved, STDOUT_FILENO);
	close(saved);
}

typedef struct {
	uart_pty_t *pty;
	avr_t *avr;
} pty_open_t;

static void pty_open(void *arg)
{
	pty_open_t *o = arg;
	uart_pty_init(o->avr, o->pty);
	if (o->pty->port[0].s)
		uart_pty_connect(o->pty, LINK_UART_NAME);
}

int desk_open_pty(desk_t *d, simboard_t *b, FILE *out)
{
	uart_pty_t *p = calloc(1, sizeof *p);
	if (!p) {
		fprintf(stderr, "robotsim: out of memory\n");
		return -1;
	}
	/* The part's thread inherits this mask: Ctrl-C is robotsim's (it ends the run with its
	 * summary), never the thread's, which would stop serving the terminal. */
	sigset_t block, old;
	sigemptyset(&block);
	sigaddset(&block, SIGINT);
	sigaddset(&block, SIGTERM);
	pthread_sigmask(SIG_BLOCK, &block, &old);
	pty_open_t o = { p, b->avr };
	with_stdout_on_stderr(pty_open, &o);
	pthread_sigmask(SIG_SETMASK, &old, NULL);
	if (!p->port[0].s) {
		fprintf(stderr, "robotsim: --pty: cannot create a pseudo-terminal\n");
		free(p);
		return -1;
	}
	/* uart_pty_connect() cleared the USART's stdio flag only; keep simavr from sleeping
	 * on polls (as simboard does). */
	uint32_t no_flags = 0;
	avr_ioctl(b->avr, AVR_IOCTL_UART_SET_FLAGS(LINK_UART_NAME), &no_flags);
	d->pty = p;
	d->board = b;
	snprintf(d->pty_path, sizeof d->pty_path, "%s", p->port[0].slavename);
	fprintf(out, "pty: %s\n", d->pty_path);
	fflush(out);
	d->paced = 1;
	clock_gettime(CLOCK_MONOTONIC, &d->wall0);
	d->sim0_s = simboard_time_s(b);
	return 0;
}

typedef struct {
	avr_t *avr;
	int rc;
} gdb_open_t;

static void gdb_open(void *arg)
{
	gdb_open_t *o = arg;
	o->rc = avr_gdb_init(o->avr);
}

int desk_gdb_listen(desk_t *d, simboard_t *b, unsigned port)
{
	avr_t *avr = b->avr;
	/* The stub installs its own sleep, which waits the wall clock out in select(): keep
	 * simboard's, which counts the sleeping cycles (the CPU load), and poll gdb from
	 * the run loop instead (the stub's run callback does, at each instruction). */
	void (*sleep_fn)(struct avr_t *, avr_cycle_count_t) = avr->sleep;
	avr->gdb_port = (int)port;
	gdb_open_t o = { avr, -1 };
	with_stdout_on_stderr(gdb_open, &o);
	if (o.rc != 0) {
		fprintf(stderr, "robotsim: --gdb: cannot listen on TCP port %u (in use?)\n", port);
		avr->gdb_port = 0;
		return -1;
	}
	avr->sleep = sleep_fn;
	avr->state = cpu_Stopped; /* halted at the reset vector until gdb says continue */
	d->gdb = 1;
	d->board = b;
	return 0;
}

void desk_gdb_wait(desk_t *d, unsigned wait_ms)
{
	if (d->gdb && d->board)
		avr_gdb_processor(d->board->avr, (int)(wait_ms * 1000u));
}

static double since_s(const struct timespec *a, const struct timespec *b)
{
	return (double)(b->tv_sec - a->tv_sec) + 1e-9 * (double)(b->tv_nsec - a->tv_nsec);
}

void desk_pace(desk_t *d, double sim_s)
{
	if (!d->paced)
		return;
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	double ahead = (sim_s - d->sim0_s) - since_s(&d->wall0, &now);
	if (ahead < -PACE_SLIP_S) {
		d->wall0 = now;
		d->sim0_s = sim_s;
	} else if (ahead > 0) {
		/* A signal (Ctrl-C) cuts the sleep short: the run loop sees it at once. */
		struct timespec w = { (time_t)ahead, (long)((ahead - (double)(time_t)ahead) * 1e9) };
		nanosleep(&w, NULL);
	}
}

void desk_start_recording(desk_t *d)
{
	d->recording = 1;
}

void desk_record(desk_t *d, const robot_snapshot_t *s, double t_s, double x_cm, double y_cm,
                 double heading_deg, double clearance_cm)
{
	if (!d->recording)
		return;
	if (d->n_frames == d->cap_frames) {
		int cap = d->cap_frames ? 2 * d->cap_frames : 4096;
		desk_frame_t *f = realloc(d->frames, (size_t)cap * sizeof *f);
		if (!f)
			return; /* the page shows what was recorded */
		d->frames = f;
		d->cap_frames = cap;
	}
	desk_frame_t *f = &d->frames[d->n_frames++];
	f->t_s = (float)t_s;
	f->x_cm = (float)x_cm;
	f->y_cm = (float)y_cm;
	f->heading_deg = (float)heading_deg;
	f->odo_x_cm = (float)(s->odo_x_mm / 10.0);
	f->odo_y_cm = (float)(s->odo_y_mm / 10.0);
	f->odo_heading_deg = (float)(s->odo_heading_cdeg / 100.0);
	memcpy(f->sonar_cm, s->sonar_cm, sizeof f->sonar_cm);
	f->fault_mask = s->fault_mask;
	memcpy(f->ir_cm, s->ir_cm, sizeof f->ir_cm);
	f->ir_flags = s->ir_flags;
	f->state = s->state;
	f->has_p = s->has_p;
	f->side = s->side;
	f->d_cm = (float)(s->d_mm / 10.0);
	f->alpha_deg = (float)(s->alpha_cdeg / 100.0);
	f->theta_deg = (float)(s->theta_cdeg / 100.0);
	f->heading_cmd_deg = (float)(s->heading_cmd_cdeg / 100.0);
	f->left_cmd = (float)(s->left_cmd_mm_s / 10.0);
	f->right_cmd = (float)(s->right_cmd_mm_s / 10.0);
	f->why = s->why;
	f->clearance_cm = (float)clearance_cm;
}

void desk_close(desk_t *d)
{
	uart_pty_t *p = d->pty;
	if (p) {
		/* What the firmware sent last (an answer, an event) reaches the terminal first. */
		for (int i = 0; i < 50 && p->pty.in.read != p->pty.in.write; i++)
			usleep(10000);
		/* Not uart_pty_stop(): it stops the thread with SIGINT, which the thread blocks. */
		pthread_cancel(p->thread);
		pthread_join(p->thread, NULL);
		if (p->port[0].s)
			close(p->port[0].s);
		free(p);
		d->pty = NULL;
	}
	if (d->gdb && d->board) {
		avr_deinit_gdb(d->board->avr);
		d->gdb = 0;
	}
}
