# SAC, short: 40k control steps of 10 ms (SAC updates every few steps, so it is slower per
# step than PPO and more sample-efficient); timing in the README.
algo: sac
env_id: neckgym/Frontal15g-v0
env_kwargs:
  action_scale: symmetric
  action_groups: symmetric-groups
  control_interval_ms: 10
n_envs: 4
n_timesteps: 40000
normalize:
  norm_obs: true
  norm_reward: false
  clip_obs: 10.0
policy: MlpPolicy
hyperparams:
  learning_rate: 3.0e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  train_freq: 4
  gradient_steps: 1
  gamma: 0.97
  tau: 0.005
policy_kwargs:
  net_arch: [256, 256]
eval:
  freq: 4000
checkpoint_freq: 20000
