# PPO (stable-baselines3) on impacts from any direction (neckgym/AnyDirection-v0): a feedback
# law that corrects the direction-scheduled recipe tuned on the training pulses
# (neckgym.training.direction_baselines), rewarded by the neck injury index. The recipe senses
# where the impact comes from and sets the feed-forward activation; the policy adds, per
# functional group and side, a correction from the delayed head and T1 senses and the pulse
# memory. `make direction-folds` trains it and rates it on held-out directions.
#
# What it takes (docs/training.md): the zero action is the recipe, so training starts at the
# oracle, not at passive; a small initial action noise (log_std -1.5) keeps the first rollouts
# near it; the reward is normalised, and gamma 0.99 spans a 300 ms episode of 30 steps, as the
# index's peaks are paid when they grow, often late in the episode.
algo: ppo
env_id: neckgym/AnyDirection-v0
baseline: tuned-single             # tuned on the training pulses; the zero action is it
env_kwargs:
  action_scale: symmetric          # a residual action is a signed correction in [-1, 1]
  action_groups: groups            # 20 functional groups, each side apart (lateral loads are not symmetric)
  control_interval_ms: 10          # each correction holds 10 ms; the recipe itself acts every 1 ms
  residual_scale: 0.5              # u = clip(u_recipe + 0.5 a, 0, 1)
  effort_weight: 0.001             # a tie-breaker: the injury index is what is rated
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
n_envs: 8
n_timesteps: 120000                # env steps = 10 ms control steps (an episode is 20-30)
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.99
policy: MlpPolicy
hyperparams:
  n_steps: 64
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -1.5
eval:
  freq: 8000                       # env steps between evaluations (every training pulse, nominal)
checkpoint_freq: 40000
