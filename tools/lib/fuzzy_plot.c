/*
 * fuzzy_plot: SVG pictures of a controller. The membership functions of each variable (the
 * paper's figures 1-1 to 1-3), and the control surface out(in0, in1) for each side σ as a
 * heat map in bands of the output, with contour lines and the rule grid (the cores of the
 * inputs' terms). The surface is the engine's own (fzm_eval), so the picture shows what the
 * robot computes. Deterministic output: the same tables give the same bytes.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzzy_plot.h"

#define PANEL_W  520
#define PANEL_H  150
#define MARGIN_L 60
#define MARGIN_R 120
#define MARGIN_T 34
#define MARGIN_B 40
#define MAP_W    520
#define MAP_H    300
#define GRID_X   208 /* surface cells along in0 */
#define GRID_Y   180 /* along in1 */

static const char *const palette[] = {
	/* term colours */
	"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
};

/* The x range drawn for a variable: its range, but an input's long flat tail (one term at 1
 * from its last breakpoint on) is cut to a quarter beyond that breakpoint. */
static double x_high(const fzm_var_t *v, int input)
{
	if (!input)
		return v->max;
	double last = v->min;
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		double p[4] = { t->a, t->b, t->c, t->d };
		for (int k = 0; k < 4; k++)
			if (p[k] < v->max && p[k] > last)
				last = p[k];
	}
	double hi = last + (last - v->min) / 4;
	return hi < v->max ? hi : v->max;
}

/* A round step for about n ticks over span. */
static double tick_step(double span, int n)
{
	double raw = span / n, p = pow(10, floor(log10(raw)));
	double m = raw / p;
	return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

static void axis_x(FILE *out, double x0, double y0, double w, double lo, double hi,
                   const char *label)
{
	fprintf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\"/>\n", x0,
	        y0, x0 + w, y0);
	double step = tick_step(hi - lo, 8);
	for (double t = ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
		double x = x0 + (t - lo) / (hi - lo) * w;
		fprintf(out,
		        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\"/>"
		        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
		        x, y0, x, y0 + 4, x, y0 + 16, fabs(t) < step * 1e-9 ? 0.0 : t);
	}
	fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n", x0 + w / 2,
	        y0 + 32, label);
}

static void membership_panel(FILE *out, const fzm_var_t *v, int input, const char *caption,
                             double top)
{
	double x0 = MARGIN_L, y0 = top + MARGIN_T + PANEL_H, lo = v->min, hi = x_high(v, input);
	fprintf(out, "<text x=\"%d\" y=\"%.1f\" font-weight=\"bold\">%s</text>\n", MARGIN_L, top + 20,
	        caption);
	fprintf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\"/>\n", x0,
	        y0, x0, y0 - PANEL_H);
	for (int k = 0; k <= 4; k++) {
		double y = y0 - k / 4.0 * PANEL_H;
		fprintf(out,
		        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
		        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
		        x0, y, x0 + PANEL_W, y, x0 - 6, y + 4, k / 4.0);
	}
	fprintf(out,
	        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" transform=\"rotate(-90 %.1f %.1f)\">μ</text>\n",
	        x0 - 40, y0 - PANEL_H / 2, x0 - 40, y0 - PANEL_H / 2);
	axis_x(out, x0, y0, PANEL_W, lo, hi, v->name);
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		double px[4] = { t->a, t->b, t->c, t->d }, py[4] = { 0, 1, 1, 0 };
		if (t->a == t->b && t->a == v->min)
			py[0] = 1; /* a shoulder from the start */
		if (t->c == t->d && t->d == v->max)
			py[3] = 1;
		fprintf(out, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"",
		        palette[i % 8]);
		for (int k = 0; k < 4; k++) {
			double x = px[k] > hi ? hi : px[k];
			double y = py[k];
			if (px[k] > hi && k > 0 && px[k - 1] < hi) /* cut where the picture ends */
				y = py[k - 1] + (py[k] - py[k - 1]) * (hi - px[k - 1]) / (px[k] - px[k - 1]);
			fprintf(out, "%.1f,%.1f ", x0 + (x - lo) / (hi - lo) * PANEL_W, y0 - y * PANEL_H);
			if (px[k] > hi)
				break;
		}
		fprintf(out, "\"/>\n");
		double mid = (t->b + t->c) / 2;
		if (mid > hi)
			mid = (t->b + hi) / 2;
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" fill=\"%s\">%s</text>\n",
		        x0 + (mid - lo) / (hi - lo) * PANEL_W, y0 - PANEL_H - 4, palette[i % 8], t->name);
	}
	if (hi < v->max)
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\">to %g: as at %g</text>\n", x0 + PANEL_W + 8,
		        y0 + 4, v->max, hi);
}

