# The two commands a user needs: `make demo` and `make test` (the whole suite, as CI runs it);
# `make test-fast` is the edit loop (everything but the tests marked slow).
# All create .venv and install the project (editable) on first use.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test test-fast bench docs figure clean bytecode kernels

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,plot,hydro]'
	touch $(STAMP)

# the project's byte code, compiled once and kept: an environment that sets PYTHONDONTWRITEBYTECODE
# (this machine's does) otherwise makes every process compile every project module at import, and
# a run starts six (importing the four nodes: 0.80 s from source, 0.62 s from byte code); up to
# date it takes ~0.2 s
bytecode: $(STAMP)
	@PYTHONDONTWRITEBYTECODE= $(PY) -m compileall -q -x '/(\.venv|node_modules|\.git)/' . > /dev/null

# the plant's and the controllers' numba kernels compiled into their on-disk cache once, before the
# suite's two workers start: on a fresh clone each worker otherwise compiles them itself, at the
# same time (41 s of CPU each on this 2-core machine); from the cache it takes ~1.5 s
kernels: $(STAMP)
	@$(PY) -c "from revolt_model import warm_up; from control_common import linalg; warm_up(); linalg.warm_up()"

# the flagship run, one process per node, recorded into runs/demo/ (replaced by the next demo),
# then its figures (the README's picture is runs/demo/figures/spreader_vs_container.png)
DEMO_RUN := runs/demo
demo: $(STAMP) bytecode
	$(VENV)/bin/loading_run --scenario integrated --run-dir $(DEMO_RUN) --bag $(DEMO_RUN)/integrated.mcap
	$(VENV)/bin/bag_plot $(DEMO_RUN)/integrated.mcap --out $(DEMO_RUN)/figures > /dev/null
	@echo "figures: $(DEMO_RUN)/figures (the flagship: $(DEMO_RUN)/figures/spreader_vs_container.png)"

# pytest, allowed to keep its assertion-rewritten test modules in tests/__pycache__ (as `bytecode`
# does for the project): with PYTHONDONTWRITEBYTECODE set it rewrites every test module at every
# collection, about half of the ~10 s a collection takes, in each worker and in each half
PYTEST := PYTHONDONTWRITEBYTECODE= $(PY) -m pytest

# the whole suite: the tests that start no ROS graph on two workers (pytest-xdist, a test file
# to a worker, or a group of files that share one run: tests/conftest.py), then, alone, the tests marked `graph` or `serial` (node graphs, real-time pacing,
# wall-clock waits: another worker's CPU made them late, 2 of 4 fresh-clone runs red when the
# whole suite ran on two); tests/conftest.py fails a graph test that is not marked; the files go
# to the workers heaviest first (tests/helpers/schedule.py; --no-loadscope-reorder keeps that order
# instead of xdist's most-tests-first, which left the long single runs for the end)
test: $(STAMP) bytecode kernels
	$(PYTEST) -q -n 2 --dist loadgroup --no-loadscope-reorder --durations=10 -m "not graph and not serial"
	$(PYTEST) -q --durations=10 -m "graph or serial"

# the edit loop: the same split without the tests marked `slow`
test-fast: $(STAMP) bytecode kernels
	$(PYTEST) -q -n 2 --dist loadgroup --no-loadscope-reorder --durations=10 -m "not slow and not graph and not serial"
	$(PYTEST) -q --durations=10 -m "(graph or serial) and not slow"

bench: $(STAMP) bytecode
	$(PY) -m bench

# the documentation site (mkdocs.yml, docs/) into site/, every warning an error: a broken link,
# a missing anchor or a page left out of the nav fails the build (tests/test_docs_site.py too)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site

# docs/img/flagship.png, the README's picture: the flagship scenario (the one `make demo` runs)
# recorded in one process (the same bag as the node graph's), drawn by bag_plot, its
# spreader-against-container figure kept
FIGURE_RUN := out/figure
figure: $(STAMP) bytecode
	mkdir -p $(FIGURE_RUN) docs/img
	$(VENV)/bin/loading_run --scenario integrated --in-process --quiet --bag $(FIGURE_RUN)/integrated.mcap
	$(VENV)/bin/bag_plot $(FIGURE_RUN)/integrated.mcap --out $(FIGURE_RUN)/figures
	cp $(FIGURE_RUN)/figures/spreader_vs_container.png docs/img/flagship.png

clean:
	rm -rf $(VENV) build *.egg-info site
