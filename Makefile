# vehicle_roll_sim: make setup | make test | make demo | make lint | make bench | make lock | make clean
# `make setup` is idempotent and takes seconds when nothing changed; every other target
# depends on it. Commands run in the project environment (env.sh) via scripts/in-env.

SHELL := /bin/bash
.DEFAULT_GOAL := test

VENV_PY := $(CURDIR)/.venv/bin/python
IN_ENV := $(CURDIR)/scripts/in-env

# DDS stays on this machine, whatever the caller's environment says.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export RMW_IMPLEMENTATION := rmw_fastrtps_cpp

.PHONY: setup lint test bench demo lock clean

setup:
	@bash scripts/setup.sh

# mypy: the ROS-free core (pyproject.toml), then the typed test and build helpers.
TYPED_HELPERS := test/ros_helpers.py test/_dds_peer.py test/conftest.py test/test_interfaces_dds.py \
                 scripts/*.py

lint: setup
	@$(IN_ENV) ruff check .
	@$(IN_ENV) mypy
	@$(IN_ENV) mypy $(TYPED_HELPERS)

test: lint
	@$(IN_ENV) pytest

bench: setup
	@$(VENV_PY) -c 'import vehiclemodels' 2>/dev/null || $(VENV_PY) -m pip install --quiet --disable-pip-version-check -r requirements-bench.txt -c requirements-lock.txt
	@mkdir -p results
	@$(IN_ENV) vrs bench --json > results/bench.json.tmp || { rm -f results/bench.json.tmp; exit 1; }
	@mv results/bench.json.tmp results/bench.json
	@cat results/bench.json

# The whole pipeline through ROS on the bundled benchmark: simulate, tune with two sim
# nodes and a tuner node, replay and record, CarSim section, results/report.html.
# FULL=1 runs the paper's 500 generations.
demo: setup
	@mkdir -p results
	@$(IN_ENV) python -m vehicle_roll_sim.demo --out results

lock: setup
	@bash scripts/setup.sh lock

clean:
	rm -rf build install log .venv .mypy_cache .ruff_cache .pytest_cache .*-setup.log .setup.lock
