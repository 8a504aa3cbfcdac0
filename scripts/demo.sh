#!/usr/bin/env bash
# The demo: the simulated Scout mini in the corridor_static scenario (config/launch/demo.yaml:
# simulator, robot_state_publisher, odom_fusion, scan_fusion, mapping, global and local
# costmaps, obstacle_tracker, planner, scan_monitor), inspected with the CLI.
# Navigation nodes do not exist yet, so the robot is driven by a SCRIPTED /cmd_vel (amr topic
# pub, 0.3 m/s straight ahead for AMR_DEMO_DRIVE_SECONDS, default 8). Stops after AMR_DEMO_SECONDS (default 20;
# 0 = run until Ctrl-C) and prints a summary.
set -euo pipefail
BIN=${1:?usage: demo.sh BUILD_BIN_DIR}
SECONDS_TO_RUN=${AMR_DEMO_SECONDS:-20}
DRIVE_SECONDS=${AMR_DEMO_DRIVE_SECONDS:-8}
DRIVE_SPEED_MPS=0.3
cd "$(dirname "$(readlink -f "$0")")/.."

log=$(mktemp /tmp/amr_demo_XXXXXX.log)
hz_log=$(mktemp /tmp/amr_demo_hz_XXXXXX.log)
fused_hz_log=$(mktemp /tmp/amr_demo_hz_scan_XXXXXX.log)
costmap_hz_log=$(mktemp /tmp/amr_demo_hz_costmap_XXXXXX.log)
"$BIN/amr" launch config/launch/demo.yaml > >(tee "$log") 2>&1 &
launch_pid=$!
cleanup() {
  kill -TERM $launch_pid 2>/dev/null || true
  wait $launch_pid 2>/dev/null || true
  rm -f "$log" "$hz_log" "$fused_hz_log" "$costmap_hz_log"
}
trap cleanup EXIT INT TERM
start_s=$SECONDS

# "(x, y)" of the pose in `amr topic echo` output of a nav_msgs/Odometry.
position() {
  "$BIN/amr" topic echo "$1" --once --timeout 5 2>/dev/null |
    awk '/position:/ {p=1; next} p && /x:/ {x=$2} p && /y:/ {printf "(%.2f, %.2f)", x, $2; exit}'
}

sleep 3
echo "=== amr node list"
"$BIN/amr" node list
echo "=== amr topic list -t"
"$BIN/amr" topic list -t
echo "=== amr topic hz /scan_front (3 s)"
"$BIN/amr" topic hz /scan_front --duration 3 | tee "$hz_log" || true
echo "=== amr topic hz /scan (3 s): both lidars and depth cameras fused (amr_scan_fusion)"
"$BIN/amr" topic hz /scan --duration 3 | tee "$fused_hz_log" || true
echo "=== amr topic hz /local_costmap/costmap (3 s): the 6 m rolling window (amr_costmap)"
"$BIN/amr" topic hz /local_costmap/costmap --duration 3 | tee "$costmap_hz_log" || true
echo "=== amr topic echo /diagnostics --once"
"$BIN/amr" topic echo /diagnostics --once --timeout 5 || true
echo "=== amr topic echo /tf_static --once --no-arr"
"$BIN/amr" topic echo /tf_static --once --timeout 5 | grep -E "frame_id" || true

start_pose=$(position /sim/ground_truth || true)
echo "=== scripted drive (no navigation yet): /cmd_vel ${DRIVE_SPEED_MPS} m/s forward for ${DRIVE_SECONDS} s"
"$BIN/amr" topic pub /cmd_vel geometry_msgs/msg/Twist "{linear: {x: ${DRIVE_SPEED_MPS}}}" \
  -r 10 --times $((DRIVE_SECONDS * 10)) >/dev/null || true
sleep 1  # the base stops by itself (cmd_timeout)
end_pose=$(position /sim/ground_truth || true)
odom_pose=$(position /odom || true)
fused_pose=$(position /odometry/filtered || true)
amcl_pose=$(position /amcl_pose || true)
# Confirmed tracks in one /tracked_obstacles message (corridor_static has only static obstacles).
tracks=$("$BIN/amr" topic echo /tracked_obstacles --once --timeout 5 2>/dev/null | grep -c "moving:" || true)
# A goal down the corridor for amr_planner; its latched planner/status says what it made of it.
"$BIN/amr" topic pub /goal_pose geometry_msgs/msg/PoseStamped \
  "{header: {frame_id: map}, pose: {position: {x: 12.0, y: 0.0}, orientation: {w: 1.0}}}" \
  -r 2 --times 2 >/dev/null || true
sleep 1
plan_summary=$("$BIN/amr" topic echo /planner/status --once --timeout 5 2>/dev/null |
  awk '/^ *status:/ {s=$2} /^ *length_m:/ {l=$2} /^ *plan_time_ms:/ {t=$2} /^ *expansions:/ {e=$2}
       END {if (s != "") printf "status %s (2 = ok), %.2f m, %.2f ms, %s expansions", s, l, t, e}' ||
  true)

if [ "$SECONDS_TO_RUN" = "0" ]; then
  echo "=== demo running; Ctrl-C to stop"
  wait $launch_pid
else
  remaining=$((SECONDS_TO_RUN - (SECONDS - start_s)))
  if [ "$remaining" -gt 0 ]; then sleep "$remaining"; fi
fi

kill -TERM $launch_pid 2>/dev/null || true
wait $launch_pid 2>/dev/null || true
scan_rate=$(awk '/average rate/ {r=$3} END {print r}' "$hz_log")
fused_rate=$(awk '/average rate/ {r=$3} END {print r}' "$fused_hz_log")
costmap_rate=$(awk '/average rate/ {r=$3} END {print r}' "$costmap_hz_log")
collisions=$(grep -c "collision with" "$log" || true)
echo "=== summary after $((SECONDS - start_s)) s"
echo "  scenario:            corridor_static (config/scenarios/corridor_static.yaml)"
echo "  /scan_front rate:    ${scan_rate:-none} Hz (amr topic hz; configured 7 Hz)"
echo "  /scan rate (fused):  ${fused_rate:-none} Hz (one per completed revolution of either lidar)"
echo "  local costmap rate:  ${costmap_rate:-none} Hz (amr_costmap, one update per /scan_points)"
echo "  robot (true pose):   ${start_pose:-?} m before the drive, ${end_pose:-?} m after"
echo "  /odom after drive:   ${odom_pose:-?} m (encoder odometry, starts at (0, 0))"
echo "  /odometry/filtered:  ${fused_pose:-?} m (wheels + IMU, amr_odom_fusion; owns odom tf)"
echo "  /amcl_pose:          ${amcl_pose:-?} m (amr_mapping's localization in the cim_lab map)"
echo "  /tracked_obstacles:  ${tracks:-?} confirmed tracks in one message (amr_obstacle_tracker)"
echo "  planner/status:      ${plan_summary:-?} (amr_planner, /goal_pose (12, 0))"
echo "  collisions:          ${collisions}"
echo "=== demo done"
