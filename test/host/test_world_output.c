/* Host tests of robotsim's outputs: the SVG picture (sim/world/svg.c) and the per-step
 * CSV log (sim/world/csv.c, README: the CSV). */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testlib.h"
#include "world/csv.h"
#include "world/path.h"
#include "world/svg.h"
#include "world/world_mover.h"

static world_t w;

/* ---------------------------------------------------------------- a minimal XML check */

/* Well-formed enough for any SVG viewer: one root element, every tag closed in order,
 * attributes quoted, no raw '<' or stray '&' in text or values. Returns NULL or why not. */
static const char *xml_check(const char *s, int *elements)
{
	static char why[128];
	const char *stack[64];
	size_t stack_len[64];
	int depth = 0, roots = 0;
	*elements = 0;
	while (*s) {
		if (*s == '&') {
			static const char *ent[] = { "&amp;", "&lt;", "&gt;", "&quot;", "&apos;" };
			size_t i;
			for (i = 0; i < 5; i++)
				if (strncmp(s, ent[i], strlen(ent[i])) == 0)
					break;
			if (i == 5)
				return "stray '&'";
			s++;
			continue;
		}
		if (*s != '<') {
			s++;
			continue;
		}
		if (strncmp(s, "<?", 2) == 0) {
			s = strstr(s, "?>");
			if (!s)
				return "unterminated <?";
			s += 2;
			continue;
		}
		if (s[1] == '/') {
			const char *name = s + 2;
			size_t n = strcspn(name, ">");
			if (depth == 0)
				return "close tag with nothing open";
			depth--;
			if (n != stack_len[depth] || strncmp(name, stack[depth], n) != 0) {
				snprintf(why, sizeof why, "</%.*s> closes <%.*s>", (int)n, name,
				         (int)stack_len[depth], stack[depth]);
				return why;
			}
			s = name + n + (name[n] == '>');
			continue;
		}
		const char *name = s + 1;
		size_t n = strcspn(name, " \t\n/>");
		if (n == 0)
			return "empty tag name";
		(*elements)++;
		const char *p = name + n;
		for (;;) {
			while (*p == ' ' || *p == '\t' || *p == '\n')
				p++;
			if (*p == '>' || (p[0] == '/' && p[1] == '>'))
				break;
			size_t an = strcspn(p, "=> \t\n");
			if (an == 0 || p[an] != '=' || p[an + 1] != '"')
				return "attribute without a quoted value";
			const char *v = p + an + 2, *end = strchr(v, '"');
			if (!end)
				return "unterminated attribute value";
			for (const char *c = v; c < end; c++)
				if (*c == '<')
					return "'<' in an attribute";
			p = end + 1;
		}
		if (depth == 0)
			roots++;
		if (*p == '/') {
			s = p + 2;
		} else {
			if (depth == 64)
				return "too deep";
			stack[depth] = name;
			stack_len[depth] = n;
			depth++;
			s = p + 1;
		}
	}
	if (depth != 0)
		return "unclosed element";
	if (roots != 1)
		return "not exactly one root element";
	return NULL;
}

static int count(const char *hay, const char *needle)
{
	int n = 0;
	for (const char *p = hay; (p = strstr(p, needle)) != NULL; p += strlen(needle))
		n++;
	return n;
}

/* The text between the first `open` and the next `close` after it, in a static buffer. */
static const char *section(const char *s, const char *open, const char *close)
{
	static char buf[200000];
	const char *a = strstr(s, open);
	if (!a)
		return "";
	const char *b = strstr(a, close);
	size_t n = b ? (size_t)(b - a) : strlen(a);
	if (n >= sizeof buf)
		n = sizeof buf - 1;
	memcpy(buf, a, n);
	buf[n] = '\0';
	return buf;
}

static char *render(const svg_run_t *run)
{
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	if (!f)
		return NULL;
	int rc = svg_write(f, &w, run);
	fclose(f);
	if (rc != 0) {
		free(text);
		return NULL;
	}
	return text;
}

