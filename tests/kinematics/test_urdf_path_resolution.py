"""Relative urdf_file paths resolve against the class that declared them (issue 11 item 4)."""

import json
from pathlib import Path

import pytest

import mantra
from helpers import run_python
from mantra.errors import KinematicsError
from mantra.interfaces.hand import URDFHand

WSG = mantra.registry.get("hand", "wsg50")
BUILTIN_URDF = Path(WSG().urdf_path)


class ClosesHalfway(WSG):
    """A subclass in another module (this test) that only changes grasp_actuation."""

    name = "wsg50_half"
    grasp_actuation = (0.5,)


def test_subclass_elsewhere_keeps_the_parents_urdf():
    h = ClosesHalfway()
    assert Path(h.urdf_path) == BUILTIN_URDF and BUILTIN_URDF.is_file()
    assert h.n_joints == WSG().n_joints  # the model loads


def test_subclass_setting_its_own_relative_path_resolves_against_its_module(tmp_path):
    class Own(WSG):
        """Declares its own relative path: resolved next to this test module."""

        name = "own"
        urdf_file = "no_such_dir/own.urdf"

    assert Path(Own().urdf_path) == Path(__file__).resolve().parent / "no_such_dir" / "own.urdf"


def test_hand_defined_in_python_c():
    code = f"""
import json, mantra
from mantra.interfaces.hand import URDFHand
W = mantra.registry.get("hand", "wsg50")
class Sub(W):
    name = "sub"
    grasp_actuation = (0.7,)
class Rel(URDFHand):
    name = "rel"
    urdf_file = "urdf/x.urdf"
class Abs(URDFHand):
    name = "abs"
    urdf_file = {str(BUILTIN_URDF)!r}
out = {{"sub": Sub().urdf_path, "abs": Abs().urdf_path}}
try:
    Rel().urdf_path
except mantra.MantraError as e:
    out["rel"] = str(e)
print(json.dumps(out))
"""
    r = run_python(code)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert Path(out["sub"]) == BUILTIN_URDF and Path(out["abs"]) == BUILTIN_URDF
    assert "'urdf/x.urdf'" in out["rel"] and "__main__" in out["rel"] and "absolute" in out["rel"]


def test_missing_urdf_file_is_a_clear_error():
    class NoFile(URDFHand):
        """No urdf_file set."""

        name = "nofile"

    with pytest.raises(KinematicsError, match="sets no urdf_file"):
        _ = NoFile().urdf_path
