# neckgym: `make demo` runs the main job, `make test` runs every test. Both set up what they need.

CARGO ?= cargo
DEMO_DIR ?= runs/demo
# the Python env: a venv with gymnasium, stable-baselines3 (torch), Ray (Tune, RLlib), pytest;
# the extension built by maturin
VENV ?= .venv
PYTHON := $(VENV)/bin/python
# the training configs, package data of neckgym.training
CONFIGS := python/neckgym/training/configs

.PHONY: demo test targets bench bench-python speed-bars build python figures validation physiology-study passive-plane integrator-accuracy sweep rllib fuzz soak severity-folds ppo-severity-folds direction-folds effort-fronts wheel-check clean

build:
	$(CARGO) build --release

# the main job (~12 min on 2 cores): tune the baselines on the 21 NBDL 8, 12 and 15 g runs and
# train the multi-severity controller there ($(CONFIGS)/ars_nbdl.yaml), then rate it
# against the baselines and every fixed recipe of the literature, per severity: runs/demo/report.md
demo: build python
	./target/release/neckgym strength
	@rm -rf $(DEMO_DIR) && mkdir -p $(DEMO_DIR)
	./target/release/neckgym simulate --scenario nbdl-15g-frontal --controller reflex-step \
		--out $(DEMO_DIR)/nbdl-15g-frontal_reflex-step.csv --plot $(DEMO_DIR)/nbdl-15g-frontal_reflex-step.svg
	$(PYTHON) -m neckgym.training.train --config $(CONFIGS)/ars_nbdl.yaml --run-dir $(DEMO_DIR) --seed 0
	$(PYTHON) -m neckgym.training.evaluate --policy $(DEMO_DIR)/best_model.zip --out-dir $(DEMO_DIR) --no-progress
	$(PYTHON) -m neckgym.training.record_episode --policy $(DEMO_DIR)/best_model.zip --scenario nbdl-15g-frontal --no-progress
	@echo
	@echo "trained policy:  $(DEMO_DIR)/best_model.zip (TensorBoard logs: $(DEMO_DIR)/tb)"
	@echo "baselines:       $(DEMO_DIR)/baselines/summary.md (tuned on the training runs)"
	@echo "report:          $(DEMO_DIR)/report.md (plots beside it, numbers in $(DEMO_DIR)/evaluation.json)"
	@echo "animation:       $(DEMO_DIR)/policy_nbdl-15g-frontal.gif"

# the package's dependencies and extras (pyproject.toml), installed with uv (from PyPI, into the
# venv): it downloads and unpacks in parallel, 55 s cold
# against pip's 2-3 min here; maturin develop installs the extension with the venv's own pip
$(VENV)/.installed: pyproject.toml Makefile
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q uv
	$(VENV)/bin/uv pip install -q --python $(VENV)/bin/python "maturin>=1.5,<2" \
		-r pyproject.toml --extra train --extra ray --extra test
	touch $@

# build the extension neckgym._core into the venv (editable: python/neckgym is the package)
python: $(VENV)/.installed
	$(VENV)/bin/maturin develop --release --quiet

# the wheel is lean (no studies) and works outside a checkout: built, installed in a clean venv, run from an empty directory
wheel-check: python
	bash scripts/check_wheel.sh

# the Rust tests, built in their own target directory at the same time as the extension (whose
# release build spends minutes on one core, in its last crate's codegen and link), then the
# Python tests on two workers (pytest-xdist); the Ray tests share one (--dist loadgroup). The
# benches and examples hold no tests: make bench builds them, and CI's clippy checks them.
TEST_TARGET ?= target/make-test
RUST_TESTS := --profile testing --lib --bins --tests --target-dir $(TEST_TARGET)
test: $(VENV)/.installed
	$(CARGO) test $(RUST_TESTS) --no-run & build=$$!; \
		$(VENV)/bin/maturin develop --release --quiet && wait $$build
	$(CARGO) test $(RUST_TESTS)
	$(PYTHON) -m pytest tests/python -q -n 2 --dist loadgroup

# the open targets (tests/integration/targets.rs, and the Python tests marked target), each a test
# that fails while unmet: which are met, with the measured value of each that is not (~6 min)
targets: python
	$(PYTHON) scripts/targets.py --python $(PYTHON)

# the figures of the README and docs/env-api.md
figures: build python
	./target/release/neckgym simulate --scenario nbdl-15g-frontal --controller reflex-step \
		--out /dev/null --plot docs/figures/nbdl-15g-frontal_reflex-step.svg
	$(PYTHON) -m neckgym.training.record_episode --controller reflex-step --scenario nbdl-15g-frontal \
		--grid 0,100,150,200 --out docs/figures/render_frames.png --no-progress

# the reflex-step parametric study on an embedded Ray (125 trials): runs/sweep/summary.md
sweep: python
	$(PYTHON) -m neckgym.training.sweep --out runs/sweep

# RLlib PPO on the batched vector env ($(CONFIGS)/rllib_ppo.yaml): runs/rllib
rllib: python
	$(PYTHON) -m neckgym.training.rllib_train --out runs/rllib

