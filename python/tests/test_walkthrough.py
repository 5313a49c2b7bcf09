"""docs/python.md's walk-through runs as written: every ```python block of its section
"A walk-through", in order, in one namespace, from the repository root."""

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def walkthrough_blocks():
    text = (ROOT / "docs" / "python.md").read_text()
    start = text.index("## A walk-through")
    end = text.index("\n## ", start + 1)
    return re.findall(r"```python\n(.*?)```", text[start:end], flags=re.S)


def test_the_walkthrough_runs(capsys):
    blocks = walkthrough_blocks()
    assert len(blocks) >= 6
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        namespace: dict = {}
        for idx, block in enumerate(blocks):
            exec(compile(block, f"docs/python.md walk-through block {idx + 1}", "exec"), namespace)
    finally:
        os.chdir(here)
    out = capsys.readouterr().out
    # What the blocks print, checked where the walk-through says what to expect.
    assert "pass force=True to overwrite it" in out
    assert "rotor.point_mass.mass_kg" in out
    assert "TransientResult" in out
    assert "simulated" in out
    assert "branches;" in out and "in mu:" in out
