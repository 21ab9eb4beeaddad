# The research runs recorded in docs/experiments/, each hours on 2 CPU cores; included by the Makefile, whose
# macros (`demos`, `stage`, `probes`) and variables (BIN, STAMP, DEMO_PROMPTS) they use. Their configs are the
# overlays in configs/experiments/. `make help` lists them.

.PHONY: ablation-table stage2-policy stage2r-policy finetune-table finetune-long one-change-arms scaling-curve \
	answer-words-arm word-scratch word-long dagger-vs-bc dagger-runon-vs-bc dagger-condense-vs-bc \
	dagger-answers-vs-bc dagger-watch-vs-bundled watch-scratch watch-bearing dagger-watch-clone \
	paper-settings-arm

# The BC ablations beside the bundled policy (docs/experiments/bc-ablations.md): B, B(no vis.) and
# B(no lang.), each trained exactly as the bundled B·A (same 800 demonstrations, batch 8x50, 7,500 steps),
# then the same probe table for them and, played the same (batched) way, for the bundled policy itself; then
# each arm paired with the bundled policy episode by episode (`playroom eval compare`).
# ~2 h of training each on 2 cores; a run left by an interrupted call is resumed from its run directory.
BUNDLED_STEP ?= 7500
ABLATION_ARMS := bundled_small_b bundled_small_b_novis bundled_small_b_nolang
ablation-table: $(STAMP) ## B, B(no vis.), B(no lang.) trained as the bundled B·A, probed and paired with it
	$(call demos,runs/demos,300,11)
	$(call demos,runs/demos2,500,12)
	for arm in $(ABLATION_ARMS); do if test -f runs/$$arm/checkpoints/last; then src="--resume runs/$$arm"; \
		else src=configs/experiments/$$arm.yaml; fi; OMP_NUM_THREADS=2 $(BIN)/playroom train $$src || exit 1; done
	for arm in $(ABLATION_ARMS); do $(BIN)/playroom eval probes --solver \
		runs/$$arm/checkpoints/step_$$(printf %08d $(BUNDLED_STEP)) --episodes 20 --seed 1 --json \
		> runs/$$arm/probes.json || exit 1; done
	$(BIN)/playroom eval probes --solver default --episodes 20 --seed 1 --json \
		> runs/bundled_probes.json
	for arm in $(ABLATION_ARMS); do $(BIN)/playroom eval compare runs/bundled_probes.json runs/$$arm/probes.json \
		|| exit 1; done

# A second BC stage on 1,500 fresh demonstrations from the bundled policy, then the probe table
# (docs/experiments/stage2-bc.md: it lowered the held-out losses, not the probe rates, so it is measured, not
# bundled). ~2 h on 2 cores.
STAGE2_RUN := runs/stage2_small_ba
STAGE2_STEP ?= $(shell sed -n 's/^steps: //p' configs/experiments/stage2_small_ba.yaml)
stage2-policy: $(STAMP) ## a second BC stage on 1,500 fresh demonstrations, then its probe table
	$(call demos,runs/demos3,300,14)
	$(call demos,runs/demos4,300,15)
	$(call demos,runs/demos5,900,22)
	$(call demos,runs/demos_val,25,16)
	OMP_NUM_THREADS=2 $(BIN)/playroom train configs/experiments/stage2_small_ba.yaml
	$(BIN)/playroom eval probes --solver \
		$(STAGE2_RUN)/checkpoints/step_$$(printf %08d $(STAGE2_STEP)) --episodes 20 --seed 1 --json > $(STAGE2_RUN)/probes.json

# The equal wall-clock table (docs/experiments/interactive-15min.md): B·A, BG, BG·A, BGR·A, G·A, B·A + DAgger
# and BGR·A with 4 rooms per actor each fine-tune the bundled policy for 15 minutes on 300 fresh
# demonstrations, then play the probe tasks (~10 min each, batched). ~3 h on 2 cores.
FINETUNE_ARMS := finetune_ba_small finetune_bg_small finetune_bga_small finetune_bgra_small finetune_ga_small \
	finetune_dagger_small finetune_bgra4_small
