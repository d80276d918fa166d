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

# two pytest workers (pytest-xdist), a test file to a worker (its session fixtures run once):
# the suite is mostly single-threaded CPU, and CI's machine, like this one, has 2 cores; then,
# alone, the tests marked `serial` (wall-clock tight: another test's CPU made them late)
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile -m "not serial"
	$(PY) -m pytest -q -m serial

test-fast: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile -m "not slow and not serial"
	$(PY) -m pytest -q -m "serial and not slow"

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) build *.egg-info
