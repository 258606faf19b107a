"""Watch one nominal episode: an animated GIF, or a grid of frames at chosen times.

A trained SB3 policy (its run.json and VecNormalize stats found and loaded as
neckgym.training.evaluate does) or a fixed recipe runs one scenario's nominal episode (no onset
shift, no amplitude jitter, no sensor noise; seed 0) through ``neckgym.NeckEnv`` in
``render_mode="rgb_array"``: sagittal and coronal views with the camera on T1, captioned with
the time, scenario and head angles relative to T1.

    python -m neckgym.training.record_episode --policy runs/demo/best_model.zip     # runs/demo/policy_nbdl-15g-frontal.gif
    python -m neckgym.training.record_episode --controller reflex-step --scenario rear-4.5g --frame-ms 2
    python -m neckgym.training.record_episode --controller reflex-step --grid 0,100,150,200 --out docs/figures/render_frames.png

The GIF holds a frame every ``--frame-ms`` of simulated time (default 5 ms) played at
``--fps`` (default 20): 100 ms of impact per second, 10× slower than real time.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np
from tqdm import tqdm

import neckgym
from neckgym.registration import resolve_kwargs

from .episodes import DEFAULT_ENV_ID, NOMINAL_SEED, RECIPE_ACTION_FORMAT, Controller, has_reference, recipe_controller, scenario_kwargs
from .policy import LearnedPolicy, check_policy_file, find_vecnormalize, load_run

DEFAULT_SCENARIO = "nbdl-15g-frontal"
DEFAULT_SIZE = (640, 360)
# GIF frame delays are whole centiseconds
GIF_DELAY_STEP_MS = 10


@dataclass
class Source:
    """What acts in the episode and the env config it acts in."""

    name: str  # "policy" or the recipe spec
    controller: Controller
    env_kwargs: dict
    default_dir: Path  # where outputs go without --out


def policy_source(policy_path: str, scenario: str, vecnormalize: Optional[str], normalize: bool) -> Source:
    """A saved policy in its training env config (as neckgym.training.evaluate loads it)."""
    policy_file = check_policy_file(policy_path)
    run = load_run(policy_file)
    stats = None
    if normalize:
        stats = Path(vecnormalize) if vecnormalize else find_vecnormalize(policy_file)
        if not stats.is_file():
            raise FileNotFoundError(f"VecNormalize stats not found: {stats}")
    kwargs = scenario_kwargs(run.env_kwargs, scenario, has_reference(run.env_kwargs, scenario))
    return Source("policy", LearnedPolicy(policy_file, run, stats, kwargs), kwargs, policy_file.parent)


def recipe_source(spec: str, scenario: str) -> Source:
    """A fixed recipe in the default env config with the recipes' action format."""
    base = resolve_kwargs(DEFAULT_ENV_ID, {})
    kwargs = {**scenario_kwargs(base, scenario, has_reference(base, scenario)), **RECIPE_ACTION_FORMAT}
    return Source(spec, recipe_controller(spec), kwargs, Path("runs") / "recipes")


def file_stem(name: str, scenario: str) -> str:
    """`<controller>_<scenario>` with characters unsafe in file names (':', ',', '=', '/') as '-'."""
    return re.sub(r"[^A-Za-z0-9@._-]+", "-", f"{name}_{Path(scenario).stem if scenario.endswith('.csv') else scenario}")


def parse_times_ms(text: str) -> list[float]:
    """'0,100,150' → [0.0, 100.0, 150.0]; raises ValueError naming a bad entry."""
    times = []
    for part in text.split(","):
        try:
            t = float(part)
        except ValueError:
            raise ValueError(f"--grid: {part.strip()!r} is not a time in ms (expected e.g. 0,100,150,200)") from None
        if not (np.isfinite(t) and t >= 0):
            raise ValueError(f"--grid: times must be finite and ≥ 0 ms, got {part.strip()}")
        times.append(t)
    if not times:
        raise ValueError("--grid: give at least one time in ms")
    return times


def record(
    source: Source,
    scenario: str,
    times_ms: Optional[Sequence[float]] = None,
    every_ms: Optional[float] = None,
    size: tuple[int, int] = DEFAULT_SIZE,
    progress: bool = True,
) -> list[tuple[float, np.ndarray]]:
    """Run the nominal episode and return (time ms, frame) pairs: the first step at or after each
    of `times_ms`, or one every `every_ms` to the episode's end. A wanted time past the
    episode's end raises ValueError, an episode that fails before it RuntimeError."""
    if (times_ms is None) == (every_ms is None):
        raise ValueError("give either times_ms or every_ms")
    env = neckgym.NeckEnv(render_mode="rgb_array", render_size=size, **source.env_kwargs)
    obs, info = env.reset(seed=NOMINAL_SEED, options={"scenario": scenario, "nominal": True})
    pending = sorted(times_ms) if times_ms is not None else []
    next_ms = 0.0  # the next every_ms frame
    frames: list[tuple[float, np.ndarray]] = []
    t_ms = info["time_ms"]
    bar = tqdm(desc=f"{source.name} · {scenario}", unit=" step", disable=not progress)
    try:
        while True:
            # one frame stands for every wanted time its step reaches (1e-6 ms: the float clock)
            if every_ms is not None and t_ms >= next_ms - 1e-6:
                frames.append((t_ms, env.render()))
                while next_ms <= t_ms + 1e-6:
                    next_ms += every_ms
            if pending and pending[0] <= t_ms + 1e-6:
                frame = env.render()
                while pending and pending[0] <= t_ms + 1e-6:
                    frames.append((t_ms, frame))
                    pending.pop(0)
            if times_ms is not None and not pending:
                return frames
            action = np.asarray(source.controller(env, obs), dtype=np.float32)
            obs, _, terminated, truncated, info = env.step(action)
            t_ms = info["time_ms"]
            bar.update()
            if terminated and (pending or every_ms is not None):
                raise RuntimeError(f"{scenario}: the episode failed at {t_ms:g} ms ({info.get('failure')})")
            if truncated:
                if every_ms is not None:
                    frames.append((t_ms, env.render()))
                    return frames
                if pending and pending[0] <= t_ms + 1e-6:
                    continue  # the loop's top takes the last frame
                raise ValueError(
                    f"{scenario} ends at {t_ms:g} ms: no frame at {', '.join(f'{t:g}' for t in pending)} ms"
                )
    finally:
        bar.close()


