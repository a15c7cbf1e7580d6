# shellcheck shell=bash
# Project environment for the current bash shell:   . ./env.sh   (from any directory)
#
# Activates .venv, sources the colcon workspace install/setup.bash (vehicle_roll_sim and
# vehicle_roll_sim_msgs), puts the executables sim_node, benchmark_player_node, tuner_node
# and vrs on PATH, and keeps DDS on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
# Run `make setup` once first.
#
# ROS 2 Jazzy instead of Kilted (after `make setup ROS_DISTRO=jazzy`): . ./env-jazzy.sh,
# which is VRS_ROS_DISTRO=jazzy . ./env.sh: .venv-jazzy and install-jazzy/setup.bash.
# Either one may be sourced over the other: this checkout's venvs and workspaces are first
# taken out of PATH, PYTHONPATH, LD_LIBRARY_PATH and the ament, CMake and colcon prefix paths.
# VRS_ENV_DISTRO says which one is active.

_vrs_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd -P)"
_vrs_nounset=0
case $- in *u*) _vrs_nounset=1; set +u ;; esac   # the sourced scripts expect unset vars

_vrs_distro=${VRS_ROS_DISTRO:-kilted}
case $_vrs_distro in
    kilted) _vrs_suffix= ;;
    jazzy) _vrs_suffix=-jazzy ;;
    *) _vrs_suffix=invalid ;;
esac

if [ "$_vrs_suffix" = invalid ]; then
    echo "env.sh: VRS_ROS_DISTRO=$_vrs_distro: expected kilted or jazzy" >&2
    _vrs_ok=0
elif [ ! -x "$_vrs_root/.venv$_vrs_suffix/bin/python" ] ||
    [ ! -f "$_vrs_root/install$_vrs_suffix/setup.bash" ]; then
    if [ "$_vrs_distro" = kilted ]; then
        echo "env.sh: $_vrs_root is not set up: run 'make setup' there first" >&2
    else
        echo "env.sh: $_vrs_root is not set up for $_vrs_distro: run 'make setup ROS_DISTRO=$_vrs_distro' there first" >&2
    fi
    _vrs_ok=0
else
    _vrs_ok=1
fi
if [ "$_vrs_ok" = 0 ]; then
    [ "$_vrs_nounset" = 1 ] && set -u
    unset _vrs_root _vrs_nounset _vrs_distro _vrs_suffix _vrs_ok
    return 1 2>/dev/null || exit 1
fi

_vrs_strip() {  # _vrs_strip VAR: take this checkout's venvs and workspaces out of the path list VAR
    local entry parts=() kept=()
    [ -n "${!1:-}" ] || return 0
    IFS=: read -r -a parts <<<"${!1}"
    for entry in "${parts[@]}"; do
        case ${entry#"$_vrs_root"/} in
            "$entry") kept+=("$entry") ;;  # not inside the checkout
            .venv | .venv/* | .venv-jazzy | .venv-jazzy/* | install | install/* | install-jazzy | \
                install-jazzy/* | build | build/* | build-jazzy | build-jazzy/*) ;;
            *) kept+=("$entry") ;;
        esac
    done
    if [ ${#kept[@]} = 0 ]; then
        unset "$1"
    else
        local IFS=:
        export "$1=${kept[*]}"
    fi
}
_vrs_prepend() {  # _vrs_prepend VAR DIR: put DIR first in the path list VAR, once
    local current="${!1:-}"
    case ":$current:" in *":$2:"*) ;; *) export "$1=$2${current:+:$current}" ;; esac
}
_vrs_append() {   # _vrs_append VAR DIR: put DIR last in the path list VAR, once
    local current="${!1:-}"
    case ":$current:" in *":$2:"*) ;; *) export "$1=${current:+$current:}$2" ;; esac
}

# A project environment already here (either distribution) leaves nothing behind.
for _vrs_var in PATH PYTHONPATH LD_LIBRARY_PATH AMENT_PREFIX_PATH CMAKE_PREFIX_PATH COLCON_PREFIX_PATH; do
    _vrs_strip "$_vrs_var"
done
# the wheels' bootstrap puts the venv's libraries on LD_LIBRARY_PATH in the next python
unset _ROS_WHEELS_BOOTSTRAP_COMPLETE

# shellcheck disable=SC1090
. "$_vrs_root/.venv$_vrs_suffix/bin/activate"
# shellcheck disable=SC1090
. "$_vrs_root/install$_vrs_suffix/setup.bash"

_vrs_prepend PATH "$_vrs_root/install$_vrs_suffix/vehicle_roll_sim/lib/vehicle_roll_sim"
# The wheels install ROS packages into the venv prefix; CMake and ament look there too.
_vrs_append AMENT_PREFIX_PATH "$_vrs_root/.venv$_vrs_suffix"
_vrs_append CMAKE_PREFIX_PATH "$_vrs_root/.venv$_vrs_suffix"

export VRS_ROOT="$_vrs_root"
export VRS_ENV_DISTRO="$_vrs_distro"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp

[ "$_vrs_nounset" = 1 ] && set -u
unset -f _vrs_strip _vrs_prepend _vrs_append
unset _vrs_root _vrs_nounset _vrs_distro _vrs_suffix _vrs_ok _vrs_var
