# Playroom: `make play` runs the main job, `make test` the whole suite. Both set up .venv when missing.
# `make help` lists every target; the research runs live in experiments.mk (included at the end).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
# No MUJOCO_GL here: the `playroom` command defaults it to egl (sim/__init__.py) before MuJoCo is imported.

.PHONY: help setup chromium play test test-slow test-all lint bench catalogue bundled-policy bundled-setter \
	budget-policy eval-model bundled-eval-model clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Playroom needs Python >= 3.11"'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

# Each target's `## ` comment is its line in `make help`.
help: ## list every target with what it does
	@echo 'User targets (Makefile):'
	@awk -F ':.*## ' '/^[a-z][a-z0-9-]*:.*## / {printf "  %-16s %s\n", $$1, $$2}' Makefile
	@echo 'Research runs (experiments.mk; hours each on 2 CPU cores; results in docs/experiments/):'
	@awk -F ':.*## ' '/^[a-z][a-z0-9-]*:.*## / {printf "  %-16s %s\n", $$1, $$2}' experiments.mk

setup: $(STAMP) chromium ## create .venv, install Playroom and its dev tools (every target does this first), and Chromium

# Debian's Chromium for the real-browser tests (tests/browser_testlib.py), installed before pytest starts:
# apt-get runs only when $(CHROMIUM) is missing and we are root (or sudo needs no password). Where it cannot be
# installed this says why and the run goes on: pytest's summary then names the browser tests it skipped
# (tests/conftest.py). A test never installs anything.
CHROMIUM ?= /usr/bin/chromium
APT_GET ?= apt-get
chromium: ## Debian's Chromium for the browser tests, when missing (apt-get install chromium)
	@if test -x $(CHROMIUM); then exit 0; fi; \
	if test "$$(id -u)" = 0; then sudo=; elif sudo -n true 2>/dev/null; then sudo="sudo -n"; \
	else echo "make chromium: no $(CHROMIUM), and apt-get needs root: the browser tests will be skipped" \
		"(as root: $(APT_GET) install chromium)"; exit 0; fi; \
	if ! command -v $(APT_GET) >/dev/null; then \
		echo "make chromium: no $(CHROMIUM) and no $(APT_GET): the browser tests will be skipped"; exit 0; fi; \
	echo "make chromium: installing Debian's chromium for the browser tests ($(APT_GET) install chromium)"; \
	if DEBIAN_FRONTEND=noninteractive $$sudo $(APT_GET) update -qq && \
		DEBIAN_FRONTEND=noninteractive $$sudo $(APT_GET) install -y -qq --no-install-recommends chromium \
		&& test -x $(CHROMIUM); then echo "make chromium: installed $(CHROMIUM)"; \
	else echo "make chromium: could not install chromium: the browser tests will be skipped"; fi

# A live session: an embedded agent server, the terminal prompt, and the Rerun web viewer (URL printed).
play: $(STAMP) ## a live session with the bundled agent: terminal prompt and Rerun web viewer
	$(BIN)/playroom play

lint: $(STAMP) ## ruff (lint and format check) and the import-linter contracts (the dependency rule)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports

test: $(STAMP) chromium lint ## lint, then the test suite without the slow tests
	$(BIN)/python -m pytest -q

test-slow: $(STAMP) chromium ## only the slow end-to-end tests
	$(BIN)/python -m pytest -q -m slow

test-all: $(STAMP) chromium lint ## lint, then every test, slow ones included
	$(BIN)/python -m pytest -q -m 'slow or not slow'

bench: $(STAMP) ## simulation benchmark, as JSON
	$(BIN)/playroom bench sim --json

catalogue: $(STAMP) ## a contact sheet of every object and piece of furniture: out/catalogue.png
	$(BIN)/playroom sim catalogue --out out/catalogue.png

# Shared by the recipes below and by experiments.mk. Generation uses every core (episode i is a function of
# the seed and i, so the worker count changes nothing but the speed); training uses CUDA when torch sees
# one (`TrainConfig.device: auto`), so on a GPU machine `make bundled-policy` is the same recipe, faster.
WORKERS ?= $(shell nproc 2>/dev/null || echo 2)
DEMO_PROMPTS := go lift "position object" "question about colour" "question about existence" count
# $(call demos,DIR,EPISODES,SEED): scripted demonstrations of the six probe-task games (resumable), with
# phrase answers ("it is red"), as every recipe below was measured (`playroom generate` says the word alone
# by default since docs/experiments/solver-competence.md, "Answer words").
demos = $(BIN)/playroom generate --episodes $(2) --out $(1) --workers $(WORKERS) --seed $(3) \
	--answers phrase --prompts $(DEMO_PROMPTS)