TEST(test_world_svg_draws_a_run)
{
	char err[WORLD_ERR_MAX];
	CHECK_MSG(world_load(&w, "worlds/dead_ahead.world", err, sizeof err) == 0, "%s", err);
	path_result_t p;
	CHECK_EQ(path_shortest(&w, &p), PATH_OK);

	/* 10.5 s at 10 Hz along the line, bending up; one bad pose; hits on the post. */
	static svg_pose_t traj[106];
	for (int i = 0; i < 106; i++) {
		traj[i].t_s = 0.1 * i;
		traj[i].x = 2.5 * i;
		traj[i].y = i > 40 && i < 70 ? 0.04 * (i - 40) * (70 - i) : 0.0;
		traj[i].heading_deg = 0;
	}
	traj[50].x = NAN;
	static geom_vec_t hits[20];
	for (int i = 0; i < 20; i++)
		hits[i] = geom_add(geom_v(150, 0), geom_scale(geom_dir(GEOM_PI * (0.8 + 0.02 * i)), 20));
	hits[7] = geom_v(NAN, 3);
	svg_run_t run = { 0 };
	run.title = "result=collision <&> \"quoted\"";
	run.traj = traj;
	run.n_traj = 106;
	run.hits = hits;
	run.n_hits = 20;
	run.shortest = p.points;
	run.n_shortest = p.n_points;
	run.end = SVG_END_COLLISION;

	char *svg = render(&run);
	CHECK(svg != NULL);
	if (!svg)
		return;
	int elements;
	const char *bad = xml_check(svg, &elements);
	CHECK_MSG(bad == NULL, "not well-formed: %s", bad);
	const char *head =
			"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"";
	CHECK(strncmp(svg, head, strlen(head)) == 0);
	CHECK(strcmp(svg + strlen(svg) - 7, "</svg>\n") == 0);
	CHECK(strstr(svg, "nan") == NULL && strstr(svg, "inf") == NULL);
	/* The title, escaped, on top and as the document's <title>. */
	CHECK_EQ(count(svg, "result=collision &lt;&amp;&gt; &quot;quoted&quot;"), 2);
	/* The trajectory: 105 finite poses, one polyline. */
	const char *tr = section(svg, "<polyline id=\"trajectory\"", "/>");
	CHECK_EQ(count(tr, ","), 105);
	/* Robot outlines at t = 0, 1, ..., 10 s: 11, each a circle and a heading tick. */
	const char *ol = section(svg, "<g id=\"outlines\">", "</g>\n</g>\n<g id=\"hits\"");
	CHECK_EQ(count(ol, "<circle"), 11);
	CHECK_EQ(count(ol, "<line"), 11);
	/* 19 finite hit points. */
	const char *hs = section(svg, "<g id=\"hits\"", "</g>");
	CHECK_EQ(count(hs, "<circle"), 19);
	/* The shortest path, dashed, through the arc's points. */
	const char *sh = section(svg, "<polyline id=\"shortest\"", "/>");
	CHECK(strstr(sh, "stroke-dasharray") != NULL);
	CHECK_EQ(count(sh, ","), p.n_points);
	/* The end pose marked in the collision colour; legend and scale bar. */
	CHECK(strstr(svg, "id=\"end\" fill=\"none\" stroke=\"#d62728\"") != NULL);
	CHECK(strstr(svg, ">robot every 1 s</text>") != NULL);
	CHECK(strstr(svg, ">goal, tolerance 10 cm</text>") != NULL);
	CHECK(strstr(svg, ">shortest path</text>") != NULL);
	CHECK(strstr(svg, ">sonar hits</text>") != NULL);
	CHECK(strstr(svg, " cm</text>") != NULL);
	/* One obstacle: the post. */
	CHECK_EQ(count(section(svg, "<g id=\"obstacles\"", "</g>"), "<circle"), 1);
	printf("  %zu bytes, %d elements\n", strlen(svg), elements);
	free(svg);
	path_free(&p);
}

