/*
 * path.c: the tangent visibility graph and Dijkstra of path.h.
 *
 * Nodes are start (0), goal (1) and tangent points, each on one disc at a known angle.
 * Edges are undirected: segments, and arcs that run CCW from their first node to their
 * second along that node's disc. All memory is one graph allocated per call and freed
 * before returning (only the result's polyline outlives it).
 */
#include "world/path.h"

#include "world/world_query.h"

#include <stdlib.h>
#include <string.h>

#define TWO_PI   (2.0 * GEOM_PI)
#define ANG_EPS  1e-9              /* radians of slack on a vertex cone's edges */

typedef struct {
	geom_vec_t c;
	double rho;                    /* radius of the grown boundary */
	int owner;                     /* obstacle index */
	double lo, width;              /* free angles [lo, lo + width]; 2π for a circle */
} disc_t;

typedef struct {
	geom_vec_t p;
	int disc;                      /* -1: start or goal */
	double ang;
} node_t;

typedef struct {
	int a, b;
	double len;
	int arc;                       /* 1: CCW along a's disc from a to b */
} edge_t;

typedef struct {
	const world_t *w;
	double body_r;
	disc_t *disc;
	int n_disc;
	node_t *node;
	int n_node, cap_node;
	edge_t *edge;
	int n_edge, cap_edge;
	int oom;
} graph_t;

const char *path_status_name(path_status_t s)
{
	switch (s) {
	case PATH_OK:
		return "ok";
	case PATH_NONE:
		return "no path";
	case PATH_START_BLOCKED:
		return "start blocked";
	case PATH_GOAL_BLOCKED:
		return "goal blocked";
	case PATH_NO_MEMORY:
		return "out of memory";
	}
	return "?";
}

void path_free(path_result_t *r)
{
	free(r->points);
	r->points = NULL;
	r->n_points = 0;
}

/* ---------------------------------------------------------------- clearance tests */

/* Growth of obstacle o: how far the body's centre must stay from its core shape. */
static double growth(const graph_t *g, const world_obstacle_t *o)
{
	return o->kind == WORLD_CIRCLE ? o->r + g->body_r : g->body_r;
}

static int boxes_apart(const double bb[4], double minx, double miny, double maxx, double maxy,
                       double margin)
{
	return maxx < bb[0] - margin || minx > bb[2] + margin ||
	       maxy < bb[1] - margin || miny > bb[3] + margin;
}

/* Does segment ab keep clear of every grown obstacle? */
static int seg_free(const graph_t *g, geom_vec_t a, geom_vec_t b)
{
	double minx = fmin(a.x, b.x), maxx = fmax(a.x, b.x);
	double miny = fmin(a.y, b.y), maxy = fmax(a.y, b.y);
	for (int i = 0; i < g->w->n_obstacles; i++) {
		const world_obstacle_t *o = &g->w->obs[i];
		if (boxes_apart(o->bb, minx, miny, maxx, maxy, g->body_r))
			continue;
		double d = o->kind == WORLD_CIRCLE
		           ? geom_point_seg_dist(geom_v(o->cx, o->cy), a, b, NULL)
		           : geom_seg_poly_dist(a, b, o->v, o->n);
		if (d < growth(g, o) - PATH_EPS_CM)
			return 0;
	}
	return 1;
}

/* Does the arc keep clear of every grown obstacle but its own disc's? */
static int arc_free(const graph_t *g, const geom_arc_t *arc, int owner)
{
	for (int i = 0; i < g->w->n_obstacles; i++) {
		const world_obstacle_t *o = &g->w->obs[i];
		if (i == owner || boxes_apart(o->bb, arc->c.x - arc->r, arc->c.y - arc->r,
		                              arc->c.x + arc->r, arc->c.y + arc->r, g->body_r))
			continue;
		double d = o->kind == WORLD_CIRCLE
		           ? geom_arc_point_dist(arc, geom_v(o->cx, o->cy))
		           : geom_arc_poly_dist(arc, o->v, o->n);
		if (d < growth(g, o) - PATH_EPS_CM)
			return 0;
	}
	return 1;
}

