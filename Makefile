# The two commands a user needs: `make demo` and `make test` (the whole suite, as CI runs it);
# `make test-fast` is the edit loop (everything but the tests marked slow).
# All create .venv and install the project (editable) on first use.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test test-fast bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,plot,hydro]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/loading_run --scenario integrated

# the whole suite on one worker: on two (pytest-xdist) it took 10.6 min instead of 17.8, but the
# other worker's CPU made wall-clock-tight graph tests late (2 of 4 fresh-clone runs red), so CI
# runs it serially
test: $(STAMP)
	$(PY) -m pytest -q

# the edit loop on two workers (pytest-xdist, a test file to a worker), then, alone, the tests
# marked `serial` (real-time pacing, 0.2 s command timeouts)
test-fast: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile -m "not slow and not serial"
	$(PY) -m pytest -q -m "serial and not slow"

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) build *.egg-info
