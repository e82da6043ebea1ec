# episodic-kb — set-up, demo, tests, benchmarks. `make demo` and `make test` work on a fresh machine.
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
SWIPL_PKG := swi-prolog-nox
SWIPL_PIN := 9.0.4+dfsg-2
SWIPL_MAJOR_MINOR := 9.0
DEMO_DIR ?= kb-data

.PHONY: setup prolog venv native float-digits demo test bench clean

setup: prolog browser-deps venv native

prolog:
	@if swipl --version 2>/dev/null | grep -q "version $(SWIPL_MAJOR_MINOR)\."; then \
	  echo "SWI-Prolog: $$(swipl --version)"; \
	else \
	  echo "Installing SWI-Prolog $(SWIPL_PIN) ($(SWIPL_PKG)) from the OS packages"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  ( $$SUDO apt-get install -y -qq --no-install-recommends $(SWIPL_PKG)=$(SWIPL_PIN) || \
	    $$SUDO apt-get install -y -qq --no-install-recommends $(SWIPL_PKG) ) >/dev/null && \
	  swipl --version | grep -q "version $(SWIPL_MAJOR_MINOR)\." || \
	  { echo "Error: expected SWI-Prolog $(SWIPL_MAJOR_MINOR).x, got: $$(swipl --version 2>&1)"; exit 1; }; \
	fi

$(BIN)/python:
	@$(PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 11), f"expected Python 3.11, got {sys.version}"'
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	@touch $@

venv: $(VENV)/.installed

# The C pose lookups for actor_pose/4 (queries/native); without them the engine uses ctypes.
NATIVE_SO := queries/native/_build/kb_pose.so
$(NATIVE_SO): queries/native/kb_pose.c
	@mkdir -p $(dir $@)
	gcc -O2 -Wall -shared -fPIC -I/usr/lib/swi-prolog/include -o $@ $<

# The C page writer of query answers (queries/answer_native); without it answer_json.pl writes them.
# Its floats' JSON digits come from {fmt}'s Dragonbox where {fmt}'s header is installed (the
# float-digits target) and it builds (fmt::detail::dragonbox::to_decimal() is {fmt} 9's), else from
# snprintf() and strtod() round trips (the same text, slower).
ANSWER_SO := queries/answer_native/_build/kb_answer.so
ANSWER_DIR := queries/answer_native
FMT_H := /usr/include/fmt/format.h
$(ANSWER_SO): $(ANSWER_DIR)/kb_answer.c $(ANSWER_DIR)/kb_answer_cbor.c $(ANSWER_DIR)/kb_answer_keep.c \
              $(ANSWER_DIR)/kb_answer_float.c $(ANSWER_DIR)/kb_answer_marshal.c $(ANSWER_DIR)/kb_answer_dtoa.cc \
              $(wildcard $(FMT_H)) | float-digits
	@mkdir -p $(dir $@)
	@if [ -f $(FMT_H) ] && ( set -x; g++ -O2 -Wall -fPIC -c -o $(dir $@)kb_answer_dtoa.o $(ANSWER_DIR)/kb_answer_dtoa.cc && \
	    gcc -O2 -Wall -shared -fPIC -DKB_SHORTEST_DIGITS -I/usr/lib/swi-prolog/include -o $@ $< \
	        $(dir $@)kb_answer_dtoa.o -lfmt -lstdc++ ); then \
	  true; \
	else \
	  echo "{fmt} not installed, or its Dragonbox not found: the page writer's floats go through snprintf()"; \
	  set -x; gcc -O2 -Wall -shared -fPIC -I/usr/lib/swi-prolog/include -o $@ $<; \
	fi

# {fmt} (the page writer's float digits: Dragonbox) from the OS packages; a failed install leaves the
# writer on snprintf().
float-digits:
	@if [ -f $(FMT_H) ]; then \
	  echo "{fmt}: $$(dpkg-query -W -f='$${Version}' libfmt-dev 2>/dev/null || echo installed)"; \
	else \
	  echo "Installing libfmt-dev from the OS packages"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  ( $$SUDO apt-get update -qq && \
	    $$SUDO apt-get install -y -qq --no-install-recommends libfmt-dev >/dev/null ) || \
	  echo "Warning: expected libfmt-dev to install, it did not: the page writer uses snprintf()"; \
	fi

native: float-digits $(NATIVE_SO) $(ANSWER_SO)

