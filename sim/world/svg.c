/*
 * svg.c: the run picture of svg.h.
 *
 * Drawing units are pixels: the world is scaled to about SVG_FIT_PX on its larger side, so
 * that text, strokes and markers keep a readable size whatever the world's extent, and the
 * scale bar says what a length on the page means. World y grows up, SVG y grows down: every
 * point goes through X() and Y().
 */
#include "world/svg.h"

#include <string.h>

#include "world/world_mover.h"

#define SVG_FIT_PX       900.0 /* larger world side on the page */
#define SVG_MIN_W_PX     760.0 /* the legend needs this width */
#define SVG_PAD_PX       20.0
#define SVG_HEAD_PX      54.0 /* title band */
#define SVG_LEGEND_PX    64.0 /* legend band */
#define SVG_MARGIN_CM    20.0 /* world margin around everything drawn */
#define SVG_MAX_OUTLINES 4000 /* keeps very long runs' files reasonable */

#define C_OBST           "#9e9e9e"
#define C_OBST_S         "#5a5a5a"
#define C_MAP            "#7d7d7d"
#define C_TRAJ           "#1f5fbf"
#define C_HIT            "#f08c00"
#define C_PATH           "#2e9d3a"
#define C_GOAL           "#2e9d3a"
#define C_BAD            "#d62728"
#define C_GRID           "#e8e8e8"
#define C_MOVER          "#8e44ad"

typedef struct {
	FILE *f;
	double s;          /* px per cm */
	double minx, maxy; /* world corner drawn at (ox, oy) */
	double ox, oy;
	double width, height; /* page, px */
	double w_px, h_px;    /* world area, px */
} view_t;

static double X(const view_t *v, double x)
{
	return v->ox + (x - v->minx) * v->s;
}
static double Y(const view_t *v, double y)
{
	return v->oy + (v->maxy - y) * v->s;
}

/* Text made safe for XML character data: markup escaped, non-ASCII and controls as '?'. */
static void put_text(FILE *f, const char *s)
{
	for (; s && *s; s++) {
		unsigned char c = (unsigned char)*s;
		switch (c) {
		case '&':
			fputs("&amp;", f);
			break;
		case '<':
			fputs("&lt;", f);
			break;
		case '>':
			fputs("&gt;", f);
			break;
		case '"':
			fputs("&quot;", f);
			break;
		default:
			fputc(c >= 0x20 && c < 0x7f ? (int)c : '?', f);
			break;
		}
	}
}

static void grow(double bb[4], double x, double y, double r)
{
	if (!isfinite(x) || !isfinite(y))
		return;
	bb[0] = fmin(bb[0], x - r);
	bb[1] = fmin(bb[1], y - r);
	bb[2] = fmax(bb[2], x + r);
	bb[3] = fmax(bb[3], y + r);
}

static void layout(view_t *v, const world_t *w, const svg_run_t *run)
{
	double bb[4];
	world_bounds(w, bb);
	for (int k = 0; k < w->n_movers; k++) {
		grow(bb, w->movers[k].bb[0], w->movers[k].bb[1], 0.0);
		grow(bb, w->movers[k].bb[2], w->movers[k].bb[3], 0.0);
	}
	if (run) {
		for (int i = 0; i < run->n_traj; i++)
			grow(bb, run->traj[i].x, run->traj[i].y, w->body_r);
		for (int i = 0; i < run->n_hits; i++)
			grow(bb, run->hits[i].x, run->hits[i].y, 0.0);
		for (int i = 0; run->shortest && i < run->n_shortest; i++)
			grow(bb, run->shortest[i].x, run->shortest[i].y, 0.0);
	}
	double wc = bb[2] - bb[0] + 2 * SVG_MARGIN_CM, hc = bb[3] - bb[1] + 2 * SVG_MARGIN_CM;
	v->s = SVG_FIT_PX / fmax(wc, hc);
	v->s = fmin(4.0, fmax(0.02, v->s));
	v->w_px = wc * v->s;
	v->h_px = hc * v->s;
	v->width = fmax(v->w_px + 2 * SVG_PAD_PX, SVG_MIN_W_PX);
	v->height = SVG_HEAD_PX + v->h_px + SVG_LEGEND_PX + SVG_PAD_PX;
	v->minx = bb[0] - SVG_MARGIN_CM;
	v->maxy = bb[3] + SVG_MARGIN_CM;
	v->ox = 0.5 * (v->width - v->w_px);
	v->oy = SVG_HEAD_PX;
}