# $(call stage,CONFIG,RUN): trains a config to its end, resuming RUN if a call was interrupted.
stage = test -f $(2)/FINISHED || { if test -f $(2)/checkpoints/last; then src="--resume $(2)"; \
	else src=$(1); fi; OMP_NUM_THREADS=$(THREADS) $(BIN)/playroom train $$src && touch $(2)/FINISHED; }
THREADS ?= 2
# $(call probes,RUN,SEED,SUFFIX,ARGS): the probe table of RUN's last checkpoint into RUN/probes_SUFFIX.json.
probes = test -s $(1)/probes_$(3).json || $(BIN)/playroom eval probes --solver \
	$(1)/checkpoints/$$(cat $(1)/checkpoints/last) --episodes 20 --seed $(2) $(4) --json > $(1)/probes_$(3).json

# Reproduces the bundled solver end to end (docs/experiments/bundled-policy.md), resuming wherever an
# interrupted call stopped (generation skips finished episodes, training resumes from its last checkpoint, a
# finished stage or probe file is not redone): 800 demonstrations (seeds 11, 12), `small` B·A BC for 7,500
# steps (`bundled_small_ba.yaml`, ~4 h on 2 cores), the probe table (fixed wording, seeds 1 and 2; the
# paraphrased wording and the orange-duck variant, seed 1), then the checkpoint is copied into
# training/policies/default with its provenance. Demonstrations regenerated with today's scripted solver and
# sampler differ from those the bundled weights saw (docs/experiments/solver-competence.md).
BUNDLED_RUN := runs/bundled_small_ba_v2
bundled-policy: $(STAMP) ## rebuild the bundled solver (demonstrations, BC, probes, bundling; hours)
	$(call demos,runs/demos,300,11)
	$(call demos,runs/demos2,500,12)
	$(call stage,configs/train/bundled_small_ba.yaml,$(BUNDLED_RUN))
	for s in 1 2; do $(call probes,$(BUNDLED_RUN),$$s,s$$s,) || exit 1; done
	$(call probes,$(BUNDLED_RUN),1,varied_s1,--wording varied)
	$(call probes,$(BUNDLED_RUN),1,orange_duck_s1,--held-out 'orange:rubber duck')
	$(BIN)/python tools/bundle_policy.py $(BUNDLED_RUN)/checkpoints/$$(cat $(BUNDLED_RUN)/checkpoints/last) \
		--probes $(BUNDLED_RUN)/probes_s1.json

# The bundled recipe inside one time budget on whatever machine runs it (tools/budget_recipe.py): generating
# on every core for BUDGET_SHARE of BUDGET_MIN minutes, then training from scratch (CUDA when torch sees one,
# bf16 where native) for the rest, then the probes (seeds 1 and 2) and a playable policy directory,
# runs/budget/policy (`playroom play --policy runs/budget/policy`). Resumes phase by phase. BUDGET_SET passes
# recipe overrides, e.g. BUDGET_SET="--set batch_size=64 --set lr=6e-4" for a GPU.
BUDGET_MIN ?= 60
BUDGET_SHARE ?= 0.3
BUDGET_SET ?=
budget-policy: $(STAMP) ## generate, then train, inside BUDGET_MIN minutes; probe; runs/budget/policy
	$(BIN)/python tools/budget_recipe.py --minutes $(BUDGET_MIN) --generate-share $(BUDGET_SHARE) \
		--out runs/budget $(BUDGET_SET)

# Reproduces the bundled setter (docs/experiments/bundled-setter.md): 600 fresh demonstrations, the bundled
# solver fine-tuned on their setter trajectories for 90 minutes, 60 setter-offline episodes (agent setter,
# idle solver) for its metrics, then copies the checkpoint into training/policies/default_setter. ~2 h on 2
# CPU cores.
SETTER_RUN := runs/bundled_small_setter
bundled-setter: $(STAMP) ## rebuild the bundled setter (BC on setter data, its metrics, bundling; ~2 h)
	$(call demos,runs/demos3,300,14)
	$(call demos,runs/demos4,300,15)
	$(call demos,runs/demos_val,25,16)
	OMP_NUM_THREADS=2 $(BIN)/playroom train configs/train/bundled_small_setter.yaml
	$(BIN)/playroom generate --type setter-offline --setter-policy \
		$(SETTER_RUN)/checkpoints/$$(cat $(SETTER_RUN)/checkpoints/last) --episodes 60 --seed 20 --workers 2 \
		--max-seconds 30 --stop-at-verdict --out $(SETTER_RUN)/setter_offline --prompts $(DEMO_PROMPTS)
	$(BIN)/playroom eval setter $(SETTER_RUN)/setter_offline --json > $(SETTER_RUN)/setter.json
	$(BIN)/python tools/bundle_policy.py $(SETTER_RUN)/checkpoints/$$(cat $(SETTER_RUN)/checkpoints/last) \
		--role setter --setter-metrics $(SETTER_RUN)/setter.json --prompts $(DEMO_PROMPTS)