# the multi-severity controller on 3 stratified folds x 2 seeds, both seeds at once (~45 min on
# 2 cores): runs/severity-folds-$(SEVERITY_CONFIG)/summary.md
SEVERITY_CONFIG ?= ars_nbdl
SEVERITY_RUNS := runs/severity-folds-$(SEVERITY_CONFIG)
severity-folds: python
	pids=""; for s in 0 1; do OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1 $(PYTHON) -m neckgym.training.folds --split severities \
		--config $(CONFIGS)/$(SEVERITY_CONFIG).yaml --seed $$s --out $(SEVERITY_RUNS)-s$$s --no-progress & pids="$$pids $$!"; done; \
		for p in $$pids; do wait $$p || exit 1; done
	$(PYTHON) -m neckgym.training.folds --combine $(SEVERITY_RUNS)-s0 $(SEVERITY_RUNS)-s1 --out $(SEVERITY_RUNS)

# the same folds with stable-baselines3's PPO correcting the severity-scheduled recipe (~15 min on
# 2 cores); keeps seed 0's fold policies in data/policies/ (tests/python/test_learned_policies.py)
ppo-severity-folds:
	$(MAKE) severity-folds SEVERITY_CONFIG=ppo_nbdl_residual
	for k in 0 1 2; do $(call keep_policy,runs/severity-folds-ppo_nbdl_residual-s0/fold$$k,data/policies/nbdl_ppo_residual_s0_fold$$k); done

# copy a run's best model, its normalisation and run.json: $(call keep_policy,<run dir>,<dest>)
keep_policy = mkdir -p $(2) && cp $(1)/best_model.zip $(1)/vecnormalize_best.pkl $(1)/run.json $(2)/

# one protective controller for impacts from any direction ($(CONFIGS)/$(DIRECTION_CONFIG).yaml):
# trained at 0, 45, 90, 180, 270 deg, rated at 30, 135, 225, 315 deg against every fixed recipe
# and the direction-scheduled one, 2 seeds at once (~17 min on 2 cores; ARS ~21), and their
# injury-effort front beside the recipes' and the PID's (+4 min unless effort-fronts rated the grids):
# runs/direction-folds-$(DIRECTION_CONFIG)/summary.md and a GIF of a held-out oblique side impact
DIRECTION_CONFIG ?= ppo_any_direction
DIRECTION_RUNS := runs/direction-folds-$(DIRECTION_CONFIG)
direction-folds: python
	pids=""; for s in 0 1; do OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1 $(PYTHON) -m neckgym.training.folds --split directions \
		--config $(CONFIGS)/$(DIRECTION_CONFIG).yaml --seed $$s --out $(DIRECTION_RUNS)-s$$s --no-progress & pids="$$pids $$!"; done; \
		for p in $$pids; do wait $$p || exit 1; done
	$(PYTHON) -m neckgym.training.fronts --sets directions --out $(DIRECTION_RUNS)/fronts --grid-cache runs/effort-fronts \
		--policies $(DIRECTION_RUNS)-s0/best_model.zip $(DIRECTION_RUNS)-s1/best_model.zip
	$(PYTHON) -m neckgym.training.folds --combine $(DIRECTION_RUNS)-s0 $(DIRECTION_RUNS)-s1 --out $(DIRECTION_RUNS)
	$(PYTHON) -m neckgym.training.record_episode --policy $(DIRECTION_RUNS)-s0/best_model.zip --scenario kang-side@135deg \
		--out $(DIRECTION_RUNS)/policy_kang-side@135deg.gif --no-progress
	$(call keep_policy,$(DIRECTION_RUNS)-s0,data/policies/any_direction_$(subst _any_direction,,$(DIRECTION_CONFIG))_s0)
	@echo "report: $(DIRECTION_RUNS)/summary.md (each seed's evaluation and plots: $(DIRECTION_RUNS)-s<seed>/eval/)"

# the injury-effort fronts (~95 min on 2 cores, and ~20 min for the fronts when the simulator changed): the any-direction ARS controller trained with
# effort free, at each λ of EFFORT_LAMBDAS and for each effort budget of EFFORT_BUDGETS, seeds
# EFFORT_SEEDS, two runs at a time; the open-loop recipes and the closed-loop head-pid swept on the
# same pulses; each family's front on each held-out set (directions, amplitudes, shapes):
# runs/effort-fronts/fronts.md
EFFORT_LAMBDAS ?= 0.3
EFFORT_BUDGETS ?= 0.05 0.1 0.2
EFFORT_SEEDS ?= 0 1 2
EFFORT_RUNS := runs/direction-folds-ars_any_direction
effort-fronts: python
	for s in $(EFFORT_SEEDS); do echo "--seed $$s --out $(EFFORT_RUNS)-s$$s"; \
		for l in $(EFFORT_LAMBDAS); do echo "--seed $$s --effort-lambda $$l"; done; \
		for b in $(EFFORT_BUDGETS); do echo "--seed $$s --effort-budget $$b"; done; done | \
		OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1 xargs -P 2 -L 1 \
		$(PYTHON) -m neckgym.training.folds --split directions --config $(CONFIGS)/ars_any_direction.yaml --no-progress
	$(PYTHON) -m neckgym.training.fronts --out runs/effort-fronts --policies $(foreach s,$(EFFORT_SEEDS),$(EFFORT_RUNS)-s$(s)/best_model.zip \
		$(foreach l,$(EFFORT_LAMBDAS),$(EFFORT_RUNS)-effort$(l)-s$(s)/best_model.zip) \
		$(foreach b,$(EFFORT_BUDGETS),$(EFFORT_RUNS)-budget$(b)-s$(s)/best_model.zip))
	mkdir -p docs/figures/training && for f in directions amplitudes shapes; do \
		cp runs/effort-fronts/fronts_$$f.png docs/figures/training/effort_fronts_$$f.png; done
	$(call keep_policy,$(EFFORT_RUNS)-effort0.3-s0,data/policies/any_direction_ars_effort0.3_s0)
	for b in 0.1 0.2; do $(call keep_policy,$(EFFORT_RUNS)-budget$$b-s0,data/policies/any_direction_ars_budget$${b}_s0); done