# $(call finetune,ARMS): trains each arm's config one after another on runs/demos3, then plays 20 episodes
# a probe task (seed 1) with each arm's last checkpoint into runs/ARM/probes.json.
define finetune
	$(call demos,runs/demos3,300,14)
	for arm in $(1); do OMP_NUM_THREADS=2 $(BIN)/playroom train \
		configs/experiments/$$arm.yaml || exit 1; done
	for arm in $(1); do ckpt=runs/$$arm/checkpoints; test -d $$ckpt || ckpt=runs/$$arm/agent/checkpoints; \
		$(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) \
		--episodes 20 --seed 1 --json > runs/$$arm/probes.json || exit 1; done
endef
finetune-table: $(STAMP) ## 15 minutes' fine-tuning per arm (B·A, BG, BG·A, BGR·A, G·A, DAgger, BGR·A x4), probed
	$(call finetune,$(FINETUNE_ARMS))

# The longer equal wall-clock arms (docs/experiments/interactive-50min.md): B·A, BGR·A, BGR·A with the reward
# model's encoder started from the bundled policy, BGR·A with every setter replayed and the same with the
# reward model unregularised fine-tune the bundled policy for 50 minutes each, one after the other, then play
# 20 episodes a probe task each with probe seeds 1 and 2; each BGR·A arm is paired with B·A over both seeds
# (`playroom eval compare --pair`). ~5.5 h on 2 cores.
LONG_BGRA := finetune_bgra_small_50min finetune_bgra_small_50min_rminit finetune_bgra_small_50min_allreplay \
	finetune_bgra_small_50min_allreplay_unreg
LONG_ARMS := finetune_ba_small_50min $(LONG_BGRA)
finetune-long: $(STAMP) ## 50 minutes per arm (B·A and four BGR·A variants), probed on 2 seeds, paired
	$(call finetune,$(LONG_ARMS))
	for arm in $(LONG_ARMS); do ckpt=runs/$$arm/checkpoints; test -d $$ckpt || ckpt=runs/$$arm/agent/checkpoints; \
		$(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) \
		--episodes 20 --seed 2 --json > runs/$$arm/probes_s2.json || exit 1; done
	for arm in $(LONG_BGRA); do base=runs/finetune_ba_small_50min; $(BIN)/playroom eval compare \
		$$base/probes.json runs/$$arm/probes.json --pair $$base/probes_s2.json runs/$$arm/probes_s2.json \
		|| exit 1; done

# A second BC stage on the bundled solver's first stage (docs/experiments/solver-competence.md): 2,000 fresh
# demonstrations (seed 31; 40 held out, seed 32) and 60 minutes of B·A with the referent loss and carried
# memory (`configs/experiments/bundled_small_ba_r.yaml`), then its probes (seeds 1 and 2) paired with its
# parent's. Resumes an interrupted call. ~4 h for the parent (skipped when `make bundled-policy` ran) + ~2 h.
STAGE2R_RUN := runs/bundled_small_ba_r
stage2r-policy: bundled-policy ## 2,000 more demonstrations, referent loss, carried memory; probed, paired
	$(call demos,runs/demos_r,2000,31)
	$(call demos,runs/demos_rval,40,32)
	$(call stage,configs/experiments/bundled_small_ba_r.yaml,$(STAGE2R_RUN))
	for s in 1 2; do $(call probes,$(STAGE2R_RUN),$$s,s$$s,) || exit 1; done
	$(BIN)/playroom eval compare $(BUNDLED_RUN)/probes_s1.json $(STAGE2R_RUN)/probes_s1.json \
		--pair $(BUNDLED_RUN)/probes_s2.json $(STAGE2R_RUN)/probes_s2.json

