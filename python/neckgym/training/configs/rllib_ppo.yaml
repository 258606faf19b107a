# RLlib PPO on the natively batched NeckVectorEnv (neckgym.training.rllib_train).
# 100 iterations × 960 env steps (96k steps of 10 ms, ~3,200 episodes): 10 minutes on 2 cores
# with the driver sampling; add remote runners (--env-runners) on a bigger machine.
# Expected (seed 0): the training episodes' ISO rating rises from ~0.58 to ~0.65 (README).
env_id: neckgym/Frontal15g-v0
env_kwargs:
  action_scale: symmetric          # excitation u = (a + 1) / 2
  action_groups: symmetric-groups  # 10 functional groups, both sides together
  control_interval_ms: 10          # 30 decisions per episode
  # every reward weight × 0.03 (the defaults are 1/6 and 0.01): episode returns of O(1), since
  # RLlib has no reward normalisation and its value head learns O(1) targets far faster
  channel_weight: 0.005
  effort_weight: 0.0003
env_runners:
  num_env_runners: 0               # sample in the driver; each remote runner takes a CPU
  num_envs_per_env_runner: 16      # envs per runner's NeckVectorEnv
  rollout_fragment_length: 60      # two episodes per env per iteration
normalize_obs: true                # RLlib's MeanStdFilter connector
training:
  train_batch_size_per_learner: 960
  minibatch_size: 240
  num_epochs: 6
  lr: 1.0e-3
  gamma: 0.97                      # a horizon of ~0.3 s
  lambda_: 0.95
  clip_param: 0.2
  use_kl_loss: false               # the clipped objective alone, as stable-baselines3's PPO
  vf_clip_param: 1000.0            # no value-loss clipping
model:
  fcnet_hiddens: [128, 128]
iterations: 100