def frame_grid(frames: Sequence[np.ndarray], columns: int) -> np.ndarray:
    """Frames tiled row by row, `columns` across, with 4 px grey gutters."""
    h, w, _ = frames[0].shape
    rows = -(-len(frames) // columns)
    gutter = 4
    grid = np.full((rows * h + (rows - 1) * gutter, columns * w + (columns - 1) * gutter, 3), 160, dtype=np.uint8)
    for k, frame in enumerate(frames):
        r, c = divmod(k, columns)
        grid[r * (h + gutter) : r * (h + gutter) + h, c * (w + gutter) : c * (w + gutter) + w] = frame
    return grid


def write_gif(path: Path, frames: Sequence[np.ndarray], fps: float) -> None:
    """An endlessly looping GIF; the frame delay is rounded to GIF's 10 ms steps."""
    from PIL import Image

    delay_ms = max(GIF_DELAY_STEP_MS, round(1000.0 / fps / GIF_DELAY_STEP_MS) * GIF_DELAY_STEP_MS)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=delay_ms, loop=0, optimize=False)


def write_png(path: Path, image: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(image).save(path)


def parse_size(text: str) -> tuple[int, int]:
    """'640x360' → (640, 360)."""
    match = re.fullmatch(r"\s*(\d+)\s*[x×]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"--size must read WIDTHxHEIGHT (e.g. 640x360), got {text!r}")
    w, h = int(match.group(1)), int(match.group(2))
    if w < 16 or h < 16:
        raise argparse.ArgumentTypeError(f"--size must be at least 16x16, got {w}x{h}")
    return w, h


def positive(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (np.isfinite(x) and x > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return x


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--policy", help="an SB3 model zip of a training run (run.json beside it or one level up)")
    who.add_argument("--controller", help="a fixed recipe spec, e.g. reflex-step or 'reflex-step:level=0.5,delay_ms=15'")
    parser.add_argument("--scenario", default=DEFAULT_SCENARIO, help=f"scenario name or sled-test CSV (default {DEFAULT_SCENARIO})")
    parser.add_argument("--out", type=Path, help="output file (default: <policy dir or runs/recipes>/<controller>_<scenario>.gif, or _frames.png with --grid)")
    parser.add_argument("--grid", help="instead of a GIF, a PNG grid of the frames at these times (ms), e.g. 0,100,150,200")
    parser.add_argument("--columns", type=int, default=2, help="frames across the --grid (default 2)")
    parser.add_argument("--frame-ms", type=positive, default=5.0, help="simulated time between GIF frames (ms, default 5)")
    parser.add_argument("--fps", type=positive, default=20.0, help="GIF playback frames per second (default 20)")
    parser.add_argument("--size", type=parse_size, default=DEFAULT_SIZE, help="frame size WIDTHxHEIGHT (default 640x360)")
    parser.add_argument("--vecnormalize", help="the policy's VecNormalize stats (default: its matching file beside it)")
    parser.add_argument("--no-vecnormalize", action="store_true", help="the policy was trained without VecNormalize")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.policy is None and (args.vecnormalize or args.no_vecnormalize):
        parser.error("--vecnormalize and --no-vecnormalize go with --policy")
    if args.columns < 1:
        parser.error(f"--columns must be at least 1, got {args.columns}")
    try:
        times = parse_times_ms(args.grid) if args.grid is not None else None
        if args.policy is not None:
            source = policy_source(args.policy, args.scenario, args.vecnormalize, not args.no_vecnormalize)
        else:
            source = recipe_source(args.controller, args.scenario)
        suffix = "_frames.png" if times is not None else ".gif"
        out = args.out or source.default_dir / (file_stem(source.name, args.scenario) + suffix)
        if out.suffix.lower() != suffix[-4:]:
            raise ValueError(f"--out {out}: {'a --grid is written as .png' if times is not None else 'the animation is written as .gif'}")
        frames = record(source, args.scenario, times, None if times is not None else args.frame_ms, args.size, not args.no_progress)
        out.parent.mkdir(parents=True, exist_ok=True)
        if times is not None:
            write_png(out, frame_grid([f for _, f in frames], min(args.columns, len(frames))))
            print(f"{out}: frames at {', '.join(f'{t:g}' for t, _ in frames)} ms of {args.scenario} ({source.name})")
        else:
            write_gif(out, [f for _, f in frames], args.fps)
            slow = 1000.0 / (args.frame_ms * args.fps)
            print(f"{out}: {len(frames)} frames, {frames[-1][0]:g} ms of {args.scenario} ({source.name}), {slow:g}× slower than real time")
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"record_episode.py: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
