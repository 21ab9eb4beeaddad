# Playroom: `make play` runs the main job, `make test` the whole suite. Both set up .venv when missing.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: setup play test test-slow test-all lint bench catalogue bundled-policy ablation-table stage2-policy bundled-setter eval-model finetune-table finetune-long clean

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

# Reproduces the bundled solver end to end (README "The agent"), resuming wherever an interrupted call
# stopped (generation skips finished episodes, training resumes from its last checkpoint, a finished
# stage or probe file is not redone). Stage 1: 800 demonstrations (seeds 11, 12), `small` B·A BC for
# 7,500 steps (`bundled_small_ba.yaml`, ~4 h on 2 cores). Stage 2: 2,000 fresh demonstrations (seed 31;
# 40 held out, seed 32) and 60 minutes of B·A with the referent loss and carried memory from stage 1
# (`bundled_small_ba_r.yaml`). Then the probe table (fixed wording, seeds 1-3; the orange-duck variant),
# and the checkpoint is copied into training/policies/default with its provenance.
DEMO_PROMPTS := go lift "position object" "question about colour" "question about existence" count
STAGE1_RUN := runs/bundled_small_ba_v2
BUNDLED_RUN := runs/bundled_small_ba_r
# $(call demos,DIR,EPISODES,SEED): scripted demonstrations of the six probe-task games (resumable).
demos = MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom generate --episodes $(2) --out $(1) --workers 2 \
	--seed $(3) --prompts $(DEMO_PROMPTS)
# $(call stage,CONFIG,RUN): trains a config to its end, resuming RUN if a call was interrupted.
stage = test -f $(2)/FINISHED || { if test -f $(2)/checkpoints/last; then src="--resume $(2)"; \
	else src=$(1); fi; OMP_NUM_THREADS=2 $(BIN)/playroom train $$src && touch $(2)/FINISHED; }
# $(call probes,RUN,SEED,SUFFIX,ARGS): the probe table of RUN's last checkpoint into RUN/probes_SUFFIX.json.
probes = test -s $(1)/probes_$(3).json || MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver \
	$(1)/checkpoints/$$(cat $(1)/checkpoints/last) --episodes 20 --seed $(2) $(4) --json > $(1)/probes_$(3).json
bundled-policy: $(STAMP)
	$(call demos,runs/demos,300,11)
	$(call demos,runs/demos2,500,12)
	$(call stage,configs/train/bundled_small_ba.yaml,$(STAGE1_RUN))
	$(call demos,runs/demos_r,2000,31)
	$(call demos,runs/demos_rval,40,32)
	$(call stage,configs/train/bundled_small_ba_r.yaml,$(BUNDLED_RUN))
	for s in 1 2 3; do $(call probes,$(BUNDLED_RUN),$$s,s$$s,) || exit 1; done
	for s in 1 2 3; do $(call probes,$(BUNDLED_RUN),$$s,varied_s$$s,--wording varied) || exit 1; done
	$(call probes,$(BUNDLED_RUN),1,orange_duck_s1,--held-out 'orange:rubber duck')
	$(BIN)/python tools/bundle_policy.py $(BUNDLED_RUN)/checkpoints/$$(cat $(BUNDLED_RUN)/checkpoints/last) \
		--probes $(BUNDLED_RUN)/probes_s1.json

