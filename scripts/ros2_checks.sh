#!/usr/bin/env bash
# The ROS 2 acceptance checks: rhcd as a ROS 2 participant (docs/ros2.md),
# judged from outside by Cyclone DDS processes written from that page alone.
#
#   scripts/ros2_checks.sh [CHECK...]     (default: all, in the order below)
#
# Makes (or reuses) the venv target/ros2-venv from scripts/ros2/requirements.txt,
# builds rhcd, then runs each check of scripts/ros2_checks/ in turn; each
# prints one PASS or FAIL line (the numbers it measured go to stderr and to
# notes.txt in its temp dir). Exits 1 if any check failed.
#   RHCD_ROS2_VENV  the venv (default target/ros2-venv)
#   RHCD_ROS2_KEEP  set: keep every check's temp dir (a failed one's is kept anyway)
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${RHCD_ROS2_VENV:-target/ros2-venv}"
checks=("$@")
if [ ${#checks[@]} -eq 0 ]; then
    checks=(wrong_model topic_names goals_and_diagnostics kill_and_return hostile hostile_twist
        hostile_joints tf_flood)
fi

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r scripts/ros2/requirements.txt
cargo build --release --quiet

# Loopback only, unicast discovery: lo has no multicast flag.
if [ -z "${CYCLONEDDS_URI:-}" ] && [ -f scripts/ros2/cyclonedds.xml ]; then
    export CYCLONEDDS_URI="file://$PWD/scripts/ros2/cyclonedds.xml"
fi
export PYTHONDONTWRITEBYTECODE=1   # no __pycache__ in the tree
failed=0
for c in "${checks[@]}"; do
    start=$(date +%s)
    if ! timeout 150 "$venv/bin/python" "scripts/ros2_checks/$c.py"; then
        failed=1
    fi
    echo "  ($c: $(( $(date +%s) - start )) s)"
done
exit "$failed"
