# Two commands for a new user on a fresh machine:
#   make demo   create .venv, install, evaluate the shipped agents against the baselines, write a
#               table, a figure and a video
#   make test   create .venv, install, run the test suite
#   (make test-fast: the same without the slow training, optimizer and sweep tests;
#    make lint: ruff check, which CI runs before the tests;
#    make docs: the documentation site in site/, strict: a broken reference fails)
VENV ?= .venv
PY := $(VENV)/bin/python
EXTRAS ?= train,plots,dev,optimal,ray,zoo,video,docs
# Index to install torch from. Empty (default): pip's own index, whose Linux x86_64 torch wheel
# is the CUDA build (several GB, with the nvidia-* wheels); on macOS and Windows it is CPU-only.
# For the CPU-only Linux wheel: make TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu
TORCH_INDEX_URL ?=

.PHONY: install lint demo test test-fast bench figures docs

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# the pinned torch first, from TORCH_INDEX_URL when given (see above)
	$(PY) -m pip install -q torch==2.13.0 $(if $(TORCH_INDEX_URL),--index-url $(TORCH_INDEX_URL))
	$(PY) -m pip install -q -e ".[$(EXTRAS)]"
	touch $@

install: $(VENV)/.installed

lint: install
	$(VENV)/bin/ruff check gym_libration agents tests scripts

demo: install
	$(VENV)/bin/libration demo --out results

test: install
	$(PY) -m pytest

# development loop: everything but the training, optimizer and sweep tests (CI runs `make test`)
test-fast: install
	$(PY) -m pytest -m "not slow"

bench: install
	$(PY) scripts/benchmark.py

figures: install
	$(PY) scripts/reproduce_figures.py --out docs/figures

# the documentation site (README, docs/*.md, CHANGELOG, the env manual, the API reference from the
# docstrings) in site/; strict: a warning or a broken reference fails (tests/test_docs_site.py too)
docs: install
	$(VENV)/bin/mkdocs build --strict
