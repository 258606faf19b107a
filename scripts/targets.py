"""List which of the project's open targets are met: `make targets`.

A target is a test that fails while the target is unmet: in Rust an `#[ignore]`d test in
tests/integration/targets.rs, in Python a test marked `target` and `xfail(strict=True)`. This
runs them all (the ignored ones with `--ignored`, the xfails with `--runxfail`), writes the
runners' output to runs/targets.log and prints one row per target: met, or the failing
assertion's message. A met target should lose its ignore or xfail, so that `make test` keeps it.

Usage: python scripts/targets.py [--python PYTHON] [--no-python]
"""
import argparse
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def rust_targets():
    """(name, met, message) of every ignored Rust target."""
    run = subprocess.run(["cargo", "test", "--profile", "testing", "--test", "integration", "--", "targets::",
                          "--ignored", "--test-threads", "2"],
                         cwd=REPO, capture_output=True, text=True)
    out = run.stdout + run.stderr
    results = re.findall(r"^test (targets::\S+) \.\.\. (ok|FAILED)$", out, re.M)
    if not results:
        sys.exit(f"no Rust target ran:\n{out[-3000:]}")
    messages = dict(re.findall(r"thread '(targets::\S+)' \(\d+\) panicked at [^\n]*\n([^\n]*)", out))
    return out, [(name, status == "ok", messages.get(name, "")) for name, status in results]


def python_targets(python):
    """(name, met, message) of every Python test marked `target`, its xfail lifted."""
    run = subprocess.run([python, "-m", "pytest", "tests/python", "-q", "-m", "target", "--runxfail", "-rA",
                          "-p", "no:cacheprovider", "--tb=line"], cwd=REPO, capture_output=True, text=True)
    out = run.stdout + run.stderr
    if run.returncode == 5:  # no test is marked target
        return out, []
    results = re.findall(r"^(PASSED|FAILED) (\S+)", out, re.M)
    # --tb=line gives one "file:line: message" per failure, in the order of the summary's FAILED rows
    messages = iter(re.findall(r"^\S+\.py:\d+: (.*)$", out, re.M))
    return out, [(name, status == "PASSED", "" if status == "PASSED" else next(messages, "")) for status, name in results]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--python", default=str(REPO / ".venv" / "bin" / "python"))
    parser.add_argument("--no-python", action="store_true", help="the Rust targets only")
    args = parser.parse_args()
    log, rows = rust_targets()
    if not args.no_python:
        python_log, python_rows = python_targets(args.python)
        log, rows = log + python_log, rows + python_rows
    (REPO / "runs").mkdir(exist_ok=True)
    (REPO / "runs" / "targets.log").write_text(log)
    met = sum(m for _, m, _ in rows)
    print(f"{met} of {len(rows)} targets met (runners' output: runs/targets.log)\n")
    print("| target | met | measured |\n|---|---|---|")
    for name, is_met, message in rows:
        print(f"| `{name}` | {'yes: drop its ignore/xfail' if is_met else 'no'} | {message[:300]} |")


if __name__ == "__main__":
    main()
