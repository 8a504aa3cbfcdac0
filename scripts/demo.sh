#!/usr/bin/env bash
# The demo (issue 16): the whole simulated graph (config/launch/sim.yaml: simulator on the
# moving_headon scenario, fusion, localization in cim_lab, costmaps, tracker, planner, controller,
# navigator), one goal down the corridor with `amr goal --wait` while a box drives head-on at the
# robot, then the run's report from amr_run_report: a picture (run.png: map, plans and replans,
# true trajectory, the obstacle's track, the closest approach) and a JSON summary (run.json:
# success, time, path length, minimum clearance, collisions, replans, CPU) in
# demo-output/<UTC time>/, with the graph's log (launch.log). The CPU figure is the navigation
# nodes together (every launched node but the simulator), from /proc, in % of one core.
# Environment: AMR_DEMO_SCENARIO (moving_headon; any cim_lab scenario of config/scenarios),
# AMR_DEMO_GOAL ("27 0 3.14159"), AMR_DEMO_TIMEOUT_S (180), AMR_DEMO_OUTPUT (demo-output). Exit code: amr goal's (0 SUCCEEDED, 2 FAILED, 3 timeout, 4 REJECTED), 1 when the
# graph did not come up.
set -euo pipefail
BIN=$(readlink -f "${1:?usage: demo.sh BUILD_BIN_DIR}")
read -r -a GOAL <<<"${AMR_DEMO_GOAL:-27 0 3.14159}"
TIMEOUT_S=${AMR_DEMO_TIMEOUT_S:-180}
SCENARIO=${AMR_DEMO_SCENARIO:-moving_headon}
cd "$(dirname "$(readlink -f "$0")")/.."

out="${AMR_DEMO_OUTPUT:-demo-output}/$(date -u +%Y%m%d-%H%M%S)"
mkdir -p "$out"
out=$(readlink -f "$out")
log="$out/launch.log"

"$BIN/amr" launch config/launch/sim.yaml \
  --param simulator:scenario_file:="config/scenarios/$SCENARIO.yaml" >"$log" 2>&1 &
launch_pid=$!
report_pid=
stop_report() {
  if [ -n "$report_pid" ]; then
    kill -INT "$report_pid" 2>/dev/null || true
    wait "$report_pid" 2>/dev/null || true
    report_pid=
  fi
}
stop_graph() {
  kill -TERM "$launch_pid" 2>/dev/null || true
  wait "$launch_pid" 2>/dev/null || true
}
trap 'stop_report; stop_graph' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
start_s=$SECONDS

# The graph is up when the localization has a pose in the map, the planner's costmap is there and
# the navigator is on the domain (it publishes no status before a goal).
echo "=== graph: amr launch config/launch/sim.yaml, scenario $SCENARIO (log: $log)"
wait_for() {  # topic, seconds
  if ! "$BIN/amr" topic echo "$1" --once --no-arr --timeout "$2" >/dev/null 2>&1; then
    echo "demo: no $1 within $2 s; the graph's log:" >&2
    tail -n 30 "$log" >&2
    exit 1
  fi
}
wait_for /amcl_pose 60
wait_for /global_costmap/costmap 60
for _ in $(seq 30); do
  if "$BIN/amr" node list --wait 1 2>/dev/null | grep -qx "/navigator"; then break; fi
done
echo "    up after $((SECONDS - start_s)) s"

"$BIN/amr_run_report" --param output_dir:="$out" --param cpu_parent_pid:="$launch_pid" \
  --param use_sim_time:=true >"$out/report.log" 2>&1 &
report_pid=$!
sleep 2  # its subscriptions match; the latched /map arrives

echo "=== amr goal ${GOAL[*]} --wait --timeout $TIMEOUT_S"
goal_rc=0
"$BIN/amr" goal "${GOAL[@]}" --wait --timeout "$TIMEOUT_S" 2>&1 | tee "$out/goal.log" ||
  goal_rc=${PIPESTATUS[0]}
stop_report  # the CPU window ends with the goal
stop_graph
trap - EXIT

json="$out/run.json"
field() { sed -n "s/^  \"$1\": \(.*\),\?$/\1/p" "$json" | sed 's/,$//' | head -n 1; }
echo "=== summary after $((SECONDS - start_s)) s (scenario $SCENARIO)"
if [ -f "$json" ]; then
  echo "  outcome:          $(field outcome) $(field reason)"
  echo "  time:             $(field time_s) s (navigator), driven $(field path_length_m) m" \
    "(first plan $(field planned_length_m) m)"
  echo "  min clearance:    $(field min_clearance_m) m (robot footprint to an obstacle, ground truth)"
  echo "  collisions:       $(field collisions)"
  echo "  replans:          $(field replans)"
  echo "  CPU:              $(field cpu_percent_one_core) % of one core (navigation nodes" \
    "together, not the simulator; target <= 50)"
  grep -o "cpu: amr_[a-z_]* [0-9.]* %" "$out/report.log" | sed 's/^cpu: /    /' || true
  echo "  picture:          $out/run.png"
  echo "  summary:          $json"
else
  echo "  no report (see $out/report.log)"
fi
collisions=$( [ -f "$json" ] && field collisions || echo "?")
if [ "$goal_rc" = 0 ] && [ "$collisions" = 0 ]; then
  echo "=== demo: goal SUCCEEDED, no collision"
elif [ "$goal_rc" = 0 ]; then
  echo "=== demo: goal SUCCEEDED, but with $collisions collision(s) (sim/events)"
else
  echo "=== demo: goal did not succeed (amr goal exit code $goal_rc; see $log)"
fi
exit "$goal_rc"