# One change at a time from the bundled weights themselves (training/policies/default; docs/experiments/
# solver-competence.md): 1,000 fresh demonstrations (seed 41; 40 held out, seed 32), then three B·A arms of
# one time budget trained side by side at one thread each, so that load on the machine falls on all alike:
# the new data alone (`bundled_small_ba_d.yaml`), + the referent loss (`bundled_small_ba_dr.yaml`), + the
# Object-in-View map (`bundled_small_ba_dv.yaml`). Then the probes (seeds 1 and 2) of every arm and of the
# bundled policy; the data arm paired with the bundled policy, each loss arm with the data arm. ~3 h.
ONE_CHANGE_ARMS := bundled_small_ba_d bundled_small_ba_dr bundled_small_ba_dv
one-change-arms: THREADS := 1
one-change-arms: $(STAMP) ## bundled weights + new data alone / + referent loss / + view map; probed, paired
	$(call demos,runs/demos_d,1000,41)
	$(call demos,runs/demos_rval,40,32)
	pids=""; for arm in $(ONE_CHANGE_ARMS); do ( $(call stage,configs/experiments/$$arm.yaml,runs/$$arm) ) & \
		pids="$$pids $$!"; done; for p in $$pids; do wait $$p || exit 1; done
	mkdir -p runs/baseline; for s in 1 2; do test -s runs/baseline/probes_s$$s.json || $(BIN)/playroom eval \
		probes --solver default --episodes 20 --seed $$s --json > runs/baseline/probes_s$$s.json || exit 1; done
	for arm in $(ONE_CHANGE_ARMS); do for s in 1 2; do $(call probes,runs/$$arm,$$s,s$$s,) || exit 1; done; done
	$(BIN)/playroom eval compare runs/baseline/probes_s1.json runs/bundled_small_ba_d/probes_s1.json \
		--pair runs/baseline/probes_s2.json runs/bundled_small_ba_d/probes_s2.json
	for arm in bundled_small_ba_dr bundled_small_ba_dv; do $(BIN)/playroom eval compare \
		runs/bundled_small_ba_d/probes_s1.json runs/$$arm/probes_s1.json \
		--pair runs/bundled_small_ba_d/probes_s2.json runs/$$arm/probes_s2.json || exit 1; done

# Answer words alone (docs/experiments/solver-competence.md, "Answer words"): arm `d` of one-change-arms with
# the demonstrations regenerated by `--answers word` (the same episodes; only the solver's answer words
# differ), trained the same 932 steps, probed and paired with `d` (which one-change-arms makes).
answer-words-arm: $(STAMP) ## arm d with one-word answers in its demonstrations; probed, paired with d
	$(BIN)/playroom generate --episodes 1000 --out runs/demos_w --workers $(WORKERS) --seed 41 --answers word \
		--prompts $(DEMO_PROMPTS)
	$(BIN)/playroom generate --episodes 40 --out runs/demos_wval --workers $(WORKERS) --seed 32 --answers word \
		--prompts $(DEMO_PROMPTS)
	$(call stage,configs/experiments/bundled_small_ba_w.yaml,runs/bundled_small_ba_w)
	for s in 1 2; do ( export OMP_NUM_THREADS=1; $(call probes,runs/bundled_small_ba_w,$$s,s$$s,) ) || exit 1; done
	$(BIN)/playroom eval compare runs/bundled_small_ba_d/probes_s1.json runs/bundled_small_ba_w/probes_s1.json \
		--pair runs/bundled_small_ba_d/probes_s2.json runs/bundled_small_ba_w/probes_s2.json

# The scaling curve of the bundled recipe (tools/scaling_curve.py): `bundled_small_ba.yaml` trained from its
# own initialisation on the first 1,000, 250 and 500 (in that order) of one seeded set of demonstrations
# (seed 41: the set `make one-change-arms` generates as runs/demos_d; link runs/scaling/demos to it to skip
# generating), the same steps for every point, in bf16 where the CPU has AMX (`--precision auto`; the bundled
# recipe pins fp32), probed on seeds 1 and 2; runs/scaling/scaling.json and scaling.png, with the paper's
# full-data B·A beside it. Resumable point by point. ~45 min of training a point at 3,000 steps on 2 AMX CPU
# cores, plus ~20 min of probes; on a GPU the same command, faster (training takes CUDA when torch sees one).
SCALING_DEMOS ?= 1000 250 500
SCALING_STEPS ?= 3000
SCALING_SEED ?= 41
# The largest point's checkpoints probed too, for the curve against training frames (scaling_frames.png).
SCALING_FRAME_STEPS ?= 1000 2000
scaling-curve: $(STAMP) ## the bundled recipe on 3 data sizes at equal steps, probed: runs/scaling/scaling.png
	$(BIN)/python tools/scaling_curve.py run --demos $(SCALING_DEMOS) --steps $(SCALING_STEPS) --out runs/scaling \
		--seed $(SCALING_SEED) --precision auto --frame-steps $(SCALING_FRAME_STEPS)

