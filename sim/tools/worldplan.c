/*
 * worldplan: loads a world file (maps included), plans the body's shortest path from start to
 * goal (sim/world/path.h) and prints what it found and what it cost, as key=value:
 *
 *   obstacles=71 load_s=0.004 plan_s=0.021 status=ok shortest_cm=509.3 method=exact
 *   lower_cm=509.3 rounds=0 considered=71
 *
 *   build/sim/worldplan [--svg FILE] WORLD
 *
 * --svg draws the world and the path (svg.h). Exit 0 with a path, 1 without one (status=no
 * path), 3 for bad input. The benchmark uses it for the planning column of its growth table.
 */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "world/path.h"
#include "world/svg.h"
#include "world/world.h"

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
	const char *svg = NULL, *file = NULL;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--svg") == 0 && i + 1 < argc && !svg)
			svg = argv[++i];
		else if (argv[i][0] != '-' && !file)
			file = argv[i];
		else
			file = NULL, i = argc;
	}
	if (!file) {
		fprintf(stderr, "usage: worldplan [--svg FILE] WORLD\n");
		return 3;
	}
	static world_t w;
	char err[WORLD_ERR_MAX];
	double t0 = now_s();
	if (world_load(&w, file, err, sizeof err) != 0) {
		fprintf(stderr, "%s\n", err);
		return 3;
	}
	double t1 = now_s();
	path_result_t p;
	path_status_t st = path_shortest(&w, &p);
	double t2 = now_s();
	printf("obstacles=%d load_s=%.3f plan_s=%.3f status=%s", w.n_obstacles, t1 - t0, t2 - t1,
	       st == PATH_OK ? "ok" : path_status_name(st));
	if (st == PATH_OK)
		printf(" shortest_cm=%.1f method=%s lower_cm=%.1f rounds=%d considered=%d", p.length_cm,
		       path_method_name(p.method), p.lower_cm, p.rounds, p.n_considered);
	printf("\n");
	int rc = st == PATH_OK ? 0 : 1;
	if (svg) {
		char title[160];
		snprintf(title, sizeof title, "%s: shortest path %s", file,
		         st == PATH_OK ? "found" : path_status_name(st));
		svg_run_t run = {
			.title = title,
			.shortest = st == PATH_OK ? p.points : NULL,
			.n_shortest = st == PATH_OK ? p.n_points : 0,
			.outline_every_s = 1.0,
			.end = SVG_END_NONE,
		};
		if (svg_save(svg, &w, &run) != 0) {
			fprintf(stderr, "worldplan: cannot write %s\n", svg);
			rc = 3;
		}
	}
	path_free(&p);
	world_free(&w);
	return rc;
}
