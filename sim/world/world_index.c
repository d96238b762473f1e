/*
 * world_index.c: the regions and the spatial index of world_index.h.
 *
 * The index is a binary bounding-volume hierarchy over the obstacles' boxes, built top down:
 * each node's items are split at the median of their box centres along the longer side of
 * the centres' extent (a quickselect, so a level costs O(N) and the build O(N log N)), down
 * to leaves of at most LEAF_ITEMS. Median splits halve every node, so the depth is at most
 * log2(N) + 1 whatever the shapes, and the traversal stack below is bounded. Nodes and items
 * live in flat arrays; neither the build nor a query recurses.
 */
#include "world/world_index.h"

#include <stdlib.h>
#include <string.h>

#define LEAF_ITEMS 4
#define MAX_DEPTH  64 /* > log2(WORLD_MAX_OBSTACLES) + 2 */

/* Plain comparisons: the boxes hold no NaN, and fmin()/fmax() are library calls. */
static inline double lo2(double a, double b)
{
	return a < b ? a : b;
}
static inline double hi2(double a, double b)
{
	return a > b ? a : b;
}

/* ---------------------------------------------------------------- regions */

static world_region_t box_region(double x0, double y0, double x1, double y1)
{
	world_region_t r;
	memset(&r, 0, sizeof r);
	r.box[0] = fmin(x0, x1);
	r.box[1] = fmin(y0, y1);
	r.box[2] = fmax(x0, x1);
	r.box[3] = fmax(y0, y1);
	return r;
}

world_region_t world_region_box(double x0, double y0, double x1, double y1)
{
	return box_region(x0, y0, x1, y1);
}

world_region_t world_region_around(double x, double y, double reach)
{
	return box_region(x - reach, y - reach, x + reach, y + reach);
}

world_region_t world_region_segment(geom_vec_t a, geom_vec_t b, double grow)
{
	world_region_t r = box_region(a.x, a.y, b.x, b.y);
	grow = fmax(grow, 0.0);
	r.box[0] -= grow;
	r.box[1] -= grow;
	r.box[2] += grow;
	r.box[3] += grow;
	r.segment = 1;
	r.a = a;
	r.b = b;
	r.grow = grow;
	return r;
}

world_region_t world_region_ray(geom_vec_t o, double dir, double len, double grow)
{
	return world_region_segment(o, geom_add(o, geom_scale(geom_dir(dir), len)), grow);
}

world_region_t world_region_sector(geom_vec_t o, double dir, double half, double reach)
{
	/* The apex, both edge ends, and the arc's extreme points along ±x, ±y that lie on it. */
	world_region_t r = box_region(o.x, o.y, o.x, o.y);
	half = fmin(fmax(half, 0.0), GEOM_PI);
	geom_vec_t e[2] = { geom_add(o, geom_scale(geom_dir(dir - half), reach)),
		                geom_add(o, geom_scale(geom_dir(dir + half), reach)) };
	for (int k = 0; k < 2; k++) {
		r.box[0] = fmin(r.box[0], e[k].x);
		r.box[1] = fmin(r.box[1], e[k].y);
		r.box[2] = fmax(r.box[2], e[k].x);
		r.box[3] = fmax(r.box[3], e[k].y);
	}
	for (int q = 0; q < 4; q++) {
		double off = geom_wrap_pi(q * 0.5 * GEOM_PI - dir);
		if (fabs(off) > half)
			continue;
		if (q == 0)
			r.box[2] = o.x + reach;
		else if (q == 1)
			r.box[3] = o.y + reach;
		else if (q == 2)
			r.box[0] = o.x - reach;
		else
			r.box[1] = o.y - reach;
	}
	return r;
}

/* Where the segment ab enters the box bb grown by g on every side: its parameter in [0, 1]
 * (0 when a is inside), or -1 when it misses (slab clipping, closed). */
static double segment_enters_box(geom_vec_t a, geom_vec_t b, double g, const double bb[4])
{
	double t0 = 0.0, t1 = 1.0;
	double p[2] = { a.x, a.y }, d[2] = { b.x - a.x, b.y - a.y };
	for (int k = 0; k < 2; k++) {
		double lo = bb[k] - g, hi = bb[k + 2] + g;
		if (d[k] == 0.0) {
			if (p[k] < lo || p[k] > hi)
				return -1.0;
			continue;
		}
		double ta = (lo - p[k]) / d[k], tb = (hi - p[k]) / d[k];
		if (ta > tb) {
			double t = ta;
			ta = tb;
			tb = t;
		}
		t0 = ta > t0 ? ta : t0;
		t1 = tb < t1 ? tb : t1;
		if (t0 > t1)
			return -1.0;
	}
	return t0;
}

int world_region_meets(const world_region_t *r, const double bb[4])
{
	if (r->box[2] < bb[0] || r->box[0] > bb[2] || r->box[3] < bb[1] || r->box[1] > bb[3])
		return 0;
	return !r->segment || segment_enters_box(r->a, r->b, r->grow, bb) >= 0.0;
}