/* The smallest step of 1-2-5 x 10^k cm that is at least min_px long on the page. */
static double nice_step(double s, double min_px)
{
	static const double m[3] = { 1, 2, 5 };
	for (double p = 1; p < 1e7; p *= 10)
		for (int i = 0; i < 3; i++)
			if (m[i] * p * s >= min_px)
				return m[i] * p;
	return 1e7;
}

static void draw_grid(const view_t *v)
{
	double step = fmax(50.0, nice_step(v->s, 40.0));
	double minx = v->minx, maxx = v->minx + v->w_px / v->s;
	double maxy = v->maxy, miny = v->maxy - v->h_px / v->s;
	fprintf(v->f, "<g id=\"grid\" stroke=\"" C_GRID "\" stroke-width=\"1\">\n");
	for (double x = ceil(minx / step) * step; x <= maxx; x += step)
		fprintf(v->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", X(v, x),
		        Y(v, maxy), X(v, x), Y(v, miny));
	for (double y = ceil(miny / step) * step; y <= maxy; y += step)
		fprintf(v->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", X(v, minx),
		        Y(v, y), X(v, maxx), Y(v, y));
	fprintf(v->f, "</g>\n");
}

static void draw_polygon(const view_t *v, const world_obstacle_t *o)
{
	fprintf(v->f, "<polygon points=\"");
	for (int k = 0; k < o->n; k++)
		fprintf(v->f, "%s%.2f,%.2f", k ? " " : "", X(v, o->v[k].x), Y(v, o->v[k].y));
	fprintf(v->f, "\"/>\n");
}

static void draw_obstacles(const view_t *v, const world_t *w)
{
	/* Maps first, as one solid surface: their rectangles without outlines (which would
	 * show the seams of the merge), edges kept crisp. */
	int maps = 0;
	for (int i = 0; i < w->n_obstacles && !maps; i++)
		maps = w->obs[i].from_map;
	if (maps) {
		fprintf(v->f, "<g id=\"map\" fill=\"" C_MAP "\" shape-rendering=\"crispEdges\">\n");
		for (int i = 0; i < w->n_obstacles; i++) {
			const world_obstacle_t *o = &w->obs[i];
			if (!o->from_map)
				continue;
			if (o->kind == WORLD_BOX)
				fprintf(v->f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/>\n",
				        X(v, o->x0), Y(v, o->y1), (o->x1 - o->x0) * v->s, (o->y1 - o->y0) * v->s);
			else
				draw_polygon(v, o);
		}
		fprintf(v->f, "</g>\n");
	}
	fprintf(v->f, "<g id=\"obstacles\" fill=\"" C_OBST "\" stroke=\"" C_OBST_S
	              "\" stroke-width=\"1\">\n");
	for (int i = 0; i < w->n_obstacles; i++) {
		const world_obstacle_t *o = &w->obs[i];
		if (o->from_map)
			continue;
		if (o->kind == WORLD_CIRCLE) {
			fprintf(v->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\"/>\n", X(v, o->cx),
			        Y(v, o->cy), o->r * v->s);
		} else {
			draw_polygon(v, o);
		}
	}
	fprintf(v->f, "</g>\n");
}

static void polyline_xy(const view_t *v, const geom_vec_t *p, int n, const char *id,
                        const char *style);

/* The time the picture ends: the last pose's (0 without a run). */
static double end_time(const svg_run_t *run)
{
	for (int i = run ? run->n_traj - 1 : -1; i >= 0; i--)
		if (isfinite(run->traj[i].t_s))
			return run->traj[i].t_s;
	return 0.0;
}

/* Each mover's track (dashed), the disc where it was at t = 0 (dashed outline) and where
 * it was when the run ended (filled, with its time). */
