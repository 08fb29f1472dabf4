#!/usr/bin/env bash
# Run a command inside the project's ROS 2 environment: the venv, the colcon
# install/ overlay, and loopback-only DDS discovery (this machine must send
# nothing beyond loopback). Usage: tools/ros_env.sh COMMAND [ARGS...]
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# colcon's generated scripts read unset variables, so source them without -u.
# shellcheck disable=SC1091
source "$root/install/setup.bash"
# The package's executables (what `ros2 run seat_occupant_sim ...` finds) on PATH.
export PATH="$root/install/seat_occupant_sim/lib/seat_occupant_sim:$PATH"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 10 ))}"
exec "$@"