/* Movers: each one's track, where it was at t = 0 and where it is when the run ends. */
TEST(test_world_svg_draws_movers)
{
	char err[WORLD_ERR_MAX];
	const char *text =
			"start 0 0 0\ngoal 300 0\nmover 10 40 150 -120 150 120\nmover 8 25 60 100 260 100 260 160\n";
	CHECK_MSG(world_parse(&w, "m.world", text, strlen(text), err, sizeof err) == 0, "%s", err);
	static svg_pose_t traj[31];
	for (int i = 0; i <= 30; i++)
		traj[i] = (svg_pose_t){ 0.1 * i, 2.5 * i, 0, 0 };
	svg_run_t run = { 0 };
	run.traj = traj;
	run.n_traj = 31;
	run.end = SVG_END_TIMEOUT;
	char *svg = render(&run);
	CHECK(svg != NULL);
	if (!svg)
		return;
	int elements;
	CHECK_MSG(xml_check(svg, &elements) == NULL, "not well-formed: %s", xml_check(svg, &elements));
	CHECK(strstr(svg, "m.world (0 obstacles, 2 movers;") != NULL);
	CHECK(strstr(svg, ">mover at the end, its track</text>") != NULL);
	CHECK_EQ(count(section(svg, "<polyline id=\"mover0-track\"", "/>"), ","), 2);
	CHECK_EQ(count(section(svg, "<polyline id=\"mover1-track\"", "/>"), ","), 3);
	/* The start's outline is at the world's (0, 0); the scale from the discs' radii. */
	double sx, sy, r_px;
	const char *mk = strstr(svg, "<g id=\"markers\">");
	CHECK(mk && sscanf(strstr(mk, "<circle"), "<circle cx=\"%lf\" cy=\"%lf\"", &sx, &sy) == 2);
	for (int k = 0; k < 2; k++) {
		char id[32];
		snprintf(id, sizeof id, "<circle id=\"mover%d\"", k);
		const char *c = strstr(svg, id);
		double cx, cy;
		CHECK(c &&
		      sscanf(c + strlen(id), " cx=\"%lf\" cy=\"%lf\" r=\"%lf\"", &cx, &cy, &r_px) == 3);
		double s = r_px / w.movers[k].r;
		geom_vec_t at = world_mover_position(&w.movers[k], 3.0);
		CHECK_NEAR(cx, sx + at.x * s, 0.02);
		CHECK_NEAR(cy, sy - at.y * s, 0.02);
	}
	CHECK_EQ(count(section(svg, "<g id=\"movers\">", "</g>"), ">3.0 s</text>"), 2);
	free(svg);
	world_free(&w);
}

TEST(test_world_svg_y_axis_points_up)
{
	world_init(&w, "axes");
	world_set_start(&w, 0, 0, 90);
	world_set_goal(&w, 0, 200, 10);
	static svg_pose_t traj[2] = { { 0, 0, 0, 90 }, { 1, 0, 200, 90 } };
	svg_run_t run = { 0 };
	run.traj = traj;
	run.n_traj = 2;
	char *svg = render(&run);
	CHECK(svg != NULL);
	if (!svg)
		return;
	const char *tr = strstr(section(svg, "<polyline id=\"trajectory\"", "/>"), "points=\"");
	double xa, ya, xb, yb;
	CHECK(tr && sscanf(tr + 8, "%lf,%lf %lf,%lf", &xa, &ya, &xb, &yb) == 4);
	CHECK_NEAR(xa, xb, 1e-9);
	CHECK(yb < ya); /* the goal, at larger y, is higher on the page */
	/* The heading tick of the first outline (90°) points up the page too. */
	const char *ol = strstr(svg, "<g id=\"outlines\">");
	double cx, cy, r, lx1, ly1, lx2, ly2;
	CHECK(ol && sscanf(strstr(ol, "<circle"),
	                   "<circle cx=\"%lf\" cy=\"%lf\" r=\"%lf\"/><line x1=\"%lf\" "
	                   "y1=\"%lf\" x2=\"%lf\" y2=\"%lf\"",
	                   &cx, &cy, &r, &lx1, &ly1, &lx2, &ly2) == 7);
	CHECK_NEAR(lx2, cx, 0.15); /* printed to 0.1 px */
	CHECK_NEAR(ly2, cy - r, 0.15);
	free(svg);
}

