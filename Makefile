# Playroom: `make play` runs the main job, `make test` the whole suite. Both set up .venv when missing.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: setup play test test-slow test-all lint bench catalogue clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Playroom needs Python >= 3.11"'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

# A live session: an embedded agent server, the terminal prompt, and the Rerun web viewer (URL printed).
play: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom play

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

test: $(STAMP) lint
	$(BIN)/python -m pytest -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

test-all: $(STAMP) lint
	$(BIN)/python -m pytest -q -m 'slow or not slow'

bench: $(STAMP)
	$(BIN)/playroom bench sim --json

catalogue: $(STAMP)
	$(BIN)/playroom sim catalogue --out out/catalogue.png

clean:
	rm -rf out .pytest_cache .ruff_cache
