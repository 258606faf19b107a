# PPO (stable-baselines3) on impacts from any direction (neckgym/AnyDirection-v1): a feedback
# law that corrects the tuned single recipe (every muscle on as early as the 25 ms reaction
# allows, neckgym.training.baselines --task direction), rewarded by the neck injury index. The policy
# adds, per functional group, a correction from the delayed head and T1 senses and the pulse
# memory with its direction. `make direction-folds` trains it and rates it on held-out
# directions (docs/training.md).
#
# What it takes (docs/notes/training-studies.md, runs v1-v6): PPO's per-step noise hides a gain of 0.01 in an
# index whose terms are peaks, so here the exploration is state-dependent (gSDE) and drawn once
# per rollout, and a rollout is one episode per env: each episode's perturbation is consistent,
# as ARS's is. One env per training pulse (nominal pulses) so every update sees every pulse;
# 20 ms control (15 decisions) and 10 symmetric groups cut the noise's dimensions; gamma and
# lambda 1, as the return is -10 x the index itself; a small learning rate and clip range, as
# larger ones learned and then drifted back.
algo: ppo
env_id: neckgym/AnyDirection-v1
baseline: tuned-single             # tuned on the training pulses; the zero action is it
env_kwargs:
  action_scale: symmetric          # a residual action is a signed correction in [-1, 1]
  action_groups: symmetric-groups  # 10 functional groups, both sides together
  control_interval_ms: 20          # each correction holds 20 ms (the sensory delay); the recipe acts every 1 ms
  residual_scale: 1.0              # u = clip(u_recipe + a, 0, 1): a group can be switched off
  effort_weight: 0                 # the return is -10 x the injury index itself
  scenario_order: cycle            # env i runs training pulse i, every rollout
  onset_jitter_ms: 0               # nominal pulses
  amplitude_jitter: 0
  sensor_noise: 0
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
    - pulse_direction_x              # the direction of the pulse's peak, in T1's axes
    - pulse_direction_y
n_envs: scenarios                  # one env per training pulse (40)
n_timesteps: 150000                # env steps = 20 ms control steps (an episode is 10-15)
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 1.0
policy: MlpPolicy
hyperparams:
  n_steps: 15                      # one episode per env per rollout (600 steps)
  batch_size: 200
  n_epochs: 10
  learning_rate: 1.0e-4
  gamma: 1.0
  gae_lambda: 1.0
  clip_range: 0.1
  ent_coef: 0.0
  use_sde: true                    # state-dependent exploration,
  sde_sample_freq: -1              # drawn once per rollout: one perturbation per episode
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -2.0
eval:
  freq: 6000                       # env steps between evaluations (every training pulse, nominal)
checkpoint_freq: 50000
