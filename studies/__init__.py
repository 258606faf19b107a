"""The studies behind the validation, physiology, integrator and speed documents, and the long
robustness runs, each run from the root of a source checkout as ``python -m studies.<name>``
(they read and write the checkout's data/, docs/ and src/; the installed wheel leaves them out):

- ``derive_model``: the default model file from the shared data and the calibration;
- ``calibrate``: the passive parameters fitted to the NBDL runs within cited bounds;
- ``validation_report`` (with ``validation_matrix``): docs/validation.md and its figures;
- ``physiology_study``: docs/physiology.md, the lower neck against its range of motion;
- ``integrator_accuracy``: the implicit step against the converged reference (docs/integrator.md);
- ``speed_bars``: the speed bars in one session (docs/speed.md);
- ``fuzz_env`` and ``soak``: the env API under malformed input, and 10⁶ steps of memory and
  determinism.

``nbdl_cases`` holds what several of them share. They import the core package ``neckgym``; the
core never imports them.
"""

from pathlib import Path

# the source checkout (this package is studies/ at its root): its data/, docs/, src/ and the built CLI in target/
REPO = Path(__file__).resolve().parents[1]