# The BC ablations beside the bundled policy (README "The agent"): B, B(no vis.) and B(no lang.), each trained
# exactly as the bundled B·A (same 800 demonstrations, batch 8x50, 7,500 steps), then the same probe table
# for them and, played the same (batched) way, for the bundled policy itself; then each arm paired with the
# bundled policy episode by episode (`playroom eval compare`).
# ~2 h of training each on 2 cores; a run left by an interrupted call is resumed from its run directory.
BUNDLED_STEP ?= 7500
ABLATION_ARMS := bundled_small_b bundled_small_b_novis bundled_small_b_nolang
ablation-table: $(STAMP)
	$(call demos,runs/demos,300,11)
	$(call demos,runs/demos2,500,12)
	for arm in $(ABLATION_ARMS); do if test -f runs/$$arm/checkpoints/last; then src="--resume runs/$$arm"; \
		else src=configs/train/$$arm.yaml; fi; OMP_NUM_THREADS=2 $(BIN)/playroom train $$src || exit 1; done
	for arm in $(ABLATION_ARMS); do MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver \
		runs/$$arm/checkpoints/step_$$(printf %08d $(BUNDLED_STEP)) --episodes 20 --seed 1 --json \
		> runs/$$arm/probes.json || exit 1; done
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver default --episodes 20 --seed 1 --json \
		> runs/bundled_probes.json
	for arm in $(ABLATION_ARMS); do $(BIN)/playroom eval compare runs/bundled_probes.json runs/$$arm/probes.json \
		|| exit 1; done

# A second BC stage on 1,500 fresh demonstrations from the bundled policy, then the probe table (README "The
# agent": it lowered the held-out losses, not the probe rates, so it is measured, not bundled). ~2 h on 2 cores.
STAGE2_RUN := runs/stage2_small_ba
STAGE2_STEP ?= $(shell sed -n 's/^steps: //p' configs/train/stage2_small_ba.yaml)
stage2-policy: $(STAMP)
	$(call demos,runs/demos3,300,14)
	$(call demos,runs/demos4,300,15)
	$(call demos,runs/demos5,900,22)
	$(call demos,runs/demos_val,25,16)
	OMP_NUM_THREADS=2 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom train configs/train/stage2_small_ba.yaml
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver \
		$(STAGE2_RUN)/checkpoints/step_$$(printf %08d $(STAGE2_STEP)) --episodes 20 --seed 1 --json > $(STAGE2_RUN)/probes.json

# Reproduces the bundled setter (README "The agent"): 600 fresh demonstrations, the bundled solver fine-tuned on
# their setter trajectories for 90 minutes, 60 setter-offline episodes (agent setter, idle solver) for its
# metrics, then copies the checkpoint into training/policies/default_setter. ~2 h on 2 CPU cores.
SETTER_RUN := runs/bundled_small_setter
bundled-setter: $(STAMP)
	$(call demos,runs/demos3,300,14)
	$(call demos,runs/demos4,300,15)
	$(call demos,runs/demos_val,25,16)
	OMP_NUM_THREADS=2 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom train configs/train/bundled_small_setter.yaml
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom generate --type setter-offline --setter-policy \
		$(SETTER_RUN)/checkpoints/$$(cat $(SETTER_RUN)/checkpoints/last) --episodes 60 --seed 20 --workers 2 \
		--max-seconds 30 --stop-at-verdict --out $(SETTER_RUN)/setter_offline --prompts $(DEMO_PROMPTS)
	$(BIN)/playroom eval setter $(SETTER_RUN)/setter_offline --json > $(SETTER_RUN)/setter.json
	$(BIN)/python tools/bundle_policy.py $(SETTER_RUN)/checkpoints/$$(cat $(SETTER_RUN)/checkpoints/last) \
		--role setter --setter-metrics $(SETTER_RUN)/setter.json --prompts $(DEMO_PROMPTS)

# The equal wall-clock table (README "Interactive training"): B·A, BG, BG·A, BGR·A, G·A, B·A + DAgger and BGR·A
# with 4 rooms per actor each fine-tune the bundled policy for 15 minutes on 300 fresh demonstrations, then
# play the probe tasks (~10 min each, batched). ~3 h on 2 cores.
FINETUNE_ARMS := finetune_ba_small finetune_bg_small finetune_bga_small finetune_bgra_small finetune_ga_small \
	finetune_dagger_small finetune_bgra4_small