/* Is angle a on the free part of disc d (a vertex disc's outward cone)? A tangent point
 * outside the cone lies within body_r of its polygon, so the clearance check would refuse
 * it anyway; this test refuses it first, for a tenth of the cost (it halves the planner's
 * time), and keeps each vertex disc's arcs inside its cone. */
static int disc_allows(const disc_t *d, double a)
{
	if (d->width >= TWO_PI)
		return 1;
	double off = geom_wrap_2pi(a - d->lo);
	return off <= d->width + ANG_EPS || off >= TWO_PI - ANG_EPS;
}

/* ---------------------------------------------------------------- graph building */

static int add_node(graph_t *g, geom_vec_t p, int disc, double ang)
{
	if (g->n_node == g->cap_node) {
		int cap = g->cap_node ? 2 * g->cap_node : 1024;
		node_t *n = realloc(g->node, (size_t)cap * sizeof *n);
		if (!n) {
			g->oom = 1;
			return -1;
		}
		g->node = n;
		g->cap_node = cap;
	}
	g->node[g->n_node].p = p;
	g->node[g->n_node].disc = disc;
	g->node[g->n_node].ang = ang;
	return g->n_node++;
}

static void add_edge(graph_t *g, int a, int b, double len, int arc)
{
	if (a < 0 || b < 0)
		return;
	if (g->n_edge == g->cap_edge) {
		int cap = g->cap_edge ? 2 * g->cap_edge : 1024;
		edge_t *e = realloc(g->edge, (size_t)cap * sizeof *e);
		if (!e) {
			g->oom = 1;
			return;
		}
		g->edge = e;
		g->cap_edge = cap;
	}
	g->edge[g->n_edge].a = a;
	g->edge[g->n_edge].b = b;
	g->edge[g->n_edge].len = len;
	g->edge[g->n_edge].arc = arc;
	g->n_edge++;
}

static geom_vec_t on_disc(const disc_t *d, double a)
{
	return geom_add(d->c, geom_scale(geom_dir(a), d->rho));
}

/* A tangent segment between disc i at angle ai and disc j at angle aj, if both ends are on
 * free parts of their discs and the segment is clear. */
static void try_tangent(graph_t *g, int i, double ai, int j, double aj)
{
	const disc_t *di = &g->disc[i], *dj = &g->disc[j];
	if (!disc_allows(di, ai) || !disc_allows(dj, aj))
		return;
	geom_vec_t p = on_disc(di, ai), q = on_disc(dj, aj);
	if (!seg_free(g, p, q))
		return;
	int a = add_node(g, p, i, ai);
	int b = add_node(g, q, j, aj);
	add_edge(g, a, b, geom_dist(p, q), 0);
}

/* The discs: one per circle, one per polygon vertex (with its outward cone). */
static int build_discs(graph_t *g)
{
	const world_t *w = g->w;
	int n = 0;
	for (int i = 0; i < w->n_obstacles; i++)
		n += w->obs[i].kind == WORLD_CIRCLE ? 1 : w->obs[i].n;
	g->disc = malloc((size_t)(n > 0 ? n : 1) * sizeof *g->disc);
	if (!g->disc)
		return -1;
	for (int i = 0; i < w->n_obstacles; i++) {
		const world_obstacle_t *o = &w->obs[i];
		if (o->kind == WORLD_CIRCLE) {
			disc_t *d = &g->disc[g->n_disc++];
			d->c = geom_v(o->cx, o->cy);
			d->rho = o->r + g->body_r;
			d->owner = i;
			d->lo = 0.0;
			d->width = TWO_PI;
			continue;
		}
		for (int k = 0; k < o->n; k++) {
			/* Outward normals of the edges into and out of vertex k (CCW polygon). */
			geom_vec_t ein = geom_sub(o->v[k], o->v[(k + o->n - 1) % o->n]);
			geom_vec_t eout = geom_sub(o->v[(k + 1) % o->n], o->v[k]);
			double a_in = atan2(-ein.x, ein.y), a_out = atan2(-eout.x, eout.y);
			disc_t *d = &g->disc[g->n_disc++];
			d->c = o->v[k];
			d->rho = g->body_r;
			d->owner = i;
			d->lo = a_in;
			d->width = geom_wrap_2pi(a_out - a_in);
		}
	}
	return 0;
}

