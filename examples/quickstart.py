from pathlib import Path

import gymnasium as gym
import numpy as np
import neckgym

env = gym.make("neckgym/NBDLFrontal-v0")         # the NBDL 8, 12 and 15 g runs, corridor tracking
obs, info = env.reset(seed=0)
while True:
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    if terminated or truncated:
        break
summary = info["episode_summary"]                 # the whole episode, rated
print(summary["iso_rating"], summary["injury"]["nij"])

policy = neckgym.recipes.reflex_step(level=1.0, delay_ms=25)   # a fixed recipe, same code path
obs, info = env.reset(seed=0, options={"scenario": "nbdl-8g-frontal-1590", "nominal": True})
action = policy.act(env)
# below a 7.2 g early T1 peak the 8 g setting, above it full activation
scheduled = neckgym.recipes.severity_scheduled(["reflex-step:level=0.5", "onset-and-hold"], bounds_g=[7.2])

# fixed recipes only, no env: many simulations rated in parallel in Rust (sweeps); each result is
# the `neckgym rate --json` report, and model_path="my_model.json" rates another model file
ratings = neckgym.rate([("nbdl-15g-frontal@6g", "reflex-step:level=0.5"), ("rear-4.5g", "passive")])
print(ratings[0]["overall"], ratings[1]["injury"]["nic_m2_s2"])

# open-loop rollouts, as mujoco.rollout: excitations (rollouts, steps, muscles) in, each rollout
# run to its end in Rust; bit-identical to stepping the env with the same actions
u = np.full((2, 300, 72), 0.3, np.float32)
my_sled_test = str(Path(__file__).parent / "sled_tests" / "frontal_pulse.csv")   # your own sled-test CSV (an example here)
out = neckgym.rollout("neckgym/AnyDirection-v1", ["kang-side", my_sled_test], u, responses=True)
print(out[0]["episode_summary"]["injury"]["injury_index"]["index"], out[1]["responses"]["head_y_rot_deg"].max())
