"""Published hand models used as they are (issue 24): the Allegro hand of the mani-skill
wheel and the Robotiq 2F-85 of pybullet-grasper, set up by declarations on their plugin
classes, never by editing the files; and the checks that tell a user which declaration a
published file needs."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

import mantra
from mantra.kinematics.hand_adapter import inertial_problems
from mantra.testing.hand_checks import (
    check_hand_approach_axis,
    check_hand_inertials,
    check_hand_palm_frame,
)

ALLEGRO = mantra.registry.get("hand", "allegro")
ROBOTIQ = mantra.registry.get("hand", "robotiq_2f85")
PUBLISHED = Path(mantra.plugins.__file__).parent / "hands" / "published"


@pytest.mark.parametrize("folder", ["allegro", "robotiq_2f_85"])
def test_vendored_files_are_the_published_ones(folder):
    """Every vendored file has the sha256 it had in the published wheel (SHA256SUMS,
    written when the files were copied out of the wheel); the licence travels with it."""
    root = PUBLISHED / folder
    sums = (root / "SHA256SUMS").read_text().split("\n")
    listed = {}
    for line in filter(None, sums):
        digest, name = line.split(maxsplit=1)
        listed[name.removeprefix("./")] = digest
    assert len(listed) >= 8
    for name, digest in listed.items():
        assert hashlib.sha256((root / name).read_bytes()).hexdigest() == digest, name
    assert (root / "LICENSE").is_file() and (root / "SOURCE.md").is_file()


@pytest.mark.parametrize("cls", [ALLEGRO, ROBOTIQ], ids=lambda c: c.name)
def test_the_kernel_loads_a_derived_copy_and_leaves_the_file_alone(cls):
    hand = cls()
    src = Path(hand.source_urdf_path)
    before = src.read_bytes()
    assert hand.urdf_path != str(src) and Path(hand.urdf_path).is_file()
    assert hand.adaptation.changes  # says what it changed
    assert src.read_bytes() == before
    assert hand.base_link == (cls.wrist_link or "base_link")
    # every link of the derived file has an inertial an engine can use
    assert inertial_problems(hand.urdf_path) == []


# -- what the checks tell a user who has not declared what the file needs -----------------


def test_a_floating_world_root_names_the_link_to_declare():
    class RobotiqAsPublished(ROBOTIQ):
        """No wrist_link: the file's floating world root is the hand's base."""

        name = "robotiq_undeclared_root"
        wrist_link = ""
        palm_link = "robotiq_arg2f_85_base_link"
        palm_position = None

    with pytest.raises(AssertionError, match="declare wrist_link = 'robotiq_arg2f_85_base_link'"):
        check_hand_palm_frame(RobotiqAsPublished)


def test_missing_and_zero_masses_are_reported_with_the_fix():
    class NoFix(ROBOTIQ):
        """The pads' zero masses as published."""

        name = "robotiq_no_inertial_fix"
        inertial_fix = ""

    with pytest.raises(AssertionError, match="left_inner_finger_pad .zero mass.*inertial_fix"):
        check_hand_inertials(NoFix)
    assert "left_inner_finger_pad" in check_hand_inertials(ROBOTIQ)


def test_fingers_along_the_approach_axis_are_caught():
    class AllegroAsPublished(ALLEGRO):
        """Its own base frame: fingers along +z, palm facing +x."""

        name = "allegro_undeclared_axes"
        approach_axis = None
        finger_axis = None
        palm_position = (0.0117, 0.0, 0.0)

    with pytest.raises(AssertionError, match="declare approach_axis"):
        check_hand_approach_axis(AllegroAsPublished)
    check_hand_approach_axis(ALLEGRO)

    class OpenFlat(AllegroAsPublished):
        """... with every finger straight: nothing is behind the palm, but the palm faces x."""

        name = "allegro_undeclared_axes_flat"
        open_configuration = {"joint_12.0": 0.263}
        palm_position = (0.0117, 0.0, -0.09)

    with pytest.raises(AssertionError, match="broad face along the wrist's x axis.*approach_axis"):
        check_hand_approach_axis(OpenFlat)


def test_bad_declarations_are_named():
    from mantra.errors import KinematicsError

    class Parallel(ALLEGRO):
        """finger_axis along the approach."""

        name = "allegro_parallel_axes"
        finger_axis = (1.0, 0.0, 0.0)

    with pytest.raises(KinematicsError, match="finger_axis .* is parallel to approach_axis"):
        Parallel().model  # noqa: B018

    class Unknown(ROBOTIQ):
        """A wrist link the file has not."""

        name = "robotiq_unknown_wrist"
        wrist_link = "robotiq_base"

    with pytest.raises(KinematicsError, match="wrist_link 'robotiq_base' is not a link"):
        Unknown().model  # noqa: B018

    class Taken(ALLEGRO):
        """palm_position with a palm_link the URDF has."""

        name = "allegro_taken_palm"
        palm_link = "palm"

    with pytest.raises(KinematicsError, match="palm_link 'palm' is already a link"):
        Taken().model  # noqa: B018


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("cls", [ALLEGRO, ROBOTIQ], ids=lambda c: c.name)
def test_published_hand_passes_hand_check_with_the_lift(cls):
    """`mantra hand check NAME`, the lift test included, passes on the published files."""
    from helpers import run_cli

    r = run_cli("hand", "check", cls.name, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "lifts_box (simulation): a grasp of" in r.stdout


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("name", ["dlr_hit2", "softhand", "kg3", "wsg50"])
def test_every_builtin_hand_lifts_in_hand_check(name):
    """The lift of `mantra hand check` failed for the DLR/HIT II, the SoftHand and the KG3
    before issue 24 (the recorder centred the palm, not the grasp, on the box, measured
    depth from the farthest link and checked the lift without the squeeze)."""
    from mantra.testing.hand_checks import check_hand_lifts_box

    assert "lifts it" in check_hand_lifts_box(mantra.registry.get("hand", name))