/* A diverging colour for t in -1..1: blues below 0, white at 0, reds above. */
static void band_colour(double t, char buf[8])
{
	static const unsigned char anchor[9][3] = {
		{ 5, 48, 97 },     { 33, 102, 172 }, { 67, 147, 195 }, { 146, 197, 222 }, { 247, 247, 247 },
		{ 244, 165, 130 }, { 214, 96, 77 },  { 178, 24, 43 },  { 103, 0, 31 },
	};
	double a = (t > 1 ? 1 : t < -1 ? -1 : t) * 4 + 4;
	int i = a >= 8 ? 7 : (int)a;
	double f = a - i;
	int c[3];
	for (int k = 0; k < 3; k++)
		c[k] = (int)lround(anchor[i][k] + f * (anchor[i + 1][k] - anchor[i][k]));
	snprintf(buf, 8, "#%02x%02x%02x", c[0], c[1], c[2]);
}

/* Marching squares: segments of the contour at level c over a grid z[GRID_Y+1][GRID_X+1]. */
static void contour(FILE *out, double (*z)[GRID_X + 1], double c, double x0, double y0, double cw,
                    double ch)
{
	fprintf(out, "<path fill=\"none\" stroke=\"#333\" stroke-width=\"0.6\" d=\"");
	for (int j = 0; j < GRID_Y; j++)
		for (int i = 0; i < GRID_X; i++) {
			double v[4] = { z[j][i], z[j][i + 1], z[j + 1][i + 1], z[j + 1][i] };
			double px[4] = { i, i + 1, i + 1, i }, py[4] = { j, j, j + 1, j + 1 };
			double sx[4], sy[4];
			int n = 0;
			for (int e = 0; e < 4 && n < 4; e++) {
				double a = v[e], b = v[(e + 1) % 4];
				if ((a < c) == (b < c))
					continue;
				double f = (c - a) / (b - a);
				sx[n] = px[e] + f * (px[(e + 1) % 4] - px[e]);
				sy[n] = py[e] + f * (py[(e + 1) % 4] - py[e]);
				n++;
			}
			for (int k = 0; k + 1 < n; k += 2)
				fprintf(out, "M%.1f %.1fL%.1f %.1f", x0 + sx[k] * cw, y0 - sy[k] * ch,
				        x0 + sx[k + 1] * cw, y0 - sy[k + 1] * ch);
		}
	fprintf(out, "\"/>\n");
}

/* Where the control surface is drawn and how its values map to bands. */
typedef struct {
	const fzm_var_t *vx, *vy;      /* the inputs along x and y */
	double xlo, xhi, ylo, yhi;     /* their ranges drawn */
	double centre, span, band;     /* the output's middle band edge, half range, band width */
	double x0, y0, cell_w, cell_h; /* the map's bottom left corner and a cell's size */
} surface_frame_t;

/* The frame of the surface of m at the panel's top; the bands are a twentieth of the
 * output's span, centred on 0 when the output reaches both sides of it. */
static surface_frame_t surface_frame(const fzm_model_t *m, double top)
{
	surface_frame_t frame;
	frame.vx = &m->in[0];
	frame.vy = &m->in[1];
	frame.xlo = frame.vx->min;
	frame.xhi = x_high(frame.vx, 1);
	frame.ylo = frame.vy->min;
	frame.yhi = frame.vy->max;
	double olo = m->out.min, ohi = m->out.max;
	frame.span = fabs(olo) > fabs(ohi) ? fabs(olo) : fabs(ohi);
	frame.centre = m->side_rule || (olo < 0 && ohi > 0) ? 0 : (olo + ohi) / 2;
	if (frame.centre != 0)
		frame.span = (ohi - olo) / 2;
	frame.band = tick_step(2 * frame.span, 20);
	frame.x0 = MARGIN_L;
	frame.y0 = top + MARGIN_T + MAP_H;
	frame.cell_w = (double)MAP_W / GRID_X;
	frame.cell_h = (double)MAP_H / GRID_Y;
	return frame;
}

