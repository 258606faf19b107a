# PPO on every NBDL frontal run at 8, 12 and 15 g (each severity drawn alike), from scratch:
# the ppo_short settings with the pulse memory in the observation. Plateaus below the
# severity-scheduled recipe (docs/notes/training-studies.md); ars_nbdl.yaml is the demo config.
algo: ppo
env_id: neckgym/NBDLFrontal-v0
env_kwargs:
  action_scale: symmetric          # SB3's recommended [-1, 1]; excitation u = (a + 1) / 2
  action_groups: symmetric-groups  # 10 functional groups, both sides together (frontal loads are symmetric)
  control_interval_ms: 10          # hold each excitation 10 ms: 30 decisions per episode
  observe_pulse: true              # the time since the pulse's onset and its peak, from the delayed T1 signal
n_envs: 16
n_timesteps: 200000                # env steps = 10 ms control steps (an episode is 30)
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.97
policy: MlpPolicy
hyperparams:
  n_steps: 30                      # one episode per env per rollout
  batch_size: 240
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.97                      # a horizon of ~0.3 s
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch: [128, 128]
  log_std_init: -1.0
eval:
  freq: 4800                       # env steps between evaluations
checkpoint_freq: 20000             # env steps between checkpoints