static void draw_movers(const view_t *v, const world_t *w, double t_end)
{
	if (w->n_movers == 0)
		return;
	fprintf(v->f, "<g id=\"movers\">\n");
	for (int k = 0; k < w->n_movers; k++) {
		const world_mover_t *m = &w->movers[k];
		char id[32];
		snprintf(id, sizeof id, "mover%d-track", k);
		polyline_xy(v, m->p, m->n, id,
		            "stroke=\"" C_MOVER "\" stroke-width=\"1.2\" stroke-dasharray=\"2 3\"");
		geom_vec_t a = world_mover_position(m, 0.0), b = world_mover_position(m, t_end);
		fprintf(v->f,
		        "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"none\" stroke=\"" C_MOVER
		        "\" stroke-dasharray=\"3 2\"/>\n",
		        X(v, a.x), Y(v, a.y), m->r * v->s);
		fprintf(v->f,
		        "<circle id=\"mover%d\" cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"" C_MOVER
		        "\" fill-opacity=\"0.55\" stroke=\"" C_MOVER "\"/>\n",
		        k, X(v, b.x), Y(v, b.y), m->r * v->s);
		fprintf(v->f,
		        "<text x=\"%.1f\" y=\"%.1f\" font-size=\"10\" fill=\"" C_MOVER "\">%.1f s</text>\n",
		        X(v, b.x) + m->r * v->s + 2, Y(v, b.y) + 3, t_end);
	}
	fprintf(v->f, "</g>\n");
}

static void polyline_xy(const view_t *v, const geom_vec_t *p, int n, const char *id,
                        const char *style)
{
	fprintf(v->f, "<polyline id=\"%s\" fill=\"none\" %s points=\"", id, style);
	int k = 0;
	for (int i = 0; i < n; i++)
		if (isfinite(p[i].x) && isfinite(p[i].y))
			fprintf(v->f, "%s%.1f,%.1f", k++ ? " " : "", X(v, p[i].x), Y(v, p[i].y));
	fprintf(v->f, "\"/>\n");
}

/* The body's outline at a pose with a tick from the centre to the rim along the heading. */
static void robot_outline(const view_t *v, double x, double y, double h_deg, double r,
                          const char *attrs)
{
	double px = X(v, x), py = Y(v, y), rp = r * v->s;
	double hx = px + rp * cos(h_deg * GEOM_DEG), hy = py - rp * sin(h_deg * GEOM_DEG);
	fprintf(v->f,
	        "<g %s><circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\"/>"
	        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/></g>\n",
	        attrs, px, py, rp, px, py, hx, hy);
}

static int pose_ok(const svg_pose_t *p)
{
	return isfinite(p->x) && isfinite(p->y) && isfinite(p->heading_deg) && isfinite(p->t_s);
}