demo: setup
	$(BIN)/kb --data-dir $(DEMO_DIR) ingest tests/data/robcog-2016 tests/data/robcog-rvys
	$(BIN)/kb --data-dir $(DEMO_DIR) episodes
	@echo "--- where was each bowl before it was grasped, on which surface (the literature's query):"
	$(BIN)/kb --data-dir $(DEMO_DIR) query "subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime), type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object), occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'), property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface), not(Object==Surface), time_between(GraspStart, TouchStart, TouchEnd)"
	@echo "--- the right hand of RvYS at the start and at the last timepoint:"
	$(BIN)/kb --data-dir $(DEMO_DIR) query "member(T, [0.0, 'timepoint_5.742653']), actor_pose('RvYS', 'RightHand_uNGy', T, Pose)"
	@echo "--- the simulated VR demonstrator: the robot's kitchens and 10 LikeReal table settings:"
	$(BIN)/kb --data-dir $(DEMO_DIR) demo-data kitchens --out demo-logs/kitchens --ingest
	$(BIN)/kb --data-dir $(DEMO_DIR) demo-data generate LikeReal --limit 10 --out demo-logs --ingest
	@echo "--- where the robot should look for the bowl in its kitchen, and how to grasp it:"
	$(BIN)/kb --data-dir $(DEMO_DIR) params object_likely_location --object bowl --env robot_similar --batch LikeReal --top 3
	$(BIN)/kb --data-dir $(DEMO_DIR) params grasp --object cup --env robot_similar --batch LikeReal
	@echo "--- the PR2 sets the table 3 times in PyBullet, asking the service; each run is logged as a robot episode:"
	$(BIN)/kb --data-dir $(DEMO_DIR) experiment run Pr2VrSimLikeReal --runs 3 --jobs 1 --out demo-results
	@echo "--- the robot's own experience: its grasp attempts in the first run"
	$(BIN)/kb --data-dir $(DEMO_DIR) query "occurs('Pr2VrSimLikeReal_000', E, S, _), type(E, 'PickingUp'), property(E, armUsed, Arm), property(E, graspUsed, Grasp), property(E, taskSuccess, Success)"
	@echo "--- models learned from those episodes (kb learn):"
	$(BIN)/kb --data-dir $(DEMO_DIR) learn --prefix Pr2VrSimLikeReal_ --rules 4
	@echo "--- the console: open http://127.0.0.1:8000/ (Ctrl-C stops the service)"
	$(BIN)/kb --data-dir $(DEMO_DIR) serve --host 127.0.0.1 --port 8000

# Type-check every package (settings in pyproject.toml), then run the tests.
test: setup
	$(BIN)/python -m mypy ontology kb queries learners server sim
	$(BIN)/python -m pytest -q

# wrk, the load generator of bench/bench_http.py (C, epoll: it leaves the cores to the service).
.PHONY: bench-deps
bench-deps:
	@if command -v wrk >/dev/null; then \
	  echo "wrk: $$(wrk -v 2>&1 | head -1)"; \
	else \
	  echo "Installing wrk (the HTTP load generator) from the OS packages"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  ( $$SUDO apt-get update -qq && $$SUDO apt-get install -y -qq --no-install-recommends wrk >/dev/null ) || \
	  echo "Warning: expected to install wrk, could not; bench/bench_http.py falls back to Python clients"; \
	fi

bench: setup bench-deps
	$(BIN)/python bench/bench_rawdata.py
	$(BIN)/python bench/bench_neem.py
	$(BIN)/python bench/bench_query.py
	$(BIN)/python bench/bench_sparql.py
	$(BIN)/python bench/bench_memory.py
	$(BIN)/python bench/bench_params.py
	$(BIN)/python bench/bench_demo.py
	$(BIN)/python bench/bench_sim.py
	$(BIN)/python bench/bench_reach.py
	$(BIN)/python bench/bench_experiment.py
	$(BIN)/python bench/bench_learned.py
	$(BIN)/python bench/fuzz_readers.py
	$(BIN)/python bench/bench_http.py --seconds 20 --rounds 12 --workers 2

clean:
	rm -rf $(VENV) kb-data demo-logs demo-results .pytest_cache .mypy_cache

.PHONY: assets browser-deps

# The console's browser libraries (three.js), minified into server/static/vendor/ (committed).
assets:
	@command -v npm >/dev/null || { echo "Error: expected npm (Node.js 18 or later) to rebuild server/static/vendor, got none; install the nodejs and npm packages"; exit 1; }
	cd server/console && npm ci --no-audit --no-fund && node vendor.mjs

# Chromium and chromedriver for the browser tests (tests/browser), from the OS packages.
browser-deps:
	@if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then \
	  echo "Chromium: $$(/usr/bin/chromedriver --version)"; \
	else \
	  echo "Installing chromium and chromium-driver from the OS packages"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  $$SUDO apt-get install -y -qq --no-install-recommends chromium chromium-driver >/dev/null && \
	  /usr/bin/chromedriver --version || \
	  { echo "Error: expected /usr/bin/chromium and /usr/bin/chromedriver after installing, got none"; exit 1; }; \
	fi