/* Tangents from point node pn to every disc. */
static void point_tangents(graph_t *g, int pn)
{
	geom_vec_t p = g->node[pn].p;
	for (int i = 0; i < g->n_disc; i++) {
		const disc_t *d = &g->disc[i];
		geom_vec_t w = geom_sub(p, d->c);
		double l = geom_len(w);
		if (l < d->rho - PATH_EPS_CM)
			continue; /* p inside the disc: no tangent (p is clear, so only by rounding) */
		double base = atan2(w.y, w.x), half = acos(fmin(1.0, d->rho / l));
		for (int s = -1; s <= 1; s += 2) {
			double a = base + s * half;
			if (!disc_allows(d, a))
				continue;
			geom_vec_t t = on_disc(d, a);
			if (!seg_free(g, p, t))
				continue;
			add_edge(g, pn, add_node(g, t, i, a), geom_dist(p, t), 0);
			if (half == 0.0)
				break;
		}
	}
}

/* The common tangents of every pair of discs of different obstacles. */
static void disc_tangents(graph_t *g)
{
	for (int i = 0; i < g->n_disc; i++)
		for (int j = i + 1; j < g->n_disc; j++) {
			const disc_t *di = &g->disc[i], *dj = &g->disc[j];
			if (di->owner == dj->owner)
				continue; /* a polygon's own vertex discs: its pushed-out edges, below */
			geom_vec_t dd = geom_sub(dj->c, di->c);
			double l = geom_len(dd), base = atan2(dd.y, dd.x);
			if (l > fabs(di->rho - dj->rho)) {
				/* Outer tangents: the same outward normal at both ends. */
				double phi = acos((di->rho - dj->rho) / l);
				try_tangent(g, i, base + phi, j, base + phi);
				try_tangent(g, i, base - phi, j, base - phi);
			}
			if (l > di->rho + dj->rho) {
				/* Inner tangents: opposite normals. */
				double phi = acos((di->rho + dj->rho) / l);
				try_tangent(g, i, base + phi, j, base + phi + GEOM_PI);
				try_tangent(g, i, base - phi, j, base - phi + GEOM_PI);
			}
		}
}

/* Each polygon's edges, pushed out by the body radius. */
static void polygon_edges(graph_t *g)
{
	int first = 0;
	for (int i = 0; i < g->w->n_obstacles; i++) {
		const world_obstacle_t *o = &g->w->obs[i];
		if (o->kind == WORLD_CIRCLE) {
			first++;
			continue;
		}
		for (int k = 0; k < o->n; k++) {
			int kn = (k + 1) % o->n;
			/* Vertex kn's cone starts at this edge's normal; vertex k's ends there. */
			double a = g->disc[first + kn].lo;
			try_tangent(g, first + k, a, first + kn, a);
		}
		first += o->n;
	}
}

typedef struct {
	int disc;
	double off;
	int node;
} slot_t;

static int slot_cmp(const void *pa, const void *pb)
{
	const slot_t *a = pa, *b = pb;
	if (a->disc != b->disc)
		return a->disc < b->disc ? -1 : 1;
	if (a->off != b->off)
		return a->off < b->off ? -1 : 1;
	return (a->node > b->node) - (a->node < b->node);
}

static void try_arc(graph_t *g, int na, int nb, double sweep)
{
	const node_t *a = &g->node[na];
	const disc_t *d = &g->disc[a->disc];
	if (sweep > 1e-12) {
		geom_arc_t arc = { d->c, d->rho, a->ang, sweep };
		if (!arc_free(g, &arc, d->owner))
			return;
	}
	add_edge(g, na, nb, d->rho * sweep, 1);
}