/* ---------------------------------------------------------------- the hierarchy */

typedef struct {
	double bb[4];
	int first; /* leaf: its first item; inner node: its left child */
	int count; /* leaf: its items (>= 1); inner node: 0 (right = first + 1) */
} node_t;

struct world_index {
	int n;            /* items */
	int *item;        /* obstacle indices, in leaf order */
	double (*box)[4]; /* their boxes, in the same order */
	node_t *node;
	int n_node;
};

static inline void box_union(double bb[4], const double b[4])
{
	bb[0] = lo2(bb[0], b[0]);
	bb[1] = lo2(bb[1], b[1]);
	bb[2] = hi2(bb[2], b[2]);
	bb[3] = hi2(bb[3], b[3]);
}

/* An item while the hierarchy is built: its box centre and obstacle index. */
typedef struct {
	double c[2];
	int item;
} build_item_t;

static inline void swap_build(build_item_t *a, int i, int j)
{
	build_item_t t = a[i];
	a[i] = a[j];
	a[j] = t;
}

/* Reorders a[lo..hi-1] so that a[k] has the k-th smallest centre along axis, those before
 * it none larger, those after none smaller. Three-way partitions, so that equal centres (a
 * row of posts) cost no more than distinct ones. */
static void select_kth(build_item_t *a, int lo, int hi, int k, int axis)
{
	while (hi - lo > 1) {
		int mid = lo + (hi - lo) / 2;
		double x = a[lo].c[axis], y = a[mid].c[axis], z = a[hi - 1].c[axis];
		double pivot = hi2(lo2(x, y), lo2(hi2(x, y), z)); /* median of three */
		int lt = lo, i = lo, gt = hi;
		while (i < gt) {
			double v = a[i].c[axis];
			if (v < pivot)
				swap_build(a, lt++, i++);
			else if (v > pivot)
				swap_build(a, i, --gt);
			else
				i++;
		}
		if (k < lt)
			hi = lt;
		else if (k >= gt)
			lo = gt;
		else
			return;
	}
}

/* Nodes a hierarchy of n items has: the build's splits, without the boxes. */
static int count_nodes(int n)
{
	int stack[MAX_DEPTH], top = 0, nodes = 0;
	stack[top++] = n;
	while (top > 0) {
		int count = stack[--top];
		nodes++;
		if (count > LEAF_ITEMS) {
			stack[top++] = count / 2;
			stack[top++] = count - count / 2;
		}
	}
	return nodes;
}

/* The obstacles' centres, to be sorted into the tree (item: the obstacle's index). */
static void item_centres(build_item_t *items, const world_obstacle_t *obs, int n)
{
	for (int i = 0; i < n; i++) {
		items[i].c[0] = 0.5 * (obs[i].bb[0] + obs[i].bb[2]);
		items[i].c[1] = 0.5 * (obs[i].bb[1] + obs[i].bb[3]);
		items[i].item = i;
	}
}

/* Top down: split each node's items at the median centre along the longer side of their
 * centres' extent (in any order when all centres coincide). A parent always gets a lower
 * number than its children. */