# Reproduces the README's evaluation model (docs/experiments/evaluation-model.md): 3,200 labelled episodes of
# the scripted-quality solvers (seeds 1, 3, 5, 7) and 100 of the bundled agent (seed 6), the bundled agent's
# ResNet as the frozen frame encoder, then scores it on held-out episodes (seed 2: 50 per solver; seeds 4 and
# 9: the bundled agent). ~2 h on 2 cores.
EVAL_DATA := out/eval_data
EVAL_MODEL := out/eval_model/agentvis
# Models averaged (`--ensemble`): 5 (default) gives the README's ensemble row (held-out 0.862), 1 its
# single-model rows.
EVAL_ENSEMBLE ?= 5
eval-model: $(STAMP) ## rebuild and score the evaluation model (labelled episodes, training, scores; ~2 h)
	for s in 1 3 5 7; do $(BIN)/playroom eval model generate --episodes 800 \
		--out $(EVAL_DATA)/train_s$$s --seed $$s --workers 2 || exit 1; done
	$(BIN)/playroom eval model generate --episodes 350 --out $(EVAL_DATA)/heldout_s2 --seed 2 --workers 2
	$(BIN)/playroom eval model generate --episodes 75 --out $(EVAL_DATA)/agent_default_s4 --seed 4 --agents default --workers 2
	for s in 6 9; do $(BIN)/playroom eval model generate --episodes 100 \
		--out $(EVAL_DATA)/agent_default_s$$s --seed $$s --agents default --workers 2 || exit 1; done
	$(BIN)/playroom eval model train $(EVAL_DATA)/train_s1 $(EVAL_DATA)/train_s3 $(EVAL_DATA)/train_s5 \
		$(EVAL_DATA)/train_s7 $(EVAL_DATA)/agent_default_s6 --out $(EVAL_MODEL) --steps 3000 --lr 1e-3 \
		--agent-vision training/policies/default --set num_frames=32 --ensemble $(EVAL_ENSEMBLE) \
		--held-out $(EVAL_DATA)/heldout_s2
	$(BIN)/playroom eval model score $(EVAL_MODEL) $(EVAL_DATA)/heldout_s2 $(EVAL_DATA)/agent_default_s4 \
		$(EVAL_DATA)/agent_default_s9 --json > $(EVAL_MODEL)/score_all.json

# The bundled evaluation model (training/policies/eval_model; `playroom eval sessions` and `eval report` use it
# for episodes nothing else judged): `make eval-model`'s recipe on episodes of all 17 judged games (`--games
# all`, the five judged since issue 26 included) and twice the bundled agent's rollouts in training, held out
# on 350 scripted-quality episodes and 200 of the bundled agent, then copied in with its provenance. Hours on
# 2 cores (the agent's rollouts are the slow part).
EVAL18_DATA := out/eval_data18
EVAL18_MODEL := out/eval_model/bundled
bundled-eval-model: $(STAMP) ## rebuild the bundled evaluation model (all judged games; hours)
	for s in 1 3 5 7; do $(BIN)/playroom eval model generate --episodes 800 --games all \
		--out $(EVAL18_DATA)/train_s$$s --seed $$s --workers 2 || exit 1; done
	$(BIN)/playroom eval model generate --episodes 350 --games all --out $(EVAL18_DATA)/heldout_s2 --seed 2 --workers 2
	for s in 6 8 4 9; do $(BIN)/playroom eval model generate --episodes 100 --games all --agents default \
		--out $(EVAL18_DATA)/agent_default_s$$s --seed $$s --workers 2 || exit 1; done
	$(BIN)/playroom eval model train $(EVAL18_DATA)/train_s1 $(EVAL18_DATA)/train_s3 $(EVAL18_DATA)/train_s5 \
		$(EVAL18_DATA)/train_s7 $(EVAL18_DATA)/agent_default_s6 $(EVAL18_DATA)/agent_default_s8 \
		--out $(EVAL18_MODEL) --steps 3000 --lr 1e-3 --agent-vision training/policies/default \
		--set num_frames=32 --ensemble 5 --held-out $(EVAL18_DATA)/heldout_s2 $(EVAL18_DATA)/agent_default_s4 \
		$(EVAL18_DATA)/agent_default_s9
	$(BIN)/playroom eval model score $(EVAL18_MODEL) $(EVAL18_DATA)/agent_default_s4 $(EVAL18_DATA)/agent_default_s9 \
		--json > $(EVAL18_MODEL)/score_agent.json
	$(BIN)/python tools/bundle_eval_model.py $(EVAL18_MODEL) --score $(EVAL18_MODEL)/score_agent.json

clean: ## remove out/ and the pytest and ruff caches (runs/ and .venv stay)
	rm -rf out .pytest_cache .ruff_cache

# The research runs (ablation-table, stage2-policy, finetune-table, finetune-long): they use the macros above.
include experiments.mk