/* Arcs between neighbouring tangent points on each disc. */
static void disc_arcs(graph_t *g)
{
	int n = g->n_node - 2;
	if (n < 2)
		return;
	slot_t *s = malloc((size_t)n * sizeof *s);
	if (!s) {
		g->oom = 1;
		return;
	}
	for (int i = 0; i < n; i++) {
		const node_t *nd = &g->node[i + 2];
		const disc_t *d = &g->disc[nd->disc];
		double off = geom_wrap_2pi(nd->ang - d->lo);
		if (d->width < TWO_PI && off >= TWO_PI - ANG_EPS)
			off = 0.0; /* just before the cone's start: on it */
		s[i].disc = nd->disc;
		s[i].off = off;
		s[i].node = i + 2;
	}
	qsort(s, (size_t)n, sizeof *s, slot_cmp);
	for (int i = 0; i < n;) {
		int j = i;
		while (j + 1 < n && s[j + 1].disc == s[i].disc)
			j++;
		/* Slots i..j lie on one disc, in CCW order from its cone's start. */
		for (int k = i; k < j; k++)
			try_arc(g, s[k].node, s[k + 1].node, s[k + 1].off - s[k].off);
		if (j > i && g->disc[s[i].disc].width >= TWO_PI)
			try_arc(g, s[j].node, s[i].node, TWO_PI - (s[j].off - s[i].off));
		i = j + 1;
	}
	free(s);
}

/* ---------------------------------------------------------------- search */

typedef struct {
	double d;
	int node;
} heap_item_t;

static void heap_push(heap_item_t *h, int *n, heap_item_t it)
{
	int i = (*n)++;
	while (i > 0) {
		int p = (i - 1) / 2;
		if (h[p].d <= it.d)
			break;
		h[i] = h[p];
		i = p;
	}
	h[i] = it;
}

static heap_item_t heap_pop(heap_item_t *h, int *n)
{
	heap_item_t top = h[0], last = h[--(*n)];
	int i = 0;
	for (;;) {
		int c = 2 * i + 1;
		if (c >= *n)
			break;
		if (c + 1 < *n && h[c + 1].d < h[c].d)
			c++;
		if (last.d <= h[c].d)
			break;
		h[i] = h[c];
		i = c;
	}
	if (*n > 0)
		h[i] = last;
	return top;
}

/* Steps in which an arc edge is drawn (0 for a point or a segment). */
static int arc_steps(const graph_t *g, const edge_t *e)
{
	const disc_t *d = &g->disc[g->node[e->a].disc];
	if (!e->arc || d->rho <= 0.0)
		return 0;
	return (int)ceil(e->len / d->rho / (PATH_ARC_STEP_DEG * GEOM_DEG));
}

/* Appends the drawing points of edge e walked from node `from` (its first point is
 * already out). An arc of n steps of δ is drawn circumscribed: n vertices at the
 * middle angles, at radius ρ / cos(δ/2), so that every piece is tangent to the disc
 * and the polyline never cuts into the grown obstacle. */
static void emit_edge(const graph_t *g, const edge_t *e, int from, geom_vec_t *pts, int *np)
{
	int to = e->a == from ? e->b : e->a;
	int n = arc_steps(g, e);
	if (n > 0) {
		const node_t *a = &g->node[e->a];
		const disc_t *d = &g->disc[a->disc];
		double sweep = e->len / d->rho, step = sweep / n;
		double r = d->rho / cos(0.5 * step);
		for (int k = 0; k < n; k++) {
			double f = (k + 0.5) / n;
			if (from != e->a)
				f = 1.0 - f;
			pts[(*np)++] = geom_add(d->c, geom_scale(geom_dir(a->ang + f * sweep), r));
		}
	}
	pts[(*np)++] = g->node[to].p;
}