static void split_nodes(world_index_t *ix, build_item_t *items, int n)
{
	struct {
		int node, first, count;
	} stack[MAX_DEPTH];
	int top = 0;
	ix->n_node = 1;
	stack[top].node = 0;
	stack[top].first = 0;
	stack[top].count = n;
	top++;
	while (top > 0) {
		top--;
		int id = stack[top].node, first = stack[top].first, count = stack[top].count;
		node_t *node = &ix->node[id];
		if (count <= LEAF_ITEMS) {
			node->first = first;
			node->count = count;
			continue;
		}
		double centres_box[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
		for (int i = first; i < first + count; i++) {
			centres_box[0] = lo2(centres_box[0], items[i].c[0]);
			centres_box[1] = lo2(centres_box[1], items[i].c[1]);
			centres_box[2] = hi2(centres_box[2], items[i].c[0]);
			centres_box[3] = hi2(centres_box[3], items[i].c[1]);
		}
		int axis = centres_box[2] - centres_box[0] >= centres_box[3] - centres_box[1] ? 0 : 1;
		int half = count / 2;
		if (centres_box[axis + 2] > centres_box[axis])
			select_kth(items, first, first + count, first + half, axis);
		node->first = ix->n_node;
		node->count = 0;
		ix->n_node += 2;
		stack[top].node = node->first;
		stack[top].first = first;
		stack[top].count = half;
		top++;
		stack[top].node = node->first + 1;
		stack[top].first = first + half;
		stack[top].count = count - half;
		top++;
	}
}

/* The nodes' boxes bottom up: children before their parents. */
static void node_boxes(world_index_t *ix)
{
	for (int id = ix->n_node - 1; id >= 0; id--) {
		node_t *node = &ix->node[id];
		double bb[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
		if (node->count > 0) {
			for (int i = node->first; i < node->first + node->count; i++)
				box_union(bb, ix->box[i]);
		} else {
			box_union(bb, ix->node[node->first].bb);
			box_union(bb, ix->node[node->first + 1].bb);
		}
		memcpy(node->bb, bb, sizeof bb);
	}
}

world_index_t *world_index_build(const world_obstacle_t *obs, int n)
{
	world_index_t *ix = calloc(1, sizeof *ix);
	if (!ix)
		return NULL;
	if (n <= 0)
		return ix;
	ix->n = n;
	ix->item = malloc((size_t)n * sizeof *ix->item);
	ix->box = malloc((size_t)n * sizeof *ix->box);
	ix->node = malloc((size_t)count_nodes(n) * sizeof *ix->node);
	build_item_t *items = malloc((size_t)n * sizeof *items);
	if (!ix->item || !ix->box || !ix->node || !items) {
		free(items);
		world_index_free(ix);
		return NULL;
	}
	item_centres(items, obs, n);
	split_nodes(ix, items, n);
	/* The leaves' items in tree order, with their boxes. */
	for (int i = 0; i < n; i++) {
		ix->item[i] = items[i].item;
		memcpy(ix->box[i], obs[items[i].item].bb, sizeof ix->box[i]);
	}
	free(items);
	node_boxes(ix);
	return ix;
}

void world_index_free(world_index_t *ix)
{
	if (!ix)
		return;
	free(ix->item);
	free(ix->box);
	free(ix->node);
	free(ix);
}

int world_index_query(const world_index_t *ix, const world_region_t *r, world_near_fn fn, void *ctx)
{
	if (!ix || ix->n == 0)
		return 0;
	int stack[MAX_DEPTH];
	int top = 0;
	if (world_region_meets(r, ix->node[0].bb))
		stack[top++] = 0;
	while (top > 0) {
		const node_t *nd = &ix->node[stack[--top]];
		if (nd->count > 0) {
			for (int i = nd->first; i < nd->first + nd->count; i++)
				if (world_region_meets(r, ix->box[i]) && fn(ctx, ix->item[i]))
					return 1;
			continue;
		}
		/* Children that meet the region; along a segment the nearer one first, so that a
		 * caller looking for anything in the way tends to meet it early. */
		const node_t *l = &ix->node[nd->first], *rt = &ix->node[nd->first + 1];
		int in_l, in_r, left_first = 1;
		if (r->segment) {
			double tl = -1.0, tr = -1.0;
			if (!(r->box[2] < l->bb[0] || r->box[0] > l->bb[2] || r->box[3] < l->bb[1] ||
			      r->box[1] > l->bb[3]))
				tl = segment_enters_box(r->a, r->b, r->grow, l->bb);
			if (!(r->box[2] < rt->bb[0] || r->box[0] > rt->bb[2] || r->box[3] < rt->bb[1] ||
			      r->box[1] > rt->bb[3]))
				tr = segment_enters_box(r->a, r->b, r->grow, rt->bb);
			in_l = tl >= 0.0;
			in_r = tr >= 0.0;
			left_first = !in_r || (in_l && tl <= tr);
		} else {
			in_l = world_region_meets(r, l->bb);
			in_r = world_region_meets(r, rt->bb);
		}
		if (left_first) {
			if (in_r)
				stack[top++] = nd->first + 1;
			if (in_l)
				stack[top++] = nd->first;
		} else {
			if (in_l)
				stack[top++] = nd->first;
			if (in_r)
				stack[top++] = nd->first + 1;
		}
	}
	return 0;
}

void world_index_bounds(const world_index_t *ix, double bb[4])
{
	if (!ix || ix->n == 0) {
		bb[0] = bb[1] = bb[2] = bb[3] = 0.0;
		return;
	}
	memcpy(bb, ix->node[0].bb, 4 * sizeof *bb);
}

size_t world_index_bytes(const world_index_t *ix)
{
	if (!ix)
		return 0;
	return sizeof *ix + (size_t)ix->n * (sizeof *ix->item + sizeof *ix->box) +
	       (size_t)ix->n_node * sizeof *ix->node;
}

/* ---------------------------------------------------------------- the world's entry point */

typedef struct {
	world_near_fn fn;
	void *ctx;
	int n;
} below_t;

/* Passes on only obstacles that still exist (the world may have shrunk since the build). */
static int visit_below(void *ctx, int i)
{
	const below_t *b = ctx;
	return i < b->n ? b->fn(b->ctx, i) : 0;
}

int world_near(const world_t *w, const world_region_t *r, world_near_fn fn, void *ctx)
{
	int n = w->n_obstacles, from = 0;
	if (w->index && w->n_indexed > 0) {
		if (w->n_indexed <= n) {
			if (world_index_query(w->index, r, fn, ctx))
				return 1;
			from = w->n_indexed;
		} else {
			below_t b = { fn, ctx, n };
			if (world_index_query(w->index, r, visit_below, &b))
				return 1;
			from = n;
		}
	}
	for (int i = from; i < n; i++)
		if (world_region_meets(r, w->obs[i].bb) && fn(ctx, i))
			return 1;
	return 0;
}