static void draw_run(const view_t *v, const world_t *w, const svg_run_t *run)
{
	if (run->shortest && run->n_shortest > 1)
		polyline_xy(v, run->shortest, run->n_shortest, "shortest",
		            "stroke=\"" C_PATH "\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"");

	fprintf(v->f, "<polyline id=\"trajectory\" fill=\"none\" stroke=\"" C_TRAJ
	              "\" stroke-width=\"2\" stroke-linejoin=\"round\" points=\"");
	int k = 0;
	for (int i = 0; i < run->n_traj; i++)
		if (pose_ok(&run->traj[i]))
			fprintf(v->f, "%s%.1f,%.1f", k++ ? " " : "", X(v, run->traj[i].x),
			        Y(v, run->traj[i].y));
	fprintf(v->f, "\"/>\n");

	double period = run->outline_every_s > 0.0 ? run->outline_every_s : 1.0;
	fprintf(v->f, "<g id=\"outlines\">\n");
	int drawn = 0;
	double next = -INFINITY;
	for (int i = 0; i < run->n_traj && drawn < SVG_MAX_OUTLINES; i++) {
		const svg_pose_t *p = &run->traj[i];
		if (!pose_ok(p) || p->t_s < next)
			continue;
		robot_outline(v, p->x, p->y, p->heading_deg, w->body_r,
		              "fill=\"none\" stroke=\"" C_TRAJ
		              "\" stroke-opacity=\"0.45\" stroke-width=\"1\"");
		drawn++;
		/* The next whole multiple of the period after this pose. */
		next = (floor(p->t_s / period + 1e-9) + 1.0) * period;
	}
	fprintf(v->f, "</g>\n");

	fprintf(v->f, "<g id=\"hits\" fill=\"" C_HIT "\">\n");
	for (int i = 0; i < run->n_hits; i++)
		if (isfinite(run->hits[i].x) && isfinite(run->hits[i].y))
			fprintf(v->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\"/>\n", X(v, run->hits[i].x),
			        Y(v, run->hits[i].y));
	fprintf(v->f, "</g>\n");

	/* The final pose, in the result's colour. */
	const svg_pose_t *last = NULL;
	for (int i = run->n_traj - 1; i >= 0 && !last; i--)
		if (pose_ok(&run->traj[i]))
			last = &run->traj[i];
	const char *col = run->end == SVG_END_REACHED     ? C_GOAL
	                  : run->end == SVG_END_COLLISION ? C_BAD
	                  : run->end == SVG_END_TIMEOUT   ? C_HIT
	                                                  : NULL;
	if (last && col) {
		char attrs[96];
		snprintf(attrs, sizeof attrs, "id=\"end\" fill=\"none\" stroke=\"%s\" stroke-width=\"2.5\"",
		         col);
		robot_outline(v, last->x, last->y, last->heading_deg, w->body_r, attrs);
	}
}

/* An arrowhead (tip, back corners, notch) at page point (px, py) pointing along h_deg,
 * size its tip's distance from the point. */
static void start_marker(FILE *f, double px, double py, double h_deg, double size)
{
	static const double shape[4][2] = {
		{ 0.85, 0 }, { -0.45, 0.4 }, { -0.15, 0 }, { -0.45, -0.4 }
	};
	double c = cos(h_deg * GEOM_DEG), s = sin(h_deg * GEOM_DEG);
	fprintf(f, "<polygon fill=\"" C_TRAJ "\" points=\"");
	for (int i = 0; i < 4; i++) {
		double x = shape[i][0] * size, y = shape[i][1] * size;
		fprintf(f, "%s%.1f,%.1f", i ? " " : "", px + x * c - y * s, py - (x * s + y * c));
	}
	fprintf(f, "\"/>\n");
}

/* A cross at page point (px, py) inside a dashed circle of tol_px. */
static void goal_marker(FILE *f, double px, double py, double tol_px)
{
	if (tol_px > 0.0)
		fprintf(f,
		        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"" C_GOAL
		        "\" fill-opacity=\"0.08\" stroke=\"" C_GOAL "\" stroke-dasharray=\"4 3\"/>\n",
		        px, py, tol_px);
	fprintf(f,
	        "<path stroke=\"" C_GOAL "\" stroke-width=\"2.5\" "
	        "d=\"M%.1f,%.1f L%.1f,%.1f M%.1f,%.1f L%.1f,%.1f\"/>\n",
	        px - 6, py - 6, px + 6, py + 6, px - 6, py + 6, px + 6, py - 6);
}

static void draw_markers(const view_t *v, const world_t *w)
{
	fprintf(v->f, "<g id=\"markers\">\n");
	if (w->has_start) {
		robot_outline(v, w->x, w->y, w->heading_deg, w->body_r,
		              "fill=\"none\" stroke=\"" C_TRAJ "\" stroke-width=\"1.5\"");
		start_marker(v->f, X(v, w->x), Y(v, w->y), w->heading_deg, fmax(12.0, w->body_r * v->s));
	}
	if (w->has_goal)
		goal_marker(v->f, X(v, w->goal_x), Y(v, w->goal_y), w->goal_tol * v->s);
	fprintf(v->f, "</g>\n");
}

/* The text of a legend entry whose 20 px swatch starts at (x, y). */
static void legend_label(const view_t *v, double x, double y, const char *text)
{
	fprintf(v->f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">", x + 26, y + 4);
	put_text(v->f, text);
	fprintf(v->f, "</text>\n");
}

static void draw_legend(const view_t *v, const world_t *w, const svg_run_t *run)
{
	double y0 = SVG_HEAD_PX + v->h_px + 18, y1 = y0 + 24, x = SVG_PAD_PX, dx = 150;
	char buf[64];
	fprintf(v->f, "<g id=\"legend\">\n");
	fprintf(v->f,
	        "<rect x=\"%.1f\" y=\"%.1f\" width=\"20\" height=\"10\" fill=\"" C_OBST
	        "\" stroke=\"" C_OBST_S "\"/>\n",
	        x, y0 - 5);
	legend_label(v, x, y0, "obstacle");
	fprintf(v->f,
	        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"" C_TRAJ
	        "\" stroke-width=\"2\"/>\n",
	        x + dx, y0, x + dx + 20, y0);
	legend_label(v, x + dx, y0, "trajectory (centre)");
	fprintf(v->f,
	        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"7\" fill=\"none\" stroke=\"" C_TRAJ
	        "\" stroke-opacity=\"0.45\"/><line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"" C_TRAJ
	        "\" stroke-opacity=\"0.45\"/>\n",
	        x + 2 * dx + 10, y0, x + 2 * dx + 10, y0, x + 2 * dx + 17, y0);
	snprintf(buf, sizeof buf, "robot every %g s",
	         run && run->outline_every_s > 0.0 ? run->outline_every_s : 1.0);
	legend_label(v, x + 2 * dx, y0, buf);
	fprintf(v->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.5\" fill=\"" C_HIT "\"/>\n",
	        x + 3 * dx + 10, y0);
	legend_label(v, x + 3 * dx, y0, "sonar hits");

	fprintf(v->f,
	        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"" C_PATH
	        "\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>\n",
	        x, y1, x + 20, y1);
	legend_label(v, x, y1, "shortest path");
	start_marker(v->f, x + dx + 4, y1, 0.0, 12.0);
	legend_label(v, x + dx, y1, "start");
	goal_marker(v->f, x + 2 * dx + 10, y1, 8.0);
	snprintf(buf, sizeof buf, "goal, tolerance %g cm", w->has_goal ? w->goal_tol : 0.0);
	legend_label(v, x + 2 * dx, y1, buf);
	if (w->n_movers > 0) {
		fprintf(v->f,
		        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"" C_MOVER
		        "\" fill-opacity=\"0.55\" "
		        "stroke=\"" C_MOVER "\"/>\n",
		        x + 3 * dx + 10, y1);
		legend_label(v, x + 3 * dx, y1, "mover at the end, its track");
	}

	/* Scale bar at the right. */
	double len = nice_step(v->s, 60.0), bar = len * v->s;
	double bx = v->width - SVG_PAD_PX - bar, by = y1 + 2;
	fprintf(v->f,
	        "<path stroke=\"#000\" stroke-width=\"1.5\" fill=\"none\" "
	        "d=\"M%.1f,%.1f L%.1f,%.1f M%.1f,%.1f L%.1f,%.1f M%.1f,%.1f L%.1f,%.1f\"/>\n",
	        bx, by, bx + bar, by, bx, by - 5, bx, by + 5, bx + bar, by - 5, bx + bar, by + 5);
	fprintf(v->f,
	        "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\">%g cm</text>\n",
	        bx + bar / 2, by - 8, len);
	fprintf(v->f, "</g>\n");
}

int svg_write(FILE *f, const world_t *w, const svg_run_t *run)
{
	view_t v;
	memset(&v, 0, sizeof v);
	v.f = f;
	layout(&v, w, run);
	fprintf(f,
	        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
	        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%.0f\" height=\"%.0f\" "
	        "viewBox=\"0 0 %.0f %.0f\" font-family=\"Helvetica, Arial, sans-serif\">\n",
	        ceil(v.width), ceil(v.height), ceil(v.width), ceil(v.height));
	fprintf(f, "<title>");
	put_text(f, run && run->title ? run->title : w->name);
	fprintf(f, "</title>\n");
	fprintf(f, "<rect width=\"100%%\" height=\"100%%\" fill=\"#fff\"/>\n");
	fprintf(f, "<text id=\"title\" x=\"%.1f\" y=\"22\" font-size=\"14\" font-weight=\"bold\">",
	        SVG_PAD_PX);
	put_text(f, run && run->title ? run->title : "");
	fprintf(f, "</text>\n<text x=\"%.1f\" y=\"42\" font-size=\"12\" fill=\"#555\">", SVG_PAD_PX);
	put_text(f, w->name);
	if (w->n_movers > 0)
		fprintf(f, " (%d obstacles, %d mover%s; x right, y up, cm)</text>\n", w->n_obstacles,
		        w->n_movers, w->n_movers == 1 ? "" : "s");
	else
		fprintf(f, " (%d obstacles; x right, y up, cm)</text>\n", w->n_obstacles);

	draw_grid(&v);
	draw_obstacles(&v, w);
	draw_movers(&v, w, end_time(run));
	if (run)
		draw_run(&v, w, run);
	draw_markers(&v, w);
	draw_legend(&v, w, run);
	fprintf(f, "</svg>\n");
	return ferror(f) ? -1 : 0;
}

int svg_save(const char *path, const world_t *w, const svg_run_t *run)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return -1;
	int rc = svg_write(f, w, run);
	if (fclose(f) != 0)
		rc = -1;
	return rc;
}