static path_status_t search(graph_t *g, path_result_t *out)
{
	int nn = g->n_node, ne = g->n_edge;
	int *deg = calloc((size_t)nn + 1, sizeof *deg);
	int *adj = malloc((size_t)(2 * ne + 1) * sizeof *adj);
	double *dist = malloc((size_t)nn * sizeof *dist);
	int *prev = malloc((size_t)nn * sizeof *prev);
	heap_item_t *heap = malloc((size_t)(2 * ne + 2) * sizeof *heap);
	path_status_t st = PATH_NO_MEMORY;
	if (!deg || !adj || !dist || !prev || !heap)
		goto done;

	/* Compressed adjacency: deg[v]..deg[v+1] index adj, which holds edge numbers. */
	for (int e = 0; e < ne; e++) {
		deg[g->edge[e].a + 1]++;
		deg[g->edge[e].b + 1]++;
	}
	for (int v = 0; v < nn; v++)
		deg[v + 1] += deg[v];
	{
		int *fill = calloc((size_t)nn, sizeof *fill);
		if (!fill)
			goto done;
		for (int e = 0; e < ne; e++) {
			int a = g->edge[e].a, b = g->edge[e].b;
			adj[deg[a] + fill[a]++] = e;
			adj[deg[b] + fill[b]++] = e;
		}
		free(fill);
	}
	for (int v = 0; v < nn; v++) {
		dist[v] = INFINITY;
		prev[v] = -1;
	}
	int hn = 0;
	dist[0] = 0.0;
	heap_push(heap, &hn, (heap_item_t){ 0.0, 0 });
	while (hn > 0) {
		heap_item_t it = heap_pop(heap, &hn);
		if (it.d > dist[it.node])
			continue;
		if (it.node == 1)
			break;
		for (int k = deg[it.node]; k < deg[it.node + 1]; k++) {
			const edge_t *e = &g->edge[adj[k]];
			int to = e->a == it.node ? e->b : e->a;
			double nd = it.d + e->len;
			if (nd < dist[to]) {
				dist[to] = nd;
				prev[to] = adj[k];
				heap_push(heap, &hn, (heap_item_t){ nd, to });
			}
		}
	}
	if (!isfinite(dist[1])) {
		st = PATH_NONE;
		goto done;
	}

	/* Walk back from the goal to count, then forward to emit. */
	int count = 1, hops = 0;
	for (int v = 1; v != 0; hops++) {
		const edge_t *e = &g->edge[prev[v]];
		count += arc_steps(g, e) + 1;
		v = e->a == v ? e->b : e->a;
	}
	int *order = malloc((size_t)(hops > 0 ? hops : 1) * sizeof *order);
	out->points = malloc((size_t)count * sizeof *out->points);
	if (!order || !out->points) {
		free(order);
		path_free(out);
		goto done;
	}
	int h = hops;
	for (int v = 1; v != 0;) {
		order[--h] = prev[v];
		const edge_t *e = &g->edge[prev[v]];
		v = e->a == v ? e->b : e->a;
	}
	int np = 0, at = 0;
	out->points[np++] = g->node[0].p;
	for (int k = 0; k < hops; k++) {
		const edge_t *e = &g->edge[order[k]];
		emit_edge(g, e, at, out->points, &np);
		at = e->a == at ? e->b : e->a;
	}
	free(order);
	out->n_points = np;
	out->length_cm = dist[1];
	st = PATH_OK;
done:
	free(deg);
	free(adj);
	free(dist);
	free(prev);
	free(heap);
	return st;
}

path_status_t path_between(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                           path_result_t *out)
{
	memset(out, 0, sizeof *out);
	out->length_cm = INFINITY;
	/* The clearance tests need a body: a segment through a polygon and one touching it
	 * are both at distance 0 from it. */
	if (!(body_r >= PATH_MIN_BODY_CM))
		body_r = PATH_MIN_BODY_CM;
	if (world_clearance(w, from.x, from.y, body_r, NULL) < -PATH_EPS_CM)
		return out->status = PATH_START_BLOCKED;
	if (world_clearance(w, to.x, to.y, body_r, NULL) < -PATH_EPS_CM)
		return out->status = PATH_GOAL_BLOCKED;

	graph_t g;
	memset(&g, 0, sizeof g);
	g.w = w;
	g.body_r = body_r;
	path_status_t st = PATH_NO_MEMORY;
	if (build_discs(&g) < 0)
		goto done;
	add_node(&g, from, -1, 0.0);
	add_node(&g, to, -1, 0.0);
	if (seg_free(&g, from, to))
		add_edge(&g, 0, 1, geom_dist(from, to), 0);
	point_tangents(&g, 0);
	point_tangents(&g, 1);
	disc_tangents(&g);
	polygon_edges(&g);
	disc_arcs(&g);
	if (g.oom)
		goto done;
	out->n_nodes = g.n_node;
	out->n_edges = g.n_edge;
	st = search(&g, out);
done:
	free(g.disc);
	free(g.node);
	free(g.edge);
	out->status = st;
	if (st != PATH_OK) {
		out->length_cm = INFINITY;
		path_free(out);
	}
	return st;
}

path_status_t path_shortest(const world_t *w, path_result_t *out)
{
	return path_between(w, geom_v(w->x, w->y), geom_v(w->goal_x, w->goal_y), w->body_r, out);
}
