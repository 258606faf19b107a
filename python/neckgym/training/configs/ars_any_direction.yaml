# ARS (sb3-contrib, Mania et al. 2018) on impacts from any direction (neckgym/AnyDirection-v1):
# the same residual feedback law as ppo_any_direction.yaml, searched by random perturbations of
# a linear policy, each candidate rated on every training pulse's nominal episode. The baseline
# algorithm beside PPO (docs/training.md).
algo: ars
env_id: neckgym/AnyDirection-v1
baseline: tuned-single             # tuned on the training pulses; the zero action is it
env_kwargs:
  action_scale: symmetric
  action_groups: groups            # 20 functional groups, each side apart
  control_interval_ms: 10
  residual_scale: 0.5
  scenario_order: cycle            # env i rates every candidate on training pulse i
  onset_jitter_ms: 0               # nominal pulses: every candidate is rated on the same episodes
  amplitude_jitter: 0
  sensor_noise: 0
  effort_weight: 0                 # the return is -10 x the injury index itself
  observe_pulse: true
  observe_only:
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
n_envs: scenarios                  # one env per training pulse
n_timesteps: 400000                # an iteration rates 16 candidates on 40 pulses (~17,000 steps)
normalize:
  norm_obs: true
  norm_reward: false
  clip_obs: 10.0
policy: LinearPolicy
hyperparams:
  n_delta: 8
  n_top: 4
  learning_rate: 0.05
  delta_std: 0.15
eval:
  freq: 34000                      # two iterations
checkpoint_freq: 120000