# $(call finetune,ARMS): trains each arm's config one after another on runs/demos3, then plays 20 episodes
# a probe task (seed 1) with each arm's last checkpoint into runs/ARM/probes.json.
define finetune
	$(call demos,runs/demos3,300,14)
	for arm in $(1); do OMP_NUM_THREADS=2 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom train \
		configs/train/$$arm.yaml || exit 1; done
	for arm in $(1); do ckpt=runs/$$arm/checkpoints; test -d $$ckpt || ckpt=runs/$$arm/agent/checkpoints; \
		MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) \
		--episodes 20 --seed 1 --json > runs/$$arm/probes.json || exit 1; done
endef
finetune-table: $(STAMP)
	$(call finetune,$(FINETUNE_ARMS))

# The longer equal wall-clock arms (README "Interactive training"): B·A, BGR·A, BGR·A with the reward
# model's encoder started from the bundled policy, BGR·A with every setter replayed and the same with the reward
# model unregularised fine-tune the bundled policy for 50 minutes each, one after the other, then play 20
# episodes a probe task each with probe seeds 1 and 2; each BGR·A arm is paired with B·A over both seeds
# (`playroom eval compare --pair`). ~5.5 h on 2 cores.
LONG_BGRA := finetune_bgra_small_50min finetune_bgra_small_50min_rminit finetune_bgra_small_50min_allreplay \
	finetune_bgra_small_50min_allreplay_unreg
LONG_ARMS := finetune_ba_small_50min $(LONG_BGRA)
finetune-long: $(STAMP)
	$(call finetune,$(LONG_ARMS))
	for arm in $(LONG_ARMS); do ckpt=runs/$$arm/checkpoints; test -d $$ckpt || ckpt=runs/$$arm/agent/checkpoints; \
		MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) \
		--episodes 20 --seed 2 --json > runs/$$arm/probes_s2.json || exit 1; done
	for arm in $(LONG_BGRA); do base=runs/finetune_ba_small_50min; $(BIN)/playroom eval compare \
		$$base/probes.json runs/$$arm/probes.json --pair $$base/probes_s2.json runs/$$arm/probes_s2.json \
		|| exit 1; done

# Reproduces the README's evaluation model: 3,200 labelled episodes of the scripted-quality solvers (seeds 1,
# 3, 5, 7) and 100 of the bundled agent (seed 6), the bundled agent's ResNet as the frozen frame encoder, then
# scores it on held-out episodes (seed 2: 50 per solver; seeds 4 and 9: the bundled agent). ~2 h on 2 cores.
EVAL_DATA := out/eval_data
EVAL_MODEL := out/eval_model/agentvis
# Models averaged (`--ensemble`): 5 (default) gives the README's ensemble row (held-out 0.862), 1 its single-model rows.
EVAL_ENSEMBLE ?= 5
eval-model: $(STAMP)
	for s in 1 3 5 7; do MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval model generate --episodes 800 \
		--out $(EVAL_DATA)/train_s$$s --seed $$s --workers 2 || exit 1; done
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval model generate --episodes 350 --out $(EVAL_DATA)/heldout_s2 --seed 2 --workers 2
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval model generate --episodes 75 --out $(EVAL_DATA)/agent_default_s4 --seed 4 --agents default --workers 2
	for s in 6 9; do MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/playroom eval model generate --episodes 100 \
		--out $(EVAL_DATA)/agent_default_s$$s --seed $$s --agents default --workers 2 || exit 1; done
	$(BIN)/playroom eval model train $(EVAL_DATA)/train_s1 $(EVAL_DATA)/train_s3 $(EVAL_DATA)/train_s5 \
		$(EVAL_DATA)/train_s7 $(EVAL_DATA)/agent_default_s6 --out $(EVAL_MODEL) --steps 3000 --lr 1e-3 \
		--agent-vision training/policies/default --set num_frames=32 --ensemble $(EVAL_ENSEMBLE) \
		--held-out $(EVAL_DATA)/heldout_s2
	$(BIN)/playroom eval model score $(EVAL_MODEL) $(EVAL_DATA)/heldout_s2 $(EVAL_DATA)/agent_default_s4 \
		$(EVAL_DATA)/agent_default_s9 --json > $(EVAL_MODEL)/score_all.json

clean:
	rm -rf out .pytest_cache .ruff_cache