/* The engine's output on the grid's corners (the centre where nothing fires). */
static void sample_surface(const fzm_model_t *m, const fzm_tables_t *t, int side,
                           const surface_frame_t *frame, double (*z)[GRID_X + 1])
{
	for (int j = 0; j <= GRID_Y; j++)
		for (int i = 0; i <= GRID_X; i++) {
			fuzzy_result_t r;
			double v = fzm_eval(t, m, frame->xlo + (frame->xhi - frame->xlo) * i / GRID_X,
			                    frame->ylo + (frame->yhi - frame->ylo) * j / GRID_Y, side, &r);
			z[j][i] = isnan(v) ? frame->centre : v;
		}
}

/* The heat map: runs of one band along each row, one rectangle a run. */
static void draw_bands(FILE *out, double (*z)[GRID_X + 1], const surface_frame_t *frame)
{
	fprintf(out, "<g shape-rendering=\"crispEdges\">\n");
	for (int j = 0; j < GRID_Y; j++) {
		int i = 0;
		while (i < GRID_X) {
			double cell_mean = (z[j][i] + z[j][i + 1] + z[j + 1][i] + z[j + 1][i + 1]) / 4;
			long band_no = lround(floor((cell_mean - frame->centre) / frame->band));
			int k = i + 1;
			for (; k < GRID_X; k++) {
				double next_mean = (z[j][k] + z[j][k + 1] + z[j + 1][k] + z[j + 1][k + 1]) / 4;
				if (lround(floor((next_mean - frame->centre) / frame->band)) != band_no)
					break;
			}
			char colour[8];
			band_colour(((double)band_no + 0.5) * frame->band / frame->span, colour);
			fprintf(out,
			        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"/>\n",
			        frame->x0 + i * frame->cell_w, frame->y0 - (j + 1) * frame->cell_h,
			        (k - i) * frame->cell_w + 0.5, frame->cell_h + 0.5, colour);
			i = k;
		}
	}
	fprintf(out, "</g>\n");
}

/* The rule grid: the inputs' term cores, dashed, named. */
static void draw_rule_grid(FILE *out, const surface_frame_t *frame)
{
	for (int i = 0; i < frame->vx->n_terms; i++) {
		const fzm_term_t *term = &frame->vx->terms[i];
		double mid = (term->b + term->c) / 2;
		if (mid > frame->xhi)
			mid = (term->b + frame->xhi) / 2;
		double x = frame->x0 + (mid - frame->xlo) / (frame->xhi - frame->xlo) * MAP_W;
		fprintf(out,
		        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" "
		        "stroke-dasharray=\"4 3\" stroke-width=\"0.8\"/><text x=\"%.1f\" y=\"%.1f\" "
		        "text-anchor=\"middle\">%s</text>\n",
		        x, frame->y0, x, frame->y0 - MAP_H, x, frame->y0 - MAP_H - 4, term->name);
	}
	for (int j = 0; j < frame->vy->n_terms; j++) {
		const fzm_term_t *term = &frame->vy->terms[j];
		double y = frame->y0 -
		           ((term->b + term->c) / 2 - frame->ylo) / (frame->yhi - frame->ylo) * MAP_H;
		fprintf(out,
		        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" "
		        "stroke-dasharray=\"4 3\" stroke-width=\"0.8\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
		        frame->x0, y, frame->x0 + MAP_W, y, frame->x0 + MAP_W + 4, y + 4, term->name);
	}
}

/* The map's frame and both axes, with the note where the x axis is cut short. */
static void draw_surface_axes(FILE *out, const surface_frame_t *frame)
{
	double x0 = frame->x0, y0 = frame->y0;
	fprintf(out,
	        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#000\"/>\n",
	        x0, y0 - MAP_H, MAP_W, MAP_H);
	axis_x(out, x0, y0, MAP_W, frame->xlo, frame->xhi, frame->vx->name);
	if (frame->xhi < frame->vx->max)
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%s to %g: as at %g</text>\n",
		        x0 + MAP_W, y0 + 32, frame->vx->name, frame->vx->max, frame->xhi);
	double step = tick_step(frame->yhi - frame->ylo, 6);
	for (double v = ceil(frame->ylo / step) * step; v <= frame->yhi + step * 1e-9; v += step) {
		double y = y0 - (v - frame->ylo) / (frame->yhi - frame->ylo) * MAP_H;
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n", x0 - 6, y + 4,
		        fabs(v) < step * 1e-9 ? 0.0 : v);
	}
	fprintf(out,
	        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" transform=\"rotate(-90 %.1f %.1f)\">%s</text>\n",
	        x0 - 44, y0 - MAP_H / 2, x0 - 44, y0 - MAP_H / 2, frame->vy->name);
}