# The bundled recipe from scratch on one-word answers (configs/experiments/scratch_small_ba_w.yaml): the
# scaling curve's 1,000 demonstrations regenerated with `--answers word`, 7,500 bf16 steps (~1.6 h on 2 idle
# AMX cores). Its step-3,000 milestone is probed and paired with the scaling curve's 1,000-demonstration point
# (phrase answers, the same 3,000 steps; `make scaling-curve` first), its last checkpoint with the bundled
# policy (runs/baseline, which `make one-change-arms` probes).
WORD_RUN := runs/scratch_small_ba_w
word-scratch: $(STAMP) ## the bundled recipe from scratch on one-word answers; paired with phrase at 3,000 steps
	$(BIN)/playroom generate --episodes 1000 --out runs/demos_w --workers $(WORKERS) --seed 41 --answers word \
		--prompts $(DEMO_PROMPTS)
	$(call stage,configs/experiments/scratch_small_ba_w.yaml,$(WORD_RUN))
	for s in 1 2; do test -s $(WORD_RUN)/probes_at3000_s$$s.json || $(BIN)/playroom eval probes --solver \
		$(WORD_RUN)/checkpoints/step_00003000 --episodes 20 --seed $$s --json > $(WORD_RUN)/probes_at3000_s$$s.json \
		|| exit 1; done
	for s in 1 2; do $(call probes,$(WORD_RUN),$$s,s$$s,) || exit 1; done
	$(BIN)/playroom eval compare runs/scaling/n001000/probes_s1.json $(WORD_RUN)/probes_at3000_s1.json \
		--pair runs/scaling/n001000/probes_s2.json $(WORD_RUN)/probes_at3000_s2.json
	$(BIN)/playroom eval compare runs/baseline/probes_s1.json $(WORD_RUN)/probes_s1.json \
		--pair runs/baseline/probes_s2.json $(WORD_RUN)/probes_s2.json

# The same run trained on to WORD_LONG_STEPS (15,000: 6.0M frames, twice the bundled policy's), in a run directory
# of its own that starts from word-scratch's last checkpoint (the learning rate is constant, so going on is the
# same as having asked for more steps): does this recipe gain from frames beyond 3M? ~1.6 h more on 2 idle AMX
# cores, resumable. Its last checkpoint is probed and paired with word-scratch's 7,500 steps and with the
# bundled policy.
WORD_LONG := runs/scratch_small_ba_w_long
WORD_LONG_STEPS ?= 15000
word-long: word-scratch ## word-scratch trained on to 15,000 steps (6.0M frames), paired with its 7,500
	test -f $(WORD_LONG)/checkpoints/last || { mkdir -p $(WORD_LONG)/checkpoints \
		&& cp -r $(WORD_RUN)/checkpoints/step_00007500 $(WORD_LONG)/checkpoints/ \
		&& cp $(WORD_RUN)/train_config.json $(WORD_RUN)/metrics.jsonl $(WORD_LONG)/ \
		&& printf step_00007500 > $(WORD_LONG)/checkpoints/last; }
	test -f $(WORD_LONG)/FINISHED || { OMP_NUM_THREADS=2 $(BIN)/playroom train --resume $(WORD_LONG) \
		--steps $(WORD_LONG_STEPS) && touch $(WORD_LONG)/FINISHED; }
	for s in 1 2; do $(call probes,$(WORD_LONG),$$s,s$$s,) || exit 1; done
	$(BIN)/playroom eval compare $(WORD_RUN)/probes_s1.json $(WORD_LONG)/probes_s1.json \
		--pair $(WORD_RUN)/probes_s2.json $(WORD_LONG)/probes_s2.json
	$(BIN)/playroom eval compare runs/baseline/probes_s1.json $(WORD_LONG)/probes_s1.json \
		--pair runs/baseline/probes_s2.json $(WORD_LONG)/probes_s2.json