TEST(test_world_svg_world_alone_and_errors)
{
	char err[WORLD_ERR_MAX];
	CHECK_MSG(world_load(&w, "worlds/demo.world", err, sizeof err) == 0, "%s", err);
	char *svg = render(NULL);
	CHECK(svg != NULL);
	if (!svg)
		return;
	int elements;
	const char *bad = xml_check(svg, &elements);
	CHECK_MSG(bad == NULL, "%s", bad);
	CHECK_EQ(count(section(svg, "<g id=\"obstacles\"", "</g>"), "<circle"), 8);
	CHECK_EQ(count(section(svg, "<g id=\"obstacles\"", "</g>"), "<polygon"), 4);
	CHECK(strstr(svg, "worlds/demo.world (12 obstacles") != NULL);
	free(svg);
	CHECK(svg_save("/nonexistent/dir/x.svg", &w, NULL) == -1);
	/* The checker itself rejects what it should. */
	CHECK(xml_check("<svg><g></svg></g>", &elements) != NULL);
	CHECK(xml_check("<svg a=b/>", &elements) != NULL);
	CHECK(xml_check("<svg>&</svg>", &elements) != NULL);
	CHECK(xml_check("<svg/><svg/>", &elements) != NULL);
	CHECK(xml_check("<svg><g/></svg>", &elements) == NULL);
}

/* ---------------------------------------------------------------- CSV */

/* The README's CSV columns, written out here independently of csv.h. */
static const char spec_header[] =
		"t_s,x_cm,y_cm,heading_deg,odo_x_cm,odo_y_cm,odo_heading_deg,"
		"true0,true1,true2,true3,true4,sonar0,sonar1,sonar2,sonar3,sonar4,"
		"d_cm,alpha_deg,theta_deg,side,left_cmd,right_cmd";

/* noinline: GCC 12's -Wdangling-pointer mistakes open_memstream's buffer for a local. */
NOINLINE
static char *csv_text(const char *const *extra, int n_extra, const csv_row_t *rows, int n,
                      const double *ex, int *rc)
{
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	csv_writer_t c;
	*rc = csv_begin(&c, f, extra, n_extra);
	for (int i = 0; *rc == 0 && i < n; i++)
		*rc = csv_row(&c, &rows[i], ex ? ex + i * n_extra : NULL);
	if (*rc == 0)
		*rc = csv_close(&c);
	fclose(f);
	return text;
}

TEST(test_world_csv_header_is_exact)
{
	CHECK(strcmp(CSV_HEADER, spec_header) == 0);
	CHECK_EQ(count(CSV_HEADER, ",") + 1, CSV_COLUMNS);
	int rc;
	char *t = csv_text(NULL, 0, NULL, 0, NULL, &rc);
	CHECK_EQ(rc, 0);
	CHECK(t && strcmp(t, "t_s,x_cm,y_cm,heading_deg,odo_x_cm,odo_y_cm,odo_heading_deg,"
	                     "true0,true1,true2,true3,true4,sonar0,sonar1,sonar2,sonar3,sonar4,"
	                     "d_cm,alpha_deg,theta_deg,side,left_cmd,right_cmd\n") == 0);
	free(t);
	static const char *const extra[] = { "clearance_cm", "sigma.raw", "fault-bits" };
	t = csv_text(extra, 3, NULL, 0, NULL, &rc);
	CHECK_EQ(rc, 0);
	char want[512];
	snprintf(want, sizeof want, "%s,clearance_cm,sigma.raw,fault-bits\n", spec_header);
	CHECK(t && strcmp(t, want) == 0);
	free(t);
}

TEST(test_world_csv_rows)
{
	/* Hand layout: each row's fields in the CSV's order, its two sensor arrays together. */
	/* clang-format off */
	csv_row_t rows[2] = {
		{ 1.25, 10, -20.126, 359.999, 10.5, -20, 0.001,
		  { 12.346, NAN, 400, 2, 0 }, { 12, NAN, NAN, 3.5, -0.001 },
		  87.5, -12.25, 33.333, 'L', 180, -255 },
		{ 2.0, 0, 0, 0, 0, 0, 0, { 1, 2, 3, 4, 5 }, { 1, 2, 3, 4, 5 },
		  99, 99, 99, 0, 0.5, 1e-7 },   /* side 0: no collision point, d/α/θ ignored */
	};
	/* clang-format on */
	static const char *const extra[] = { "clear" };
	double ex[2] = { 3.25, NAN };
	int rc;
	char *t = csv_text(extra, 1, rows, 2, ex, &rc);
	CHECK_EQ(rc, 0);
	if (!t)
		return;
	const char *body = strchr(t, '\n');
	CHECK(body != NULL);
	if (!body) {
		free(t);
		return;
	}
	body++;
	const char *want =
			"1.250,10.00,-20.13,360.00,10.50,-20.00,0.00,12.35,,400.00,2.00,0.00,12.00,,,3.50,0.00,"
			"87.50,-12.25,33.33,L,180,-255,3.25\n"
			"2.000,0.00,0.00,0.00,0.00,0.00,0.00,1.00,2.00,3.00,4.00,5.00,1.00,2.00,3.00,4.00,5.00,"
			",,,,0.5,1e-07,\n";
	CHECK_MSG(strcmp(body, want) == 0, "got:\n%s", body);
	/* Every line has the same number of fields: the 23 columns and one extra. */
	for (const char *line = t; *line;) {
		const char *nl = strchr(line, '\n');
		int commas = 0;
		for (const char *c = line; c < nl; c++)
			commas += *c == ',';
		CHECK_EQ(commas + 1, CSV_COLUMNS + 1);
		line = nl + 1;
	}
	free(t);
}