/* Legend: the bands' colours with their values. */
static void draw_legend(FILE *out, const surface_frame_t *frame, const char *out_name)
{
	double legend_x = frame->x0 + MAP_W + 60, y0 = frame->y0;
	int n_bands = (int)lround(2 * frame->span / frame->band);
	double band_h = (double)MAP_H / n_bands;
	for (int band_no = 0; band_no < n_bands; band_no++) {
		char colour[8];
		double band_lo = frame->centre - frame->span + band_no * frame->band;
		band_colour((band_lo + frame->band / 2 - frame->centre) / frame->span, colour);
		fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"%.1f\" fill=\"%s\"/>\n",
		        legend_x, y0 - (band_no + 1) * band_h, band_h + 0.5, colour);
		if (band_no % 2 == 0)
			fprintf(out, "<text x=\"%.1f\" y=\"%.1f\">%g</text>\n", legend_x + 18,
			        y0 - band_no * band_h + 4, fabs(band_lo) < frame->band * 1e-9 ? 0.0 : band_lo);
	}
	fprintf(out, "<text x=\"%.1f\" y=\"%.1f\">%g</text>\n", legend_x + 18,
	        y0 - n_bands * band_h + 4, frame->centre + frame->span);
	fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n", legend_x + 10,
	        y0 - MAP_H - 8, out_name);
}

static void surface(FILE *out, const fzm_model_t *m, const fzm_tables_t *t, int side, double top)
{
	static double z[GRID_Y + 1][GRID_X + 1];
	surface_frame_t frame = surface_frame(m, top);
	sample_surface(m, t, side, &frame, z);
	fprintf(out,
	        "<text x=\"%d\" y=\"%.1f\" font-weight=\"bold\">Control surface %s(%s, %s)%s</text>\n",
	        MARGIN_L, top + 14, m->out.name, frame.vx->name, frame.vy->name,
	        !m->side_rule          ? ""
	        : side == FUZZY_SIDE_L ? ", side σ = L"
	                               : ", side σ = R");
	draw_bands(out, z, &frame);
	for (double level = frame.centre - frame.span + frame.band;
	     level < frame.centre + frame.span - frame.band / 2; level += frame.band)
		contour(out, z, level, frame.x0, frame.y0, frame.cell_w, frame.cell_h);
	draw_rule_grid(out, &frame);
	draw_surface_axes(out, &frame);
	draw_legend(out, &frame, m->out.name);
}

int fzm_plot_svg(const fzm_model_t *m, const fzm_tables_t *t, int parts, FILE *out)
{
	int n_panels = (parts & FZM_PLOT_MEMBERSHIP) ? 3 : 0;
	int n_maps = (parts & FZM_PLOT_SURFACE) ? (m->side_rule ? 2 : 1) : 0;
	double panel = MARGIN_T + PANEL_H + MARGIN_B + 10, map = MARGIN_T + MAP_H + MARGIN_B + 10;
	double height = n_panels * panel + n_maps * map + 10;
	int width = MARGIN_L + MAP_W + MARGIN_R + 40;
	fprintf(out,
	        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%.0f\" "
	        "viewBox=\"0 0 %d %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n",
	        width, height, width, height);
	fprintf(out, "<rect width=\"100%%\" height=\"100%%\" fill=\"#fff\"/>\n");
	double top = 0;
	if (parts & FZM_PLOT_MEMBERSHIP) {
		const char *cap[3] = { "Input 1: ", "Input 2: ", "Output: " };
		const fzm_var_t *vars[3] = { &m->in[0], &m->in[1], &m->out };
		for (int v = 0; v < 3; v++) {
			char caption[160];
			snprintf(caption, sizeof caption, "%s%s", cap[v], vars[v]->name);
			membership_panel(out, vars[v], v < 2, caption, top);
			top += panel;
		}
	}
	if (parts & FZM_PLOT_SURFACE)
		for (int s = 0; s < n_maps; s++) {
			surface(out, m, t, s, top);
			top += map;
		}
	fprintf(out, "</svg>\n");
	return ferror(out) ? -1 : 0;
}
