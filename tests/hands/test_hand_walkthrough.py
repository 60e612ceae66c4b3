"""docs/writing-a-hand.md section 0 walks a user from the Robotiq 2F-85's published URDF
to a lifting grasp (issue 24). This runs its steps as a third-party package installed
outside the tree, with the published files copied in unchanged, and checks that
`mantra hand check` says what the guide quotes."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

import mantra.plugins
from helpers import ROOT, make_fake_distribution, run_cli

DOC = (ROOT / "docs" / "writing-a-hand.md").read_text()
STEPS = dict(re.findall(r"<!-- walkthrough step (\d+) -->\n```python\n(.*?)```", DOC, re.S))
PUBLISHED = Path(mantra.plugins.__file__).parent / "hands" / "published" / "robotiq_2f_85"


def _package(tmp_path: Path, step: str) -> Path:
    root = tmp_path / f"step{step}"
    make_fake_distribution(root, "my-robotiq", "0.1", {"my_robotiq": "my_robotiq"},
                           {"my_robotiq": STEPS[step]})
    shutil.copytree(PUBLISHED, root / "robotiq_2f_85")  # as published, licence included
    return root


def test_the_guide_has_its_steps():
    assert sorted(STEPS) == ["1", "2"]


def test_step_1_names_every_declaration_the_file_needs(tmp_path):
    r = run_cli("hand", "check", "my_robotiq", "--no-sim",
                extra_path=[str(_package(tmp_path, "1"))])
    assert r.returncode == 1, r.stdout + r.stderr
    out = r.stdout
    for quoted in ("declare wrist_link = 'robotiq_arg2f_85_base_link'",
                   "declare palm_position = (x, y, z)",
                   "left_inner_finger_pad (zero mass)",
                   "Declare inertial_fix = 'collision_volume'",
                   "the efforts are placeholders. Declare the hand's fingertip_force"):
        assert quoted in out, (quoted, out)
        assert quoted in DOC


@pytest.mark.sim
@pytest.mark.slow
def test_step_2_passes_hand_check_with_the_lift_and_leaves_the_files_alone(tmp_path):
    root = _package(tmp_path, "2")
    before = {p: p.read_bytes() for p in (root / "robotiq_2f_85").rglob("*") if p.is_file()}
    r = run_cli("hand", "check", "my_robotiq", extra_path=[str(root)], timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "my_robotiq: all checks passed" in r.stdout
    assert "lifts_box (simulation): a grasp of box_050_050_050 (approach=top, depth=0.02)" \
        in r.stdout
    assert "left_inner_finger_pad: 7.38 g from 3.69 cm^3" in r.stdout
    assert all(p.read_bytes() == b for p, b in before.items())
