"""The README's "Your own diagram" example (examples/compose.py), executed: a short span on the
UR5e through ``controllers.AddContactControlLoop``; and the README's lines are the example's."""

import importlib.util
import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "compose.py"


def _load():
    spec = importlib.util.spec_from_file_location("compose_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_compose_example_runs_and_the_tool_follows_the_nominal_ds(capsys):
    duration = 0.3
    logs = _load().main(["--duration", str(duration)])
    assert "tool at" in capsys.readouterr().out
    p, v, x_cmd = logs["p_WT"], logs["v_WT"], logs["x_cmd"]
    np.testing.assert_allclose(p[0], [0.45, -0.35, 0.6], atol=1e-6)  # the IK's start
    assert np.linalg.norm(p[-1] - p[0]) > 0.05  # the nominal DS moved it
    # The controller realizes each tick's command: the latched sample at t_(k+1) holds tick k's
    # [p + h v + h^2 a / 2, v + h a], and the tool must be there at t_(k+1). The DS measured the
    # state one plant step after the logged sample (sampled output ports), so the tool arrives
    # v dt later than the raw comparison says (dt = 1 ms, the plant step).
    # A regression guard (a limit a little above what the code gives today), far below the travel.
    dt = 1e-3
    error = np.linalg.norm(p[1:] + dt * v[1:] - x_cmd[1:, :3], axis=1)
    assert error.max() < 5e-5


def _code(line: str) -> str:
    """A line without its comment and indentation (no line here has a '#' inside a string)."""
    return line.split("#", 1)[0].strip()


def test_the_readmes_example_is_examples_compose_py():
    """Every code line of the README's example (after ``<!-- compose-example -->``) is a line of
    examples/compose.py, in the same order: the README shows the tested code, not a copy."""
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- compose-example -->\n```python\n(.*?)\n```", readme, re.S)
    assert block, "README.md: no ```python block after <!-- compose-example -->"
    shown = [_code(line) for line in block.group(1).splitlines() if _code(line)]
    example = [_code(line) for line in EXAMPLE.read_text().splitlines()]
    assert len(shown) > 10
    at = 0
    for line in shown:
        assert line in example[at:], f"README's {line!r} is not in examples/compose.py (in order)"
        at = example.index(line, at) + 1
