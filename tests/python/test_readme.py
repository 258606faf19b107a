"""The README's Quickstart is examples/quickstart.py, and it runs as written (its user sled test
is an example file beside it)."""

import re
import runpy
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "examples" / "quickstart.py"


def test_the_quickstart_is_the_example_file():
    readme = (REPO / "README.md").read_text()
    quickstart = readme[readme.index("## Quickstart"):]
    code = re.search(r"```python\n(.*?)```", quickstart, re.S).group(1)
    assert code == QUICKSTART.read_text()


def test_the_quickstart_runs_as_written(capsys):
    runpy.run_path(str(QUICKSTART), run_name="__main__")
    printed = capsys.readouterr().out.split()
    assert len(printed) >= 6 and all(float(v) == float(v) for v in printed[-2:]), printed
