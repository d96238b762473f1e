/*
 * path.c: the tangent visibility graph and Dijkstra of path.h.
 *
 * Nodes are start (0), goal (1) and tangent points, each on one disc at a known angle.
 * Edges are undirected: segments, and arcs that run CCW from their first node to their
 * second along that node's disc. All memory is one graph allocated per call and freed
 * before returning (only the result's polyline outlives it).
 */
#include "world/path.h"

#include "world/path_grid.h"
#include "world/world_index.h"
#include "world/world_query.h"

#include <stdlib.h>
#include <string.h>

#define TWO_PI  (2.0 * GEOM_PI)
#define ANG_EPS 1e-9 /* radians of slack on a vertex cone's edges */

typedef struct {
	geom_vec_t c;
	double rho;       /* radius of the grown boundary */
	int owner;        /* obstacle index */
	double lo, width; /* free angles [lo, lo + width]; 2π for a circle */
} disc_t;

typedef struct {
	geom_vec_t p;
	int disc; /* -1: start or goal */
	double ang;
} node_t;

typedef struct {
	int a, b;
	double len;
	int arc; /* 1: CCW along a's disc from a to b */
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
	int *hops; /* after search(): the path's edges, start to goal */
	int n_hops;
	double length;
	/* may be NULL: a grid of w's own obstacles whose INSIDE cells no free segment crosses (a
	 * quick refusal) */
	const path_grid_t *blocked;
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

const char *path_method_name(path_method_t m)
{
	switch (m) {
	case PATH_METHOD_AUTO:
		return "auto";
	case PATH_METHOD_EXACT:
		return "exact";
	case PATH_METHOD_CORRIDOR:
		return "corridor";
	case PATH_METHOD_GRID:
		return "grid";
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

typedef struct {
	const graph_t *g;
	geom_vec_t a, b;       /* a segment, or */
	const geom_arc_t *arc; /* an arc (then owner is its disc's obstacle) */
	int owner;
} clear_ctx_t;

/* Stops the enumeration at the first candidate that comes closer than its growth. */
static int visit_blocks(void *ctx, int i)
{
	const clear_ctx_t *c = ctx;
	const world_obstacle_t *o = &c->g->w->obs[i];
	double d;
	if (c->arc) {
		if (i == c->owner)
			return 0;
		d = o->kind == WORLD_CIRCLE ? geom_arc_point_dist(c->arc, geom_v(o->cx, o->cy))
		                            : geom_arc_poly_dist(c->arc, o->v, o->n);
	} else {
		/* Squared distances, without hypot(): the most frequent test of a big plan. */
		double lim = growth(c->g, o) - PATH_EPS_CM;
		if (o->kind == WORLD_CIRCLE) {
			geom_vec_t e = geom_sub(c->b, c->a), p = geom_sub(geom_v(o->cx, o->cy), c->a);
			double ee = geom_dot(e, e), t = ee > 0.0 ? geom_dot(p, e) / ee : 0.0;
			t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
			geom_vec_t q = geom_sub(p, geom_scale(e, t));
			return lim > 0.0 && geom_dot(q, q) < lim * lim;
		}
		return geom_seg_poly_closer(c->a, c->b, o->v, o->n, lim);
	}
	return d < growth(c->g, o) - PATH_EPS_CM;
}

/* Does segment ab keep clear of every grown obstacle? */
static int seg_free(const graph_t *g, geom_vec_t a, geom_vec_t b)
{
	clear_ctx_t c = { g, a, b, NULL, -1 };
	world_region_t r = world_region_segment(a, b, g->body_r);
	return !world_near(g->w, &r, visit_blocks, &c);
}

/* Does the arc keep clear of every grown obstacle but its own disc's? */
static int arc_free(const graph_t *g, const geom_arc_t *arc, int owner)
{
	clear_ctx_t c = { g, arc->c, arc->c, arc, owner };
	world_region_t r = world_region_around(arc->c.x, arc->c.y, arc->r + g->body_r);
	return !world_near(g->w, &r, visit_blocks, &c);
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

/* A tangent segment leaving disc i at angle ai and meeting disc j at the same angle (an
 * outer tangent, or a pushed-out edge) or the opposite one (an inner tangent), if both ends
 * are on free parts of their discs and the segment is clear. */
static void try_tangent(graph_t *g, int i, int j, double ai, int opposite)
{
	const disc_t *di = &g->disc[i], *dj = &g->disc[j];
	double aj = opposite ? ai + GEOM_PI : ai;
	if (!disc_allows(di, ai) || !disc_allows(dj, aj))
		return;
	geom_vec_t u = geom_dir(ai);
	geom_vec_t p = geom_add(di->c, geom_scale(u, di->rho));
	geom_vec_t q = geom_add(dj->c, geom_scale(u, opposite ? -dj->rho : dj->rho));
	if (g->blocked && !path_grid_visible(g->blocked, PATH_CELL_INSIDE, p, q))
		return;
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
			double l = sqrt(geom_dot(dd, dd)), base = atan2(dd.y, dd.x);
			if (l > fabs(di->rho - dj->rho)) {
				/* Outer tangents: the same outward normal at both ends. */
				double phi = acos((di->rho - dj->rho) / l);
				try_tangent(g, i, j, base + phi, 0);
				try_tangent(g, i, j, base - phi, 0);
			}
			if (l > di->rho + dj->rho) {
				/* Inner tangents: opposite normals. */
				double phi = acos((di->rho + dj->rho) / l);
				try_tangent(g, i, j, base + phi, 1);
				try_tangent(g, i, j, base - phi, 1);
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
			try_tangent(g, first + k, first + kn, a, 0);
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

/* Compressed adjacency of g's nodes: deg[v]..deg[v+1] index adj, which holds edge numbers
 * (deg zeroed, nn + 1 entries; adj 2 * ne). 0, or -1 out of memory. */
static int build_adjacency(const graph_t *g, int *deg, int *adj)
{
	int n_nodes = g->n_node, n_edges = g->n_edge;
	for (int e = 0; e < n_edges; e++) {
		deg[g->edge[e].a + 1]++;
		deg[g->edge[e].b + 1]++;
	}
	for (int v = 0; v < n_nodes; v++)
		deg[v + 1] += deg[v];
	int *fill = calloc((size_t)n_nodes, sizeof *fill);
	if (!fill)
		return -1;
	for (int e = 0; e < n_edges; e++) {
		int a = g->edge[e].a, b = g->edge[e].b;
		adj[deg[a] + fill[a]++] = e;
		adj[deg[b] + fill[b]++] = e;
	}
	free(fill);
	return 0;
}

/* Dijkstra's distances from node 0 until node 1 is settled: dist[v] and prev[v] (the edge
 * it was reached by, -1: none); heap holds 2 * ne + 2 items. */
static void shortest_distances(const graph_t *g, const int *deg, const int *adj, double *dist,
                               int *prev, heap_item_t *heap)
{
	for (int v = 0; v < g->n_node; v++) {
		dist[v] = INFINITY;
		prev[v] = -1;
	}
	int heap_n = 0;
	dist[0] = 0.0;
	heap_push(heap, &heap_n, (heap_item_t){ 0.0, 0 });
	while (heap_n > 0) {
		heap_item_t top = heap_pop(heap, &heap_n);
		if (top.d > dist[top.node])
			continue;
		if (top.node == 1)
			break;
		for (int k = deg[top.node]; k < deg[top.node + 1]; k++) {
			const edge_t *e = &g->edge[adj[k]];
			int to = e->a == top.node ? e->b : e->a;
			double next_dist = top.d + e->len;
			if (next_dist < dist[to]) {
				dist[to] = next_dist;
				prev[to] = adj[k];
				heap_push(heap, &heap_n, (heap_item_t){ next_dist, to });
			}
		}
	}
}

/* The path's edges into g->hops, start to goal, walked back from the goal through prev. */
static path_status_t record_hops(graph_t *g, const int *prev, double length)
{
	int hops = 0;
	for (int v = 1; v != 0; hops++) {
		const edge_t *e = &g->edge[prev[v]];
		v = e->a == v ? e->b : e->a;
	}
	g->hops = malloc((size_t)(hops > 0 ? hops : 1) * sizeof *g->hops);
	if (!g->hops)
		return PATH_NO_MEMORY;
	int slot = hops;
	for (int v = 1; v != 0;) {
		g->hops[--slot] = prev[v];
		const edge_t *e = &g->edge[prev[v]];
		v = e->a == v ? e->b : e->a;
	}
	g->n_hops = hops;
	g->length = length;
	return PATH_OK;
}

/* Dijkstra from node 0 (start) to node 1 (goal); on PATH_OK g->hops and g->length hold the
 * path. */
static path_status_t search(graph_t *g)
{
	int n_nodes = g->n_node, n_edges = g->n_edge;
	int *deg = calloc((size_t)n_nodes + 1, sizeof *deg);
	int *adj = malloc((size_t)(2 * n_edges + 1) * sizeof *adj);
	double *dist = malloc((size_t)n_nodes * sizeof *dist);
	int *prev = malloc((size_t)n_nodes * sizeof *prev);
	heap_item_t *heap = malloc((size_t)(2 * n_edges + 2) * sizeof *heap);
	path_status_t status = PATH_NO_MEMORY;
	if (deg && adj && dist && prev && heap && build_adjacency(g, deg, adj) == 0) {
		shortest_distances(g, deg, adj, dist, prev, heap);
		status = isfinite(dist[1]) ? record_hops(g, prev, dist[1]) : PATH_NONE;
	}
	free(deg);
	free(adj);
	free(dist);
	free(prev);
	free(heap);
	return status;
}

/* The drawing polyline of the path search() found, into out. */
static path_status_t emit_path(const graph_t *g, path_result_t *out)
{
	int count = 1;
	for (int k = 0; k < g->n_hops; k++)
		count += arc_steps(g, &g->edge[g->hops[k]]) + 1;
	out->points = malloc((size_t)count * sizeof *out->points);
	if (!out->points)
		return PATH_NO_MEMORY;
	int np = 0, at = 0;
	out->points[np++] = g->node[0].p;
	for (int k = 0; k < g->n_hops; k++) {
		const edge_t *e = &g->edge[g->hops[k]];
		emit_edge(g, e, at, out->points, &np);
		at = e->a == at ? e->b : e->a;
	}
	out->n_points = np;
	out->length_cm = g->length;
	return PATH_OK;
}

static void graph_free(graph_t *g)
{
	free(g->disc);
	free(g->node);
	free(g->edge);
	free(g->hops);
	memset(g, 0, sizeof *g);
}

/* The exact planner over all of w's obstacles: builds the graph and searches it. On PATH_OK
 * g holds the path (graph_free() it in any case). */
static path_status_t plan_exact(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                                const path_grid_t *blocked, graph_t *g)
{
	memset(g, 0, sizeof *g);
	g->w = w;
	g->body_r = body_r;
	g->blocked = blocked;
	if (build_discs(g) < 0)
		return PATH_NO_MEMORY;
	add_node(g, from, -1, 0.0);
	add_node(g, to, -1, 0.0);
	if (seg_free(g, from, to))
		add_edge(g, 0, 1, geom_dist(from, to), 0);
	point_tangents(g, 0);
	point_tangents(g, 1);
	disc_tangents(g);
	polygon_edges(g);
	disc_arcs(g);
	if (g->oom)
		return PATH_NO_MEMORY;
	return search(g);
}

/* ---------------------------------------------------------------- big worlds */

/* The obstacles the corridor method plans over: a subset of the world, with a mark per
 * world obstacle and the world index of each member. */
typedef struct {
	const world_t *w;
	unsigned char *in; /* in[i]: world obstacle i is a member */
	int *member;
	int n, cap;
	int oom;
} subset_t;

static int visit_add(void *ctx, int i)
{
	subset_t *s = ctx;
	if (s->in[i])
		return 0;
	if (s->n == s->cap) {
		int cap = s->cap ? 2 * s->cap : 256;
		int *m = realloc(s->member, (size_t)cap * sizeof *m);
		if (!m) {
			s->oom = 1;
			return 1;
		}
		s->member = m;
		s->cap = cap;
	}
	s->in[i] = 1;
	s->member[s->n++] = i;
	return 0;
}

/* Adds the obstacles within reach of the polyline p[0..n-1]. */
static void subset_add_polyline(subset_t *s, const geom_vec_t *p, int n, double reach)
{
	for (int k = 0; k + 1 < n || (k == 0 && n == 1); k++) {
		world_region_t r = world_region_segment(p[k], p[k + 1 < n ? k + 1 : k], reach);
		world_near(s->w, &r, visit_add, s);
	}
}

/* The world of the subset's obstacles alone (start and goal as in s->w). */
static int subset_world(const subset_t *s, world_t *sub)
{
	world_free(sub);
	world_init(sub, s->w->name);
	sub->body_r = s->w->body_r;
	if (s->n == 0)
		return 0;
	sub->obs = malloc((size_t)s->n * sizeof *sub->obs);
	if (!sub->obs)
		return -1;
	for (int k = 0; k < s->n; k++)
		sub->obs[k] = s->w->obs[s->member[k]];
	sub->n_obstacles = sub->cap_obstacles = s->n;
	return world_reindex(sub);
}

/* Checks the path a subset plan found against the whole world; adds to the subset every
 * obstacle within reach of a piece that is not clear. Returns the number of such pieces. */
static int verify_against_world(const graph_t *sg, const subset_t *s, subset_t *grow, double reach)
{
	graph_t full;
	memset(&full, 0, sizeof full);
	full.w = s->w;
	full.body_r = sg->body_r;
	int bad = 0;
	for (int k = 0; k < sg->n_hops; k++) {
		const edge_t *e = &sg->edge[sg->hops[k]];
		const node_t *a = &sg->node[e->a], *b = &sg->node[e->b];
		world_region_t r;
		if (e->arc && e->len > 0.0) {
			const disc_t *d = &sg->disc[a->disc];
			geom_arc_t arc = { d->c, d->rho, a->ang, e->len / d->rho };
			if (arc_free(&full, &arc, s->member[d->owner]))
				continue;
			r = world_region_around(d->c.x, d->c.y, d->rho + reach);
		} else if (!e->arc) {
			if (seg_free(&full, a->p, b->p))
				continue;
			r = world_region_segment(a->p, b->p, reach);
		} else {
			continue;
		}
		bad++;
		world_near(s->w, &r, visit_add, grow);
	}
	return bad;
}

/* Length of a polyline. */
static double polyline_length(const geom_vec_t *p, int n)
{
	double l = 0.0;
	for (int k = 1; k < n; k++)
		l += geom_dist(p[k - 1], p[k]);
	return l;
}

/* Greedy string pulling of the points p[0..n-1] in place: from each kept point, the
 * farthest later point it sees (searched by doubling, then halving). Returns the new n. */
static int pull_string(geom_vec_t *p, int n,
                       int (*sees)(const void *ctx, geom_vec_t a, geom_vec_t b), const void *ctx)
{
	if (n <= 2)
		return n;
	int out = 1, at = 0;
	while (at < n - 1) {
		int ok = at + 1, step = 1;
		while (ok + step < n && sees(ctx, p[at], p[ok + step])) {
			ok += step;
			step *= 2;
		}
		for (step /= 2; step > 0; step /= 2)
			if (ok + step < n && sees(ctx, p[at], p[ok + step]))
				ok += step;
		p[out++] = p[ok];
		at = ok;
	}
	return out;
}

typedef struct {
	const path_grid_t *grid;
	const graph_t *full;
} sight_t;

static int grid_sees(const void *ctx, geom_vec_t a, geom_vec_t b)
{
	const sight_t *s = ctx;
	return path_grid_visible(s->grid, PATH_CELL_INSIDE, a, b);
}

static int world_sees(const void *ctx, geom_vec_t a, geom_vec_t b)
{
	const sight_t *s = ctx;
	return seg_free(s->full, a, b);
}

/* The corridor method's working state, released in one place. */
typedef struct {
	const world_t *w;
	geom_vec_t from, to;
	double body_r;
	path_grid_t grid;     /* the whole world's grid */
	path_grid_t sub_grid; /* the subset's own blocked cells */
	subset_t subset;      /* the obstacles planned over */
	world_t sub;          /* the subset as a world */
	graph_t sub_graph;    /* the last exact plan */
	graph_t full;         /* the whole world, for its clearance checks */
	geom_vec_t *route;    /* the grid route */
} big_plan_t;

/* The corridor rounds: exact plans over the obstacles near the grid route (n points), grown
 * by those the last plan's path met, until a path is clear in the whole world. Returns 1
 * when the plan is over (*st its status), 0 to fall back to the grid route. */
static int plan_corridor(big_plan_t *plan, const path_options_t *opt, path_result_t *out, int n,
                         path_status_t *status)
{
	sight_t sight = { &plan->grid, &plan->full };
	n = pull_string(plan->route, n, grid_sees, &sight);
	subset_add_polyline(&plan->subset, plan->route, n, PATH_CORRIDOR_CM);
	for (int round = 1;
	     round <= opt->max_rounds && plan->subset.n <= opt->max_obstacles && !plan->subset.oom;
	     round++) {
		out->rounds = round;
		out->n_considered = plan->subset.n;
		if (subset_world(&plan->subset, &plan->sub) < 0) {
			*status = PATH_NO_MEMORY; /* not a round's status: the last one may be PATH_OK */
			return 1;
		}
		/* The subset's own blocked cells, a little deeper than the planner's contact
		 * tolerance so that rounding never refuses a segment seg_free() would take. */
		path_grid_free(&plan->sub_grid);
		if (path_grid_build_like(&plan->sub_grid, &plan->grid, &plan->sub, plan->body_r,
		                         4.0 * PATH_EPS_CM) < 0) {
			*status = PATH_NO_MEMORY;
			return 1;
		}
		graph_free(&plan->sub_graph);
		*status = plan_exact(&plan->sub, plan->from, plan->to, plan->body_r, &plan->sub_grid,
		                     &plan->sub_graph);
		if (*status != PATH_OK)
			return 1; /* PATH_NONE: none among fewer obstacles, so none at all */
		out->lower_cm = plan->sub_graph.length;
		out->n_nodes = plan->sub_graph.n_node;
		out->n_edges = plan->sub_graph.n_edge;
		if (verify_against_world(&plan->sub_graph, &plan->subset, &plan->subset,
		                         PATH_CORRIDOR_CM) == 0) {
			*status = emit_path(&plan->sub_graph, out);
			out->method = PATH_METHOD_CORRIDOR;
			return 1;
		}
	}
	if (plan->subset.oom) {
		*status = PATH_NO_MEMORY;
		return 1;
	}
	free(plan->route);
	plan->route = NULL;
	return 0;
}

/* Fallback: a route through free cells, shortened where the world allows. Returns 1 when
 * the plan is over (*st its status), 0 when the start or goal is too near an obstacle for
 * the free cells. */
static int plan_grid_route(big_plan_t *plan, path_result_t *out, path_status_t *status)
{
	int n = path_grid_route(&plan->grid, PATH_CELL_NEAR, plan->from, plan->to, &plan->route);
	if (n < 0) {
		*status = PATH_NO_MEMORY;
		return 1;
	}
	if (n >= 2 && seg_free(&plan->full, plan->route[0], plan->route[1]) &&
	    seg_free(&plan->full, plan->route[n - 2], plan->route[n - 1])) {
		sight_t sight = { &plan->grid, &plan->full };
		n = pull_string(plan->route, n, world_sees, &sight);
		out->points = plan->route;
		out->n_points = n;
		plan->route = NULL;
		out->length_cm = polyline_length(out->points, n);
		out->method = PATH_METHOD_GRID;
		*status = PATH_OK;
		return 1;
	}
	return 0;
}

/* The last resort: the exact planner over the whole world. */
static path_status_t plan_whole_world(big_plan_t *plan, path_result_t *out)
{
	graph_free(&plan->sub_graph);
	path_status_t status =
			plan_exact(plan->w, plan->from, plan->to, plan->body_r, NULL, &plan->sub_graph);
	if (status == PATH_OK) {
		status = emit_path(&plan->sub_graph, out);
		out->method = PATH_METHOD_EXACT;
		out->n_nodes = plan->sub_graph.n_node;
		out->n_edges = plan->sub_graph.n_edge;
		out->n_considered = plan->w->n_obstacles;
	}
	return status;
}

/* The grid, its route, then the corridor rounds, the grid route or the whole world. */
static path_status_t plan_big_steps(big_plan_t *plan, const path_options_t *opt, path_result_t *out)
{
	path_status_t status = PATH_NO_MEMORY;
	out->lower_cm = geom_dist(plan->from, plan->to);
	if (path_grid_build(&plan->grid, plan->w, plan->body_r, PATH_EPS_CM, plan->from, plan->to,
	                    PATH_GRID_MAX_CELLS) < 0)
		return status;
	out->grid_cm = plan->grid.h;
	plan->subset.in = calloc((size_t)plan->w->n_obstacles + 1, 1);
	if (!plan->subset.in)
		return status;
	int n_route =
			path_grid_route(&plan->grid, PATH_CELL_INSIDE, plan->from, plan->to, &plan->route);
	if (n_route < 0)
		return status;
	if (n_route == 0)
		return PATH_NONE; /* not even the relaxation has a route */
	if (opt->method != PATH_METHOD_GRID && plan_corridor(plan, opt, out, n_route, &status))
		return status;
	if (plan_grid_route(plan, out, &status))
		return status;
	/* Start or goal too near an obstacle for the free cells: plan the whole world. */
	return plan_whole_world(plan, out);
}

/* The corridor method (path.h): exact whenever it returns PATH_METHOD_CORRIDOR. */
static path_status_t plan_big(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                              const path_options_t *opt, path_result_t *out)
{
	big_plan_t plan;
	memset(&plan, 0, sizeof plan);
	plan.w = w;
	plan.from = from;
	plan.to = to;
	plan.body_r = body_r;
	plan.subset.w = w;
	world_init(&plan.sub, w->name);
	plan.full.w = w;
	plan.full.body_r = body_r;
	path_status_t status = plan_big_steps(&plan, opt, out);
	path_grid_free(&plan.grid);
	path_grid_free(&plan.sub_grid);
	free(plan.route);
	free(plan.subset.in);
	free(plan.subset.member);
	world_free(&plan.sub);
	graph_free(&plan.sub_graph);
	return status;
}

void path_default_options(path_options_t *opt)
{
	opt->method = PATH_METHOD_AUTO;
	opt->max_rounds = PATH_CORRIDOR_MAX_ROUNDS;
	opt->max_obstacles = PATH_CORRIDOR_MAX_OBSTACLES;
}

path_status_t path_plan(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                        const path_options_t *opt, path_result_t *out)
{
	path_options_t def;
	if (!opt) {
		path_default_options(&def);
		opt = &def;
	}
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

	path_status_t st;
	path_method_t m = opt->method;
	if (m == PATH_METHOD_AUTO)
		m = w->n_obstacles <= PATH_EXACT_MAX_OBSTACLES ? PATH_METHOD_EXACT : PATH_METHOD_CORRIDOR;
	if (m == PATH_METHOD_EXACT) {
		graph_t g;
		st = plan_exact(w, from, to, body_r, NULL, &g);
		out->n_nodes = g.n_node;
		out->n_edges = g.n_edge;
		if (st == PATH_OK)
			st = emit_path(&g, out);
		graph_free(&g);
		out->method = PATH_METHOD_EXACT;
		out->n_considered = w->n_obstacles;
		out->lower_cm = out->length_cm;
	} else {
		st = plan_big(w, from, to, body_r, opt, out);
		if (st == PATH_OK && out->method == PATH_METHOD_CORRIDOR)
			out->lower_cm = out->length_cm;
	}
	out->status = st;
	if (st != PATH_OK) {
		out->length_cm = INFINITY;
		path_free(out);
	}
	return st;
}

path_status_t path_between(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                           path_result_t *out)
{
	return path_plan(w, from, to, body_r, NULL, out);
}

path_status_t path_shortest(const world_t *w, path_result_t *out)
{
	return path_between(w, geom_v(w->x, w->y), geom_v(w->goal_x, w->goal_y), w->body_r, out);
}
