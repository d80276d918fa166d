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

test: $(STAMP)
	$(PY) -m pytest -q

test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) build *.egg-info