# DAgger against BC at equal CPU time (configs/experiments/dagger_from_w.yaml): B·A + DAgger from the one-word
# run's 7,500 steps, given as many seconds of training as word-long took from there to its kept step 12,000
# (tools/train_seconds.py; ~55 min on 2 idle cores), against that step-12,000 BC checkpoint; both probed on
# seeds 1 and 2 and paired. ~1 h of training (Ray, on 2 cores) and ~20 min of probes, after word-long.
DAGGER_RUN := runs/dagger_from_w
DAGGER_BC := $(WORD_LONG)/checkpoints/step_00012000
# $(call dagger_arm,CONFIG,RUN): trains CONFIG into RUN for the budget (resuming RUN where it stopped), probes
# its last checkpoint and the BC checkpoint (once, into $(DAGGER_RUN)/bc_probes_s*.json) and pairs them.
define dagger_arm
	budget=$$($(BIN)/python tools/train_seconds.py $(WORD_RUN)/checkpoints/step_00007500 $(DAGGER_BC)) || exit 1; \
	test -f $(2)/FINISHED || { if test -f $(2)/agent/checkpoints/last; then \
		src="--resume $(2)"; else src=$(1); fi; \
		OMP_NUM_THREADS=2 $(BIN)/playroom train $$src --time-budget $$budget && touch $(2)/FINISHED; }
	ckpt=$(2)/agent/checkpoints; for s in 1 2; do test -s $(2)/probes_s$$s.json || \
		$(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) --episodes 20 --seed $$s --json \
		> $(2)/probes_s$$s.json || exit 1; done
	mkdir -p $(DAGGER_RUN); for s in 1 2; do test -s $(DAGGER_RUN)/bc_probes_s$$s.json || $(BIN)/playroom eval \
		probes --solver $(DAGGER_BC) --episodes 20 --seed $$s --json > $(DAGGER_RUN)/bc_probes_s$$s.json || exit 1; done
	$(BIN)/playroom eval compare $(DAGGER_RUN)/bc_probes_s1.json $(2)/probes_s1.json \
		--pair $(DAGGER_RUN)/bc_probes_s2.json $(2)/probes_s2.json
endef
dagger-vs-bc: word-long ## B·A + DAgger from the one-word run, against its BC going on for as long
	$(call dagger_arm,configs/experiments/dagger_from_w.yaml,$(DAGGER_RUN))

# The same, the replayed episodes running on past their recordings (configs/experiments/dagger_from_w_runon.yaml:
# `replay_ends_with_recording: false`), so that the expert's labels reach the grab; paired with the same BC
# checkpoint. ~1.3 h on 2 cores, resumable.
dagger-runon-vs-bc: word-long ## DAgger with replayed episodes run on past their recordings, against the same BC
	$(call dagger_arm,configs/experiments/dagger_from_w_runon.yaml,runs/dagger_from_w_runon)

# And the online solver playing as in the probes, its idle runs condensed and left out of the unrolls
# (configs/experiments/dagger_from_w_condense.yaml: `online_condense_noops: 2`); ~1.3 h, resumable.
dagger-condense-vs-bc: word-long ## DAgger run on, the online solver's idle runs condensed as in the probes
	$(call dagger_arm,configs/experiments/dagger_from_w_condense.yaml,runs/dagger_from_w_condense)

# And the expert labelling its answer until the agent has said it
# (configs/experiments/dagger_from_w_answers.yaml: `dagger_answer_until_said: true`); ~1.3 h, resumable.
dagger-answers-vs-bc: word-long ## DAgger condensed and run on, the expert's answer labelled until said
	$(call dagger_arm,configs/experiments/dagger_from_w_answers.yaml,runs/dagger_from_w_answers)

