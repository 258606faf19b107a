# ARS (sb3-contrib's augmented random search, Mania et al. 2018) on every NBDL frontal run at
# 8, 12 and 15 g: a linear feedback law that corrects the severity-scheduled recipe tuned on
# the training runs (neckgym.training.baselines). The recipe senses the severity from the early
# T1 peak and sets the feed-forward activation; the learned law adds, per functional group,
# a correction from the delayed head and T1 signals and the pulse memory. The `make demo` run
# (~10 min on 2 cores) and the held-out folds (neckgym.training.folds --split severities).
#
# Why ARS and not PPO: the reward is the episode's ISO/TS 18571 rating itself, and each
# candidate law is rated on every training run's nominal pulse (one env per run, in turn), so
# a step follows the product's measure without a critic's noise. PPO on the same runs
# (ppo_nbdl.yaml) plateaus below the recipe (docs/notes/training-studies.md).
algo: ars
env_id: neckgym/NBDLFrontal-v0
baseline: severity-scheduled       # tuned on this run's training scenarios; the zero action is it
env_kwargs:
  action_scale: symmetric          # a residual action is a signed correction in [-1, 1]
  action_groups: symmetric-groups  # 10 functional groups, both sides together (frontal loads are symmetric)
  control_interval_ms: 10          # each correction holds 10 ms; the recipe itself acts every 1 ms
  residual_scale: 0.5              # u = clip(u_recipe + 0.5 a, 0, 1)
  scenario_order: cycle            # env i rates every candidate on training run i
  onset_jitter_ms: 0               # nominal pulses: every candidate is rated on the same episodes
  amplitude_jitter: 0
  sensor_noise: 0
  channel_weight: 0                # the return is -(1 - R): the rating itself
  effort_weight: 0
  rating_weight: 1
  observe_pulse: true
  observe_only:                    # the vestibular and trunk senses (delayed 20 ms) and the pulse memory
    - head_angular_velocity_x
    - head_angular_velocity_y
    - head_angular_velocity_z
    - head_specific_force_x
    - head_specific_force_y
    - head_specific_force_z
    - t1_specific_force_x
    - t1_specific_force_y
    - t1_specific_force_z
    - pulse_time
    - pulse_peak_t1_specific_force
n_envs: scenarios                  # one env per training scenario
n_timesteps: 600000                # env steps; an iteration rates 16 candidates on every run (21 runs: 10,080 steps)
normalize:
  norm_obs: true
  norm_reward: false               # ARS scales its step by the returns' spread itself
  clip_obs: 10.0
policy: LinearPolicy
hyperparams:
  n_delta: 8                       # 8 directions, each tried + and -
  n_top: 4
  learning_rate: 0.05
  delta_std: 0.15                  # the search noise on the weights (normalised observations)
eval:
  freq: 20160                      # env steps between evaluations: two iterations on 21 runs
checkpoint_freq: 200000
