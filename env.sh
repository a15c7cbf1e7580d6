# shellcheck shell=bash
# Project environment for the current bash shell:   . ./env.sh   (from any directory)
#
# Activates .venv, sources the colcon workspace install/setup.bash (vehicle_roll_sim and
# vehicle_roll_sim_msgs), puts the executables sim_node, benchmark_player_node, tuner_node
# and vrs on PATH, and keeps DDS on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
# Run `make setup` once first.

_vrs_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd -P)"
_vrs_nounset=0
case $- in *u*) _vrs_nounset=1; set +u ;; esac   # the sourced scripts expect unset vars

if [ ! -x "$_vrs_root/.venv/bin/python" ] || [ ! -f "$_vrs_root/install/setup.bash" ]; then
    echo "env.sh: $_vrs_root is not set up: run 'make setup' there first" >&2
    [ "$_vrs_nounset" = 1 ] && set -u
    unset _vrs_root _vrs_nounset
    return 1 2>/dev/null || exit 1
fi

# shellcheck disable=SC1091
. "$_vrs_root/.venv/bin/activate"
# shellcheck disable=SC1091
. "$_vrs_root/install/setup.bash"

_vrs_prepend() {  # _vrs_prepend VAR DIR: put DIR first in the path list VAR, once
    local current="${!1:-}"
    case ":$current:" in *":$2:"*) ;; *) export "$1=$2${current:+:$current}" ;; esac
}
_vrs_append() {   # _vrs_append VAR DIR: put DIR last in the path list VAR, once
    local current="${!1:-}"
    case ":$current:" in *":$2:"*) ;; *) export "$1=${current:+$current:}$2" ;; esac
}
_vrs_prepend PATH "$_vrs_root/install/vehicle_roll_sim/lib/vehicle_roll_sim"
# The wheels install ROS packages into the venv prefix; CMake and ament look there too.
_vrs_append AMENT_PREFIX_PATH "$_vrs_root/.venv"
_vrs_append CMAKE_PREFIX_PATH "$_vrs_root/.venv"

export VRS_ROOT="$_vrs_root"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp

[ "$_vrs_nounset" = 1 ] && set -u
unset -f _vrs_prepend _vrs_append
unset _vrs_root _vrs_nounset