# DAgger from the bundled policy itself (configs/experiments/dagger_from_default_watch.yaml): the answers arm's
# settings (run on, condensed, the answer labelled until said), the expert and the demonstrations fetching by
# watching (`dagger_fetch: watch`; runs/demos_watch, the rooms and prompts of runs/demos_w played with
# `--fetch watch`), from training/policies/default for the config's 3,600 s of training; its last checkpoint
# probed and paired with the bundled policy (runs/baseline, probed as `make one-change-arms` does). ~20 min
# of generation, ~1 h of training (Ray, on 2 cores) and ~25 min of probes; resumable (the budget counts
# across resumes).
WATCH_RUN := runs/dagger_default_watch
dagger-watch-vs-bundled: $(STAMP) ## DAgger from the bundled policy, expert and data fetching by watching; paired
	$(BIN)/playroom generate --episodes 1000 --out runs/demos_watch --workers $(WORKERS) --seed 41 --answers word \
		--fetch watch --prompts $(DEMO_PROMPTS)
	test -f $(WATCH_RUN)/FINISHED || { if test -f $(WATCH_RUN)/agent/checkpoints/last; then \
		src="--resume $(WATCH_RUN)"; else src=configs/experiments/dagger_from_default_watch.yaml; fi; \
		OMP_NUM_THREADS=2 $(BIN)/playroom train $$src && touch $(WATCH_RUN)/FINISHED; }
	ckpt=$(WATCH_RUN)/agent/checkpoints; for s in 1 2; do test -s $(WATCH_RUN)/probes_s$$s.json || \
		$(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) --episodes 20 --seed $$s --json \
		> $(WATCH_RUN)/probes_s$$s.json || exit 1; done
	mkdir -p runs/baseline; for s in 1 2; do test -s runs/baseline/probes_s$$s.json || $(BIN)/playroom eval \
		probes --solver default --episodes 20 --seed $$s --json > runs/baseline/probes_s$$s.json || exit 1; done
	$(BIN)/playroom eval compare runs/baseline/probes_s1.json $(WATCH_RUN)/probes_s1.json \
		--pair runs/baseline/probes_s2.json $(WATCH_RUN)/probes_s2.json

# Fetching by watching cloned from scratch (configs/experiments/scratch_small_ba_watch.yaml): the one-word
# recipe on runs/demos_watch, the rooms and prompts of runs/demos_w with the expert fetching by watching. Its
# 3,000-step milestone is probed and paired with word-scratch's (runs/scratch_small_ba_w/probes_at3000_s*.json,
# made by `make word-scratch`; skipped, saying so, where that has not run), its last checkpoint with the
# bundled policy. ~1.6 s a step in float32 on 2 cores (~3.3 h for 7,500 steps), less with native bf16; resumable.
WATCH_SCRATCH := runs/scratch_small_ba_watch
watch-scratch: $(STAMP) ## the one-word recipe from scratch on watching demonstrations; paired at 3,000 steps and at its end
	$(BIN)/playroom generate --episodes 1000 --out runs/demos_watch --workers $(WORKERS) --seed 41 --answers word \
		--fetch watch --prompts $(DEMO_PROMPTS)
	$(call stage,configs/experiments/scratch_small_ba_watch.yaml,$(WATCH_SCRATCH))
	for s in 1 2; do test -s $(WATCH_SCRATCH)/probes_at3000_s$$s.json || $(BIN)/playroom eval probes --solver \
		$(WATCH_SCRATCH)/checkpoints/step_00003000 --episodes 20 --seed $$s --json \
		> $(WATCH_SCRATCH)/probes_at3000_s$$s.json || exit 1; done
	for s in 1 2; do $(call probes,$(WATCH_SCRATCH),$$s,s$$s,) || exit 1; done
	if test -s $(WORD_RUN)/probes_at3000_s2.json; then $(BIN)/playroom eval compare \
		$(WORD_RUN)/probes_at3000_s1.json $(WATCH_SCRATCH)/probes_at3000_s1.json --pair \
		$(WORD_RUN)/probes_at3000_s2.json $(WATCH_SCRATCH)/probes_at3000_s2.json; \
		else echo "pairing at 3,000 steps: run make word-scratch first"; fi
	$(BIN)/playroom eval compare runs/baseline/probes_s1.json $(WATCH_SCRATCH)/probes_s1.json \
		--pair runs/baseline/probes_s2.json $(WATCH_SCRATCH)/probes_s2.json