bench:
	$(CARGO) bench --bench simulate

# the long fuzz: 10^5 mutated inputs per Rust loader (tests/integration/fuzz/), 10^5 cases of the Python API
fuzz: python
	NECKGYM_FUZZ_CASES=100000 $(CARGO) test --release --test integration -- fuzz:: --nocapture
	$(PYTHON) -m studies.fuzz_env --cases 100000 --json runs/fuzz_env.json

# 10^6 env steps through NeckVecEnv on 1 and 2 rayon threads: memory flat, rollouts identical (~10 min)
soak: python
	$(PYTHON) -m studies.soak --out runs/soak

bench-python: python
	$(PYTHON) -m neckgym.bench

# the speed bars back to back in one session (~5 min): cargo bench, the MuJoCo 4.x peer (in a
# venv of its own: mujoco is not a neckgym dependency), the CLI and the batched rollouts: runs/speed_bars.md
PEER_VENV ?= .venv-peer
$(PEER_VENV)/.installed:
	python3 -m venv $(PEER_VENV)
	$(PEER_VENV)/bin/pip install -q "mujoco>=4"
	touch $@

speed-bars: build python $(PEER_VENV)/.installed
	$(PYTHON) -m studies.speed_bars --mujoco-python $(PEER_VENV)/bin/python

clean:
	rm -rf target runs

# the implicit step at 0.5 and 1 ms against the converged explicit reference on every NBDL run and
# recipe: the table of docs/integrator.md (under a minute)
integrator-accuracy: python
	mkdir -p runs && $(PYTHON) -m studies.integrator_accuracy > runs/integrator_accuracy.md
	@echo "wrote runs/integrator_accuracy.md"

# rerun the calibration over the NBDL 8, 12 and 15 g runs with the recipe of each severity
# (studies.calibrate, data/validation/) and its worst-volunteer ceiling study, regenerate the model,
# rebuild the CLI and the extension with it, and write docs/validation.md (the validation matrix) and
# docs/physiology.md (~15 min)
# the calibration over the NBDL runs, then over the whole matrix (NBDL and the PMHS cases) for the
# muscles' passive rest length, neither rating the held-out family (data/validation/held_out.json); the
# stops' stiffness stays at its estimate. Both start from the chosen values: the lateral and axial
# in-vitro fit (fit_invitro) is made at them, and every candidate near the prior breaks it
NBDL_PARAMETERS := disc_translational_damping_n_s_per_m,disc_rotational_damping_nm_s_per_rad,disc_rotational_stiffness_scale,ligament_force_scale,ligament_slack_scale,ligament_relaxation_s,neck_slice_scale,muscle_stress_scale
validation: python
	$(CARGO) build --release --bin neckgym --example passive_rom --example level_moments
	$(PYTHON) -m studies.calibrate --objective nbdl-severities --start chosen --free $(NBDL_PARAMETERS)
	$(PYTHON) -m studies.calibrate --start chosen --free pe_rest_length_factor
	$(PYTHON) -m studies.calibrate --objective worst-volunteer --start chosen --free $(NBDL_PARAMETERS)
	$(PYTHON) -m studies.derive_model
	$(PYTHON) -m studies.fit_invitro
	$(PYTHON) -m studies.derive_model
	$(CARGO) build --release --bin neckgym --example level_moments
	$(VENV)/bin/maturin develop --release --quiet
	$(PYTHON) -m studies.validation_report
	$(PYTHON) -m studies.physiology_study

# every candidate change of the physiological-constraint study against the physiological constraint: docs/physiology.md (~1 min)
physiology-study: build python
	$(PYTHON) -m studies.physiology_study

# the muscles' passive law over its plane, two stop stiffnesses and three lateral stop positions, the NBDL means against the PMHS
# cases (docs/notes/lateral.md): runs/passive_plane.md and its figure (~40 s)
passive-plane: python
	mkdir -p runs && $(PYTHON) -m studies.passive_plane --out runs/passive_plane.md \
		--plot docs/figures/lateral/passive_plane.png
