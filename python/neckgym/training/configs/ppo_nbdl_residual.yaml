# PPO (stable-baselines3) on every NBDL frontal run at 8, 12 and 15 g: the residual feedback law
# of ars_nbdl.yaml, a correction to the severity-scheduled recipe tuned on the training runs,
# learned by PPO. The zero action is the recipe and the initial action noise is small
# (log_std -2), so the first rollouts stay near it; the return is the episode's rating,
# -(1 - R), paid at its end, so gamma 0.99 spans the 30 steps. PPO from scratch (ppo_nbdl.yaml)
# plateaus below the recipe; this one starts at it (docs/training.md).
algo: ppo
env_id: neckgym/NBDLFrontal-v0
baseline: severity-scheduled       # tuned on this run's training scenarios; the zero action is it
env_kwargs:
  action_scale: symmetric          # a residual action is a signed correction in [-1, 1]
  action_groups: symmetric-groups  # 10 functional groups, both sides together (frontal loads are symmetric)
  control_interval_ms: 10          # each correction holds 10 ms; the recipe itself acts every 1 ms
  residual_scale: 0.5              # u = clip(u_recipe + 0.5 a, 0, 1)
  scenario_order: cycle            # env i runs training run i, every rollout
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
n_envs: scenarios                  # one env per training run, each rollout every run once
n_timesteps: 60000                 # env steps = 10 ms control steps (an episode is 25-30)
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.99
policy: MlpPolicy
hyperparams:
  n_steps: 30                      # one episode per env per rollout
  batch_size: 210
  n_epochs: 10
  learning_rate: 1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -2.0
eval:
  freq: 6300                       # env steps between evaluations: 10 rollouts of 21 runs
checkpoint_freq: 30000
