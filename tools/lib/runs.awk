# runs.awk: the tally and the summary keys of a file of runs, for tools/bench.sh and
# tools/bench_levels.sh, which put these functions ahead of their own awk programs. A line of
# the file is one run: a name (the world's; tools/bench.sh adds +OFFSET, the offset of the
# run's noise seed), then robotsim's summary line, key=value fields.

# runs_count(hits): reads the line's fields into v[key] (nothing is kept from the line
# before) and counts the run by its result: nw worlds (names before the +OFFSET, each
# once), n runs, ok reached (their ratio and time_s
# summed in ratio and t), coll collisions, stp stopped, unr unreachable, tmo timeouts and
# every other end. hit_while_stopped (a mover ran into the stopped robot) goes by hits:
# "apart" counts it in hit, "collision" in coll, "" with the other ends. Also miss, the
# timeouts whose firmware had said it reached the goal (last_event=reached), and clr, the
# min_clearance_cm of the nclr runs that give one (not inf), summed. A line without a result
# (robotsim said nothing) counts with the other ends.
function runs_count(hits,   i, kv, r) {
	delete v
	split($1, kv, "+")
	if (!(kv[1] in runs_world_seen)) { runs_world_seen[kv[1]] = 1; nw++ }
	for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
	r = v["result"]
	n++
	if (r == "reached") { ok++; ratio += v["ratio"]; t += v["time_s"] }
	else if (r == "collision" || (hits == "collision" && r == "hit_while_stopped")) coll++
	else if (hits == "apart" && r == "hit_while_stopped") hit++
	else if (r == "stopped") stp++
	else if (r == "unreachable") unr++
	else tmo++
	if (r == "timeout" && v["last_event"] == "reached") miss++
	if (("min_clearance_cm" in v) && v["min_clearance_cm"] != "inf") { clr += v["min_clearance_cm"]; nclr++ }
}

# runs_pct(key, count): "KEY=P", P the percentage of the n runs that count is, one decimal.
function runs_pct(key, count) {
	printf "%s=%.1f\n", key, n ? 100 * count / n : 0
}

# runs_keys(pre, suf, worlds, succ, hits, more): the summary of what runs_count() counted,
# one PRE<name>SUF=value a line: worlds (as given), success_pct (succ of the runs),
# collision_pct, timeout_pct, stopped_pct, unreachable_pct, then path_ratio_mean and
# time_mean_s over the reached runs. hits "apart" adds hit_while_stopped_pct after
# collision_pct; more adds runs after worlds, odometry_miss_pct after timeout_pct and
# min_clearance_mean_cm last.
function runs_keys(pre, suf, worlds, succ, hits, more) {
	printf "%sworlds%s=%d\n", pre, suf, worlds
	# worlds x noise seeds: the percentages are of runs
	if (more) printf "%sruns%s=%d\n", pre, suf, n
	runs_pct(pre "success_pct" suf, succ)
	runs_pct(pre "collision_pct" suf, coll)
	if (hits == "apart") runs_pct(pre "hit_while_stopped_pct" suf, hit)
	runs_pct(pre "timeout_pct" suf, tmo)
	# of those, the runs whose firmware stopped at the goal by its odometry (ev=reached)
	# outside the tolerance: dead reckoning missed, not the navigation
	if (more) runs_pct(pre "odometry_miss_pct" suf, miss)
	runs_pct(pre "stopped_pct" suf, stp)
	runs_pct(pre "unreachable_pct" suf, unr)
	printf "%spath_ratio_mean%s=%.3f\n", pre, suf, ok ? ratio / ok : 0
	printf "%stime_mean_s%s=%.1f\n", pre, suf, ok ? t / ok : 0
	if (more) printf "%smin_clearance_mean_cm%s=%.1f\n", pre, suf, nclr ? clr / nclr : 0
}
