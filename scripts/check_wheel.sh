#!/usr/bin/env bash
# The installed wheel is lean and works outside a checkout (make wheel-check): build the wheel
# (maturin reuses target/, so this is quick after `make python`), fail if it holds any module of
# a studies/ folder (the studies run from a checkout, `python -m studies.<name>`), install it with
# its core dependencies alone (numpy, gymnasium) into a clean venv, and from an empty directory
# run `neckgym --help`, the README's Quickstart (examples/quickstart.py), `neckgym describe` and
# `neckgym.rate` of an example sled test. Fail too if any of that wrote into the venv (bytecode
# caches aside) or into the checkout.
set -euo pipefail

REPO="$(cd "$(dirname "$0")/.." && pwd)"
cd "$REPO"
# the interpreter `maturin develop` builds for (the repo's venv), so that target/ is reused
PY="$REPO/.venv/bin/python"
UV="$REPO/.venv/bin/uv"
EXAMPLE="$REPO/examples/sled_tests/oblique_pulse.csv"      # T1's pulse alone
RATED="$REPO/examples/sled_tests/lateral_with_corridor.csv"  # with a reference corridor to rate against
unset PYTHONPATH VIRTUAL_ENV

TMP="$(mktemp -d "${TMPDIR:-/tmp}/neckgym-wheel.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT

fail() { echo "wheel-check FAILED: $*" >&2; exit 1; }

# the checkout as it is before: what the check must leave as it found it (ignored paths too,
# by directory: target/ changes inside, which the build is allowed to do)
git -C "$REPO" status --porcelain --ignored --untracked-files=normal > "$TMP/status.before"

# 1. build the wheel
"$REPO/.venv/bin/maturin" build --release --quiet --interpreter "$PY" --out "$TMP/dist"
shopt -s nullglob
wheels=("$TMP"/dist/*.whl)
shopt -u nullglob
[ "${#wheels[@]}" -eq 1 ] || fail "expected one wheel in $TMP/dist, found ${#wheels[@]}"
WHEEL="${wheels[0]}"

# 2. what it holds: no studies, and the parts that install
"$PY" -c 'import sys, zipfile; print("\n".join(zipfile.ZipFile(sys.argv[1]).namelist()))' "$WHEEL" > "$TMP/files"
if grep -E '(^|/)studies/' "$TMP/files" > "$TMP/studies"; then
  fail "the wheel holds studies modules: $(tr '\n' ' ' < "$TMP/studies")"
fi
for part in neckgym/__init__.py neckgym/env.py neckgym/recipes.py neckgym/registration.py neckgym/cli.py \
            neckgym/bench.py neckgym/env_reference.py neckgym/training/__init__.py; do
  grep -qxF "$part" "$TMP/files" || fail "the wheel lacks $part"
done
grep -qE '^neckgym/_core\..*(so|pyd)$' "$TMP/files" || fail "the wheel lacks the extension neckgym._core"

# 3. a clean venv with the wheel and its core dependencies alone
if [ -x "$UV" ]; then
  "$UV" venv --quiet --python "$PY" "$TMP/venv"
  "$UV" pip install --quiet --python "$TMP/venv/bin/python" "$WHEEL"
else
  "$PY" -m venv "$TMP/venv"
  "$TMP/venv/bin/python" -m pip install --quiet "$WHEEL"
fi
VPY="$TMP/venv/bin/python"

# 4. run it from an empty directory, outside the checkout; nothing may write into the venv
touch "$TMP/marker"
mkdir "$TMP/work"
cd "$TMP/work"
[ "$(PATH="$TMP/venv/bin:$PATH" command -v neckgym)" = "$TMP/venv/bin/neckgym" ] || fail "neckgym is not on the venv's PATH"
"$TMP/venv/bin/neckgym" --help > /dev/null || fail "neckgym --help"
"$VPY" "$REPO/examples/quickstart.py" > "$TMP/quickstart.out" || fail "examples/quickstart.py (the README's Quickstart)"
"$TMP/venv/bin/neckgym" describe --scenario "$EXAMPLE" > /dev/null || fail "neckgym describe --scenario $EXAMPLE"
"$VPY" - "$RATED" "$TMP/venv" <<'EOF' || fail "neckgym.rate of $RATED"
import sys

import neckgym

assert neckgym.__file__.startswith(sys.argv[2]), f"neckgym imported from {neckgym.__file__}, not the venv"
[rating] = neckgym.rate([(sys.argv[1], "reflex-step")])
assert 0.0 < rating["overall"] < 1.0, rating["overall"]
try:
    import studies  # noqa: F401
except ImportError:
    pass
else:
    raise AssertionError("the studies import outside a checkout")
print(f"rated {sys.argv[1]}: overall {rating['overall']:.3f}")
EOF
cd "$REPO"

written="$(find "$TMP/venv" -newer "$TMP/marker" -type f -not -path '*__pycache__*')"
[ -z "$written" ] || fail "running the package wrote into the venv: $written"
git -C "$REPO" status --porcelain --ignored --untracked-files=normal > "$TMP/status.after"
diff "$TMP/status.before" "$TMP/status.after" > "$TMP/status.diff" || fail "the checkout changed: $(cat "$TMP/status.diff")"
[ -z "$(ls -A "$TMP/work")" ] || fail "the run wrote into its working directory: $(ls -A "$TMP/work" | tr '\n' ' ')"

size_kb=$(( ($(stat -c %s "$WHEEL") + 1023) / 1024 ))
echo "PASS wheel-check: $(basename "$WHEEL"), ${size_kb} kB, $(wc -l < "$TMP/files") files, no studies; installed with numpy and gymnasium alone, neckgym --help, the Quickstart, describe and rate ran outside the checkout"
