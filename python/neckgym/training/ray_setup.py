"""Start Ray for the sweeps and RLlib training: embedded on this machine, or on a cluster.

Locally (no ``--address``) ``ray.init()`` starts an embedded Ray; its workers run this
interpreter, so they import the installed ``neckgym`` as the driver does.

On a cluster (``--address ray://head:10001`` or ``auto``) the workers need the package too.
It travels in Ray's runtime environment (``py_modules``):
- by default the built package directory ``python/neckgym`` with its compiled ``_core`` (the
  nodes must match this machine's OS, CPU architecture and Python version);
- or a wheel built with ``maturin build --release`` (``--wheel target/wheels/neckgym-*.whl``),
  which Ray pip-installs on each node; pass a wheel built for the nodes' platform.
The cluster's nodes need ray, gymnasium and numpy (and torch for RLlib) of the driver's versions.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any, Optional

import neckgym


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--address", help="a running Ray cluster (e.g. ray://head:10001 or auto); default: start Ray here")
    parser.add_argument("--wheel", type=Path, help="ship this neckgym wheel to the cluster instead of the package directory")
    parser.add_argument("--num-cpus", type=int, help="CPUs of the embedded Ray (default: all of this machine's)")


def runtime_env(wheel: Optional[Path]) -> dict[str, Any]:
    """What a cluster's workers need to import neckgym."""
    if wheel is not None:
        if not wheel.is_file() or wheel.suffix != ".whl":
            raise ValueError(f"--wheel: not a wheel file: {wheel}")
        return {"py_modules": [str(wheel.resolve())]}
    return {"py_modules": [str(Path(neckgym.__file__).resolve().parent)]}


def init(args: argparse.Namespace) -> None:
    import ray

    # our runs are short; the dashboard and usage report only slow the start
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if args.address:
        ray.init(address=args.address, runtime_env=runtime_env(args.wheel))
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False, configure_logging=False)
