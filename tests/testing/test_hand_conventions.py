"""The convention checks of the hand suite catch hands set up wrongly (issue 11 item 5)."""

from pathlib import Path

import pytest

import mantra
from helpers import make_fake_distribution, run_cli
from mantra.testing.hand_checks import (
    check_hand_approach_axis,
    check_hand_closing_direction,
    check_hand_contact_links_reachable,
    check_hand_coupling,
    check_hand_palm_frame,
)

WSG = mantra.registry.get("hand", "wsg50")
CONVENTIONS = (check_hand_palm_frame, check_hand_approach_axis, check_hand_closing_direction,
               check_hand_contact_links_reachable)


def _variant_urdf(tmp_path: Path, old: str, new: str) -> str:
    text = Path(WSG().urdf_path).read_text()
    assert old in text
    p = tmp_path / "variant.urdf"
    p.write_text(text.replace(old, new))
    return str(p)


@pytest.mark.parametrize("check", CONVENTIONS, ids=lambda c: c.__name__)
def test_builtin_wsg50_passes(check):
    check(WSG)


def test_reversed_synergy_is_a_closing_problem():
    class Reversed(WSG):
        """Starts closed and 'closes' open: the synergy sign is flipped."""

        name = "wsg50_reversed"
        open_configuration = {"left_finger_joint": 0.052, "right_finger_joint": 0.052}
        synergies = {"width": {"left_finger_joint": -0.055, "right_finger_joint": -0.055}}

    with pytest.raises(AssertionError, match="closing does not bring the contact links together"):
        check_hand_closing_direction(Reversed)


def test_moving_palm_and_rotated_palm(tmp_path):
    class MovingPalm(WSG):
        """The palm is a fingertip."""

        name = "wsg50_moving_palm"
        palm_link = "left_fingertip"

    with pytest.raises(AssertionError, match="moves with the joints"):
        check_hand_palm_frame(MovingPalm)

    class RotatedPalm(WSG):
        """The palm frame is turned 90 degrees."""

        name = "wsg50_rotated_palm"
        urdf_file = _variant_urdf(tmp_path, '<origin xyz="0 0 0.0725" rpy="0 0 0"/>',
                                  '<origin xyz="0 0 0.0725" rpy="0 1.5708 0"/>')

    with pytest.raises(AssertionError, match="palm frame 'palm' is rotated"):
        check_hand_palm_frame(RotatedPalm)


def test_fingers_behind_the_palm_is_an_approach_problem(tmp_path):
    text = Path(WSG().urdf_path).read_text()
    flipped = (text.replace('<origin xyz="-0.055 0 0.06" rpy="0 0 0"/>',
                            '<origin xyz="-0.055 0 0.0" rpy="3.14159 0 0"/>')
                   .replace('<origin xyz="0.055 0 0.06" rpy="0 0 3.14159"/>',
                            '<origin xyz="0.055 0 0.0" rpy="3.14159 0 3.14159"/>'))
    assert flipped != text
    (tmp_path / "flipped.urdf").write_text(flipped)

    class Flipped(WSG):
        """Fingers pointing along -z of the wrist."""

        name = "wsg50_flipped"
        urdf_file = str(tmp_path / "flipped.urdf")

    with pytest.raises(AssertionError, match="behind the palm"):
        check_hand_approach_axis(Flipped)


def test_doa_that_moves_nothing():
    class Idle(WSG):
        """The synergy names no joint of the fingers."""

        name = "wsg50_idle"
        synergies = {"width": {}}

    with pytest.raises(AssertionError, match="DoA 'width' moves no contact link"):
        check_hand_contact_links_reachable(Idle)


def test_the_mimic_drive_is_declared_and_reported():
    assert check_hand_coupling(WSG) == ("1 mimic joint driven as rigid transmissions (kept on "
                                        "their leaders by the engine)")

    class Servoed(WSG):
        """Each jaw its own servo."""

        name = "wsg50_servoed"
        mimic_drive = "servo"

    assert "own position servos" in check_hand_coupling(Servoed)

    class Belted(WSG):
        """A drive the engines do not know."""

        name = "wsg50_belted"
        mimic_drive = "belt"

    with pytest.raises(AssertionError, match="mimic_drive is 'belt'"):
        check_hand_coupling(Belted)
    # no mimic joints, nothing to say
    assert check_hand_coupling(mantra.registry.get("hand", "allegro")) is None


BROKEN_PLUGIN = '''
from mantra import hookimpl
import mantra

W = mantra.registry.get("hand", "wsg50")


class ReversedHand(W):
    """A WSG 50 whose synergy opens the jaws."""

    name = "reversed_test_hand"
    open_configuration = {"left_finger_joint": 0.052, "right_finger_joint": 0.052}
    synergies = {"width": {"left_finger_joint": -0.055, "right_finger_joint": -0.055}}


@hookimpl
def mantra_register(registry):
    registry.add("hand", ReversedHand)
'''


def test_hand_check_command_says_what_is_wrong(tmp_path):
    make_fake_distribution(tmp_path, "broken-hand", "0.1", {"broken": "broken_hand"},
                           {"broken_hand": BROKEN_PLUGIN})
    r = run_cli("hand", "check", "reversed_test_hand", "--no-sim", extra_path=[str(tmp_path)])
    assert r.returncode == 1, r.stderr
    problems = [ln for ln in r.stdout.splitlines() if ln.startswith("PROBLEM")]
    assert any("closing does not bring the contact links together" in p for p in problems), \
        r.stdout
    assert "ok      hand_fk_matches_pybullet" in r.stdout  # the rest still runs
    r = run_cli("hand", "check", "wsg50", "--no-sim")
    assert r.returncode == 0 and "all checks passed" in r.stdout, r.stdout + r.stderr


NO_DATA_PLUGIN = '''
from mantra import hookimpl
from mantra.interfaces.hand import URDFHand


class NoData(URDFHand):
    """A hand whose package forgot to declare its URDF as package data."""

    name = "nodata_test_hand"
    urdf_file = "urdf/nodata.urdf"
    palm_link = "palm"
    contact_links = ("finger",)
    doa_names = ("grip",)


@hookimpl
def mantra_register(registry):
    registry.add("hand", NoData)
'''


def test_hand_check_says_once_that_the_urdf_is_missing(tmp_path):
    make_fake_distribution(tmp_path, "nodata-hand", "0.1", {"nodata": "nodata_hand"},
                           {"nodata_hand": NO_DATA_PLUGIN})
    r = run_cli("hand", "check", "nodata_test_hand", extra_path=[str(tmp_path)])
    assert r.returncode == 1, r.stderr
    problems = [ln for ln in r.stdout.splitlines() if ln.startswith("PROBLEM")]
    assert len(problems) == 1 and "package data" in problems[0] and "nodata.urdf" in problems[0]