TEST(test_world_csv_refuses_bad_use)
{
	csv_writer_t c;
	static const char *const bad1[] = { "has,comma" };
	static const char *const bad2[] = { "" };
	static const char *const bad3[] = { "new\nline" };
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	CHECK(csv_begin(&c, f, bad1, 1) == -1);
	CHECK(csv_begin(&c, f, bad2, 1) == -1);
	CHECK(csv_begin(&c, f, bad3, 1) == -1);
	CHECK(csv_begin(&c, f, NULL, 1) == -1);
	CHECK(csv_begin(&c, f, NULL, -1) == -1);
	CHECK(csv_begin(&c, NULL, NULL, 0) == -1);
	csv_row_t r = { 0 };
	CHECK(csv_row(&c, &r, NULL) == -1); /* not begun */
	CHECK(csv_close(&c) == -1);
	fclose(f);
	CHECK_EQ(len, 0); /* nothing written */
	free(text);
	CHECK(csv_open(&c, "/nonexistent/dir/x.csv", NULL, 0) == -1);

	/* csv_open writes a real file. */
	char path[] = "/tmp/test_world_csv_XXXXXX";
	int fd = mkstemp(path);
	CHECK(fd >= 0);
	if (fd < 0)
		return;
	close(fd);
	CHECK(csv_open(&c, path, NULL, 0) == 0);
	CHECK(csv_row(&c, &r, NULL) == 0);
	CHECK(csv_close(&c) == 0);
	FILE *in = fopen(path, "r");
	char line[512];
	CHECK(in && fgets(line, sizeof line, in) &&
	      strncmp(line, spec_header, strlen(spec_header)) == 0);
	CHECK(in && fgets(line, sizeof line, in) && strncmp(line, "0.000,0.00,", 11) == 0);
	if (in)
		fclose(in);
	unlink(path);
}

TEST(test_world_csv_text_extras)
{
	/* Names and hex masks as the link shows them; empty for NULL; refused when they would
	 * break the columns. */
	static const char *const names[] = { "state", "fault_mask", "why" };
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	csv_writer_t c;
	CHECK(csv_begin(&c, f, names, 3) == 0);
	csv_row_t r = { 0 };
	r.t_s = 1.5;
	const char *ok[] = { "avoid", "04", "2004" };
	CHECK(csv_row_text(&c, &r, ok) == 0);
	const char *some[] = { "fault", NULL, "0c00" };
	CHECK(csv_row_text(&c, &r, some) == 0);
	const char *comma[] = { "a,b", "00", "0000" };
	const char *nl[] = { "idle", "0\n1", "0000" };
	const char *quote[] = { "\"x\"", "00", "0000" };
	CHECK(csv_row_text(&c, &r, comma) == -1);
	CHECK(csv_row_text(&c, &r, nl) == -1);
	CHECK(csv_row_text(&c, &r, quote) == -1);
	CHECK(csv_close(&c) == 0);
	fclose(f);
	/* Header, then the two good rows and nothing of the refused ones. */
	char *row1 = strchr(text, '\n') + 1, *row2 = strchr(row1, '\n') + 1;
	CHECK(strstr(text, ",state,fault_mask,why\n") != NULL);
	CHECK_MSG(strncmp(row1, "1.500,", 6) == 0 &&
	                  strstr(row1, ",avoid,04,2004\n") == strchr(row1, '\n') - 14,
	          "%s", row1);
	CHECK_MSG(strstr(row2, ",fault,,0c00\n") != NULL, "%s", row2);
	CHECK(strchr(row2, '\n')[1] == '\0');
	free(text);
}
