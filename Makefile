# Playroom: `make play` runs the main job, `make test` the whole suite. Both set up .venv when missing.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: setup play test test-slow test-all lint bench catalogue bundled-policy clean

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

# Reproduces the bundled policy from scratch: 800 scripted demonstrations, `small` B·A BC, the probe table,
# then copies the checkpoint into training/policies/default. Hours on 2 CPU cores (README "The agent").
DEMO_PROMPTS := go lift "position object" "question about colour" "question about existence" count
BUNDLED_RUN := runs/bundled_small_ba_v2
BUNDLED_STEP ?= 7500
bundled-policy: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom generate --episodes 300 --out runs/demos --workers 2 --seed 11 --prompts $(DEMO_PROMPTS)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom generate --episodes 500 --out runs/demos2 --workers 2 --seed 12 --prompts $(DEMO_PROMPTS)
	OMP_NUM_THREADS=2 $(BIN)/playroom train configs/train/bundled_small_ba.yaml --steps $(BUNDLED_STEP)
	$(BIN)/playroom eval probes --solver $(BUNDLED_RUN)/checkpoints/step_$$(printf %08d $(BUNDLED_STEP)) \
		--episodes 20 --seed 1 --json > $(BUNDLED_RUN)/probes.json
	$(BIN)/python tools/bundle_policy.py $(BUNDLED_RUN)/checkpoints/step_$$(printf %08d $(BUNDLED_STEP)) \
		--probes $(BUNDLED_RUN)/probes.json

clean:
	rm -rf out .pytest_cache .ruff_cache
