# PPO, short, residual: the ppo_short settings, but the policy corrects the onset-and-hold
# recipe (LS-DYNA neck study: every muscle on at 74 ms for 100 ms) instead of setting the excitations
# from nothing. The zero action is the recipe, so training starts from the literature's prior.
algo: ppo
env_id: neckgym/Frontal15g-v0
env_kwargs:
  action_scale: symmetric          # a residual action is a signed correction in [-1, 1]
  action_groups: symmetric-groups  # 10 functional groups, both sides together (frontal loads are symmetric)
  control_interval_ms: 10          # each correction holds 10 ms; the recipe itself acts every 1 ms
  baseline_recipe: onset-and-hold  # the literature default, not chosen on any volunteer
  residual_scale: 0.5              # u = clip(u_recipe + 0.5 a, 0, 1)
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
