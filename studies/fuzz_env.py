"""Fuzz the Python env API: random configs, reset options, actions, seeds, render sizes,
recipe specs and saved states, many of them malformed (wrong shapes and dtypes, NaN, inf,
huge values, wrong types, unknown keys).

Every call either works or raises one of the refusals a caller can catch (ValueError,
TypeError, OverflowError for an integer past its C type, RuntimeError for a call out of
order); anything else, a pyo3 panic above all, is a crash. After each refusal the env must
still reset and step. A hard crash (abort, segfault) ends this process, so a run that
finishes at all has survived every input.

    python -m studies.fuzz_env                          # the long run, 10⁵ cases (make fuzz)
    python -m studies.fuzz_env --cases 300 --seed 1     # a short one
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any, Callable

import numpy as np

import neckgym
from neckgym import _core

REFUSALS = (ValueError, TypeError, OverflowError, RuntimeError)
SCENARIOS = ["nbdl-15g-frontal", "nbdl-15g-frontal-1637", "frontal-8g", "lateral-7g", "rear-4.5g"]
DURATION_MS = 12  # short episodes keep a case cheap
ODD_VALUES: list[Any] = [
    math.nan, math.inf, -math.inf, 1e308, -1e308, 1e9, -1e9, 0, -0.0, 1, -1, 2**63, -(2**63), 2**70,
    1e-300, True, False, None, "", "x" * 300, "nbdl-15g-frontal", [], [1, 2], {}, {"a": 1},
    np.float32(0.5), np.float64(math.nan), np.int64(7), np.array([1.0]),
]


class Fuzzer:
    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.defaults = neckgym.default_config()
        self.counts: dict[str, Counter] = defaultdict(Counter)
        self.crashes: list[str] = []
        self.env = neckgym.NeckEnv(duration_ms=DURATION_MS, render_mode="rgb_array")
        self.env.reset(seed=0)

    # ---------------------------------------------------------------- inputs
    def odd(self) -> Any:
        return ODD_VALUES[self.rng.integers(len(ODD_VALUES))]

    def number_near(self, x: Any) -> Any:
        """A valid value perturbed: scaled, negated or replaced by an odd one."""
        r = self.rng.random()
        if r < 0.3 or not isinstance(x, (int, float)) or isinstance(x, bool):
            return self.odd()
        if r < 0.6:
            return x * float(10 ** self.rng.uniform(-3, 6))
        if r < 0.8:
            return -x
        return x

    def config(self) -> dict[str, Any]:
        config: dict[str, Any] = {"duration_ms": DURATION_MS}
        for _ in range(self.rng.integers(1, 4)):
            key = list(self.defaults)[self.rng.integers(len(self.defaults))] if self.rng.random() < 0.9 else "no_such_key"
            default = self.defaults.get(key)
            if key == "scenarios" and self.rng.random() < 0.5:
                config[key] = [SCENARIOS[self.rng.integers(len(SCENARIOS))], self.odd()][: self.rng.integers(0, 3)]
            elif isinstance(default, str) and self.rng.random() < 0.5:
                config[key] = default[::-1] if self.rng.random() < 0.5 else default.upper()
            else:
                config[key] = self.number_near(default)
        return config

    def options(self) -> Any:
        if self.rng.random() < 0.05:
            return self.odd()
        keys = ["scenario", "onset_shift_ms", "amplitude_scale", "sensor_noise", "nominal", "bogus"]
        valid = {"scenario": "nbdl-15g-frontal", "onset_shift_ms": 5.0, "amplitude_scale": 1.0, "sensor_noise": 0.01, "nominal": True}
        options = {}
        for _ in range(self.rng.integers(1, 4)):
            key = keys[self.rng.integers(len(keys))]
            options[key] = self.number_near(valid.get(key, 0.0))
        return options

    def action(self) -> Any:
        size = self.env.action_space.shape[0]
        r = self.rng.random()
        if r < 0.1:
            return self.odd()
        shape = (size,) if r < 0.7 else tuple(int(n) for n in self.rng.integers(0, 80, self.rng.integers(0, 3)))
        dtype = [np.float32, np.float64, np.float16, np.int64, np.bool_, np.complex64, object][self.rng.integers(7)]
        a = self.rng.normal(0.5, 10.0 ** self.rng.uniform(-2, 40), shape)
        if a.size and self.rng.random() < 0.3:
            a.flat[self.rng.integers(a.size)] = [math.nan, math.inf, -math.inf][self.rng.integers(3)]
        with np.errstate(all="ignore"):
            return a.astype(dtype) if dtype is not object else a.astype(object)

    def spec(self) -> Any:
        base = ["passive", "reflex-step:level=0.5,delay_ms=15", "onset-and-hold:hold_ms=50", "trigger-reflex-curve"]
        s = base[self.rng.integers(len(base))]
        r = self.rng.random()
        if r < 0.2:
            return self.odd()
        if r < 0.6:
            i = int(self.rng.integers(len(s) + 1))
            return s[:i] + "".join(chr(int(c)) for c in self.rng.integers(32, 127, self.rng.integers(0, 4))) + s[i:]
        return s.replace("0.5", str(self.number_near(0.5)))

    # ---------------------------------------------------------------- cases
    def call(self, target: str, fn: Callable[[], Any]) -> bool:
        """Run one input; count it accepted, refused (with the exception type) or crashed."""
        self.counts[target]["tried"] += 1
        try:
            fn()
        except REFUSALS as e:
            self.counts[target]["refused"] += 1
            self.counts[target][f"refused {type(e).__name__}"] += 1
            if not str(e):
                self.crash(target, f"a {type(e).__name__} without a message")
            return False
        except BaseException as e:  # noqa: BLE001 - a pyo3 PanicException is a BaseException
            if isinstance(e, KeyboardInterrupt):
                raise
            self.crash(target, f"{type(e).__name__}: {e}")
            return False
        self.counts[target]["accepted"] += 1
        return True

    def crash(self, target: str, what: str) -> None:
        self.counts[target]["crashed"] += 1
        self.crashes.append(f"{target}: {what}")

    def still_usable(self) -> None:
        """The env resets and steps after whatever came before."""
        try:
            self.env.reset(seed=1)
            self.env.step(np.full(self.env.action_space.shape, 0.5, np.float32))
        except BaseException as e:  # noqa: BLE001
            self.crash("usable after a refusal", f"{type(e).__name__}: {e}")
            self.env = neckgym.NeckEnv(duration_ms=DURATION_MS, render_mode="rgb_array")
            self.env.reset(seed=0)

    def step_to_end(self, env: Any) -> None:
        for _ in range(DURATION_MS + 1):
            *_, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                return

    def one_case(self) -> None:
        kind = self.rng.integers(8)
        if kind == 0:
            config = self.config()
            self.call("config", lambda: self.step_to_end(self.make(config)))
        elif kind == 1:
            options = self.options()
            self.call("reset options", lambda: self.env.reset(seed=int(self.rng.integers(100)), options=options))
        elif kind == 2:
            action = self.action()
            if self.call("action", lambda: self.env.step(action)):
                self.env.reset(seed=0)
        elif kind == 3:
            seed = self.odd() if self.rng.random() < 0.5 else int(self.rng.integers(-10, 2**40))
            self.call("seed", lambda: self.env.reset(seed=seed))
        elif kind == 4:
            size = (self.number_near(64), self.number_near(48))
            self.call("render size", lambda: self.make({"duration_ms": DURATION_MS}, render_mode="rgb_array", render_size=size).reset(seed=0))
        elif kind == 5:
            spec = self.spec()
            self.call("controller spec", lambda: neckgym.recipes.Recipe(spec).act(self.env))
        elif kind == 6:
            state = json.dumps(self.env.core.get_state(0))  # a saved state corrupted as text: set_state reads old pickles' JSON too
            i = int(self.rng.integers(len(state)))
            mutated = state[:i] + str(self.odd())[:8] + state[i + int(self.rng.integers(0, 20)):]
            self.call("saved state", lambda: self.env.core.set_state(0, mutated))
        else:
            n = self.number_near(2)
            self.call("num_envs", lambda: neckgym.NeckVectorEnv(num_envs=n, duration_ms=DURATION_MS).reset(seed=0))
        self.still_usable()

    def make(self, config: dict[str, Any], **kwargs: Any) -> neckgym.NeckEnv:
        env = neckgym.NeckEnv(**kwargs, **config)
        env.reset(seed=0)
        return env

    def report(self) -> str:
        lines = [f"{'target':<26} {'tried':>7} {'accepted':>9} {'refused':>8} {'crashed':>8}  refusals by type"]
        for target, c in sorted(self.counts.items()):
            kinds = ", ".join(f"{k.split()[1]} {v}" for k, v in sorted(c.items()) if k.startswith("refused "))
            lines.append(f"{target:<26} {c['tried']:>7} {c['accepted']:>9} {c['refused']:>8} {c['crashed']:>8}  {kinds}")
        return "\n".join(lines)


def run(cases: int, seed: int = 0, progress: bool = False) -> Fuzzer:
    fuzzer = Fuzzer(seed)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cases, unit="case")
    for _ in range(cases):
        fuzzer.one_case()
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return fuzzer


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=100000, help="inputs to try (default 10⁵)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="write the counts to this file")
    args = parser.parse_args(argv)
    if args.cases < 1:
        parser.error("--cases must be ≥ 1")
    start = time.perf_counter()
    fuzzer = run(args.cases, args.seed, progress=True)
    print(fuzzer.report())
    print(f"{args.cases} cases in {time.perf_counter() - start:.0f} s, {len(fuzzer.crashes)} crashed; neckgym {_core.__version__}")
    for c in fuzzer.crashes[:20]:
        print("  crash:", c)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        with open(args.json, "w") as f:
            json.dump({t: dict(c) for t, c in fuzzer.counts.items()} | {"crashes": fuzzer.crashes}, f, indent=1)
    return 1 if fuzzer.crashes else 0


if __name__ == "__main__":
    sys.exit(main())
