# softinduct: the two commands a user needs are `make run` and `make test`; both bootstrap.
.PHONY: setup test test-timing test-fast run bench lint clean

VENV := .venv
PY := $(VENV)/bin/python

setup:
	@bash tools/bootstrap.sh

test: setup
	$(PY) -m pytest

test-timing: setup
	$(PY) -m pytest -m timing

test-fast: setup
	$(PY) -m pytest -m "not slow"

# The main job: the revolute-joint experiment through the real ROS graph (README).
# make run ARGS=--full plays the seed's whole protocol; see softinduct experiment --help.
run: setup
	$(VENV)/bin/softinduct experiment revolute $(ARGS)

# Latency, loss, CPU and throughput of the graph (docs/performance.md); make bench ARGS=--quick.
bench: setup
	$(VENV)/bin/softinduct bench $(ARGS)

lint: setup
	$(VENV)/bin/ruff check softinduct_ros test

clean:
	rm -rf $(VENV) .build build install log