# DAgger from the watching clone (configs/experiments/dagger_from_watch_clone.yaml): the settings of
# `make dagger-watch-vs-bundled` started from `make watch-scratch`'s last checkpoint, whose states bring the
# watching expert to its grab; against the same clone trained on by BC for the same 3,600 s
# (watch_clone_bc.yaml) and against the clone itself, each paired on probe seeds 1 and 2. The DAgger arm
# first (~1 h 10 min with its probes), then the BC arm (as long); each resumes where it stopped.
DAGGER_CLONE := runs/dagger_watch_clone
CLONE_BC := runs/watch_clone_bc
dagger-watch-clone: watch-scratch ## DAgger from the watching clone against BC going on for as long, and its start
	test -f $(DAGGER_CLONE)/FINISHED || { if test -f $(DAGGER_CLONE)/agent/checkpoints/last; then \
		src="--resume $(DAGGER_CLONE)"; else src=configs/experiments/dagger_from_watch_clone.yaml; fi; \
		OMP_NUM_THREADS=2 $(BIN)/playroom train $$src && touch $(DAGGER_CLONE)/FINISHED; }
	ckpt=$(DAGGER_CLONE)/agent/checkpoints; for s in 1 2; do test -s $(DAGGER_CLONE)/probes_s$$s.json || \
		$(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) --episodes 20 --seed $$s --json \
		> $(DAGGER_CLONE)/probes_s$$s.json || exit 1; done
	$(BIN)/playroom eval compare $(WATCH_SCRATCH)/probes_s1.json $(DAGGER_CLONE)/probes_s1.json \
		--pair $(WATCH_SCRATCH)/probes_s2.json $(DAGGER_CLONE)/probes_s2.json
	$(call stage,configs/experiments/watch_clone_bc.yaml,$(CLONE_BC))
	for s in 1 2; do $(call probes,$(CLONE_BC),$$s,s$$s,) || exit 1; done
	$(BIN)/playroom eval compare $(CLONE_BC)/probes_s1.json $(DAGGER_CLONE)/probes_s1.json \
		--pair $(CLONE_BC)/probes_s2.json $(DAGGER_CLONE)/probes_s2.json

# The referent-bearing loss against its control (configs/experiments/watch_bearing.yaml and
# watch_bearing_control.yaml): both start from the watching clone's 5,000-step milestone (`make watch-scratch`
# makes it) and train 1,000 more steps on its demonstrations, the same unrolls in the same order, one with a
# head on the core that says where the instruction's referent lies from the view axis. The two train side by
# side on one thread each (~1 h on 2 cores, resumable), then play lift and position, where the aim is
# decided, on probe seeds 1 and 2, paired episode by episode (each episode's aim is in its probe file).
BEARING_ARMS := runs/watch_bearing_control runs/watch_bearing
watch-bearing: $(STAMP) ## the referent-bearing loss against its control, from the watching clone's step 5,000
	test -d $(WATCH_SCRATCH)/checkpoints/step_00005000 || { echo "make watch-scratch first (its step 5,000)"; exit 1; }
	$(MAKE) THREADS=1 -j2 $(addsuffix /FINISHED,$(BEARING_ARMS))
	for run in $(BEARING_ARMS); do for s in 1 2; do $(call probes,$$run,$$s,lp_s$$s,--tasks lift position) \
		|| exit 1; done; done
	$(BIN)/playroom eval compare runs/watch_bearing_control/probes_lp_s1.json runs/watch_bearing/probes_lp_s1.json \
		--pair runs/watch_bearing_control/probes_lp_s2.json runs/watch_bearing/probes_lp_s2.json
runs/watch_bearing_control/FINISHED runs/watch_bearing/FINISHED: runs/%/FINISHED: $(STAMP)
	$(call stage,configs/experiments/$*.yaml,runs/$*)

# Issue 29's measurement (configs/experiments/finetune_bgra_small_50min_paper.yaml): the 50-minute BGR·A arm
# with the paper's 15 Hz agent, skip stride, per-head V-trace ratios and 9-slot carried reward buffer, probed
# on seeds 1 and 2 and paired with the 50-minute BGR·A arm as it was measured and with B·A (`make
# finetune-long` makes both; each is 50 minutes on 2 cores, plus probes). The discriminator's D on
# demonstrations and on the agent over the run is in its metrics.jsonl (`rm/d_demo`, `rm/d_agent`).
PAPER_ARM := finetune_bgra_small_50min_paper
paper-settings-arm: $(STAMP) ## the 50-minute BGR·A arm with the paper's four settings, paired with the arm before
	$(call finetune,$(PAPER_ARM))
	ckpt=runs/$(PAPER_ARM)/agent/checkpoints; $(BIN)/playroom eval probes --solver $$ckpt/$$(cat $$ckpt/last) \
		--episodes 20 --seed 2 --json > runs/$(PAPER_ARM)/probes_s2.json
	for base in finetune_bgra_small_50min finetune_ba_small_50min; do $(BIN)/playroom eval compare \
		runs/$$base/probes.json runs/$(PAPER_ARM)/probes.json --pair runs/$$base/probes_s2.json \
		runs/$(PAPER_ARM)/probes_s2.json || exit 1; done
