# PPO, full: 1 M control steps (10 ms each, ~33,000 episodes), about 46 minutes alone on 2 cores
# (Intel Xeon, 2026), five times the short run's budget with the same settings.
# Measured (README, "Training and evaluation"): the 1637 fold 0.674 on its four training
# volunteers (best at 888k steps; onset-and-hold 0.661) and 0.590 on 1637 held out; the 1636
# fold 0.646 on its four (onset-and-hold 0.640) and 0.663 on 1636 (the best recipe 0.677).
algo: ppo
env_id: neckgym/Frontal15g-v0
env_kwargs:
  action_scale: symmetric
  action_groups: symmetric-groups
  control_interval_ms: 10
n_envs: 16
n_timesteps: 1000000
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.97
policy: MlpPolicy
hyperparams:
  n_steps: 30
  batch_size: 240
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.97
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch: [128, 128]
  log_std_init: -1.0
eval:
  freq: 24000
checkpoint_freq: 100000
