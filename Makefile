# softinduct: the two commands a user needs are `make run` and `make test`; both bootstrap.
.PHONY: setup test test-fast run lint clean

VENV := .venv
PY := $(VENV)/bin/python

setup:
	@bash tools/bootstrap.sh

test: setup
	$(PY) -m pytest

test-fast: setup
	$(PY) -m pytest -m "not slow"

run: setup
	@echo "make run: the closed-loop revolute-joint experiment arrives with the controller and launcher issues (#7, #9)."
	@echo "Until then 'make test' exercises what has landed; see README.md."
	@exit 1

lint: setup
	$(VENV)/bin/ruff check softinduct_ros test

clean:
	rm -rf $(VENV) .build build install log
