"""The example of docs/mppi.md runs as written and steers round the obstacle."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "mppi.md"


def test_the_documented_example_runs_and_avoids_the_obstacle(capsys):
    code = re.search(r"```python\n(.*?)```", DOC.read_text(), re.S).group(1)
    scope: dict = {}
    exec(compile(code, str(DOC), "exec"), scope)
    r = scope["result"]
    gap = min(((s - scope["centre"].numpy()) ** 2).sum() ** 0.5 for s in r.states)
    assert r.reached and gap > 0.2, (r.states[-1], gap)
