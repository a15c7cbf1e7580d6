# shellcheck shell=bash
# The project environment on ROS 2 Jazzy:   . ./env-jazzy.sh   (from any directory)
# .venv-jazzy and install-jazzy/ (run `make setup ROS_DISTRO=jazzy` once first); otherwise
# exactly env.sh, which this sources with VRS_ROS_DISTRO=jazzy.
# shellcheck disable=SC1091
VRS_ROS_DISTRO=jazzy . "$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd -P)/env.sh"
