"""requirements.lock pins every install (issue 20): it must agree with pyproject.toml."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _check_lock():
    spec = importlib.util.spec_from_file_location("check_lock", ROOT / "scripts/check_lock.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def texts():
    return (ROOT / "pyproject.toml").read_text(), (ROOT / "requirements.lock").read_text()


def test_lock_agrees_with_pyproject(texts):
    problems = _check_lock().lock_problems(*texts)
    assert problems == [], "\n".join(problems) + "\nrun: bash scripts/lock.sh"


def test_lock_pins_the_cpu_torch_and_the_dev_tools(texts):
    pins, _ = _check_lock().parse_lock(texts[1])
    assert str(pins["torch"]) == "2.13.0+cpu"
    for tool in ("ruff", "mypy", "pytest", "pip", "setuptools", "wheel", "pip-tools",
                 "gpytorch", "linear-operator", "pytorch-mppi"):
        assert tool in pins, tool
    assert not any(n.startswith("nvidia-") for n in pins), "a CUDA torch dependency in the lock"


def test_the_check_catches_each_kind_of_disagreement(texts):
    cl = _check_lock()
    pyproject, lock = texts
    # a new dependency that the lock does not have
    added = pyproject.replace('"rich>=13",', '"rich>=13", "left-pad>=1",')
    assert any("left-pad" in p for p in cl.lock_problems(added, lock))
    # a tightened bound that the pin no longer satisfies
    tightened = pyproject.replace('"numpy>=1.24"', '"numpy>=99"')
    assert any("numpy" in p and "does not satisfy" in p for p in cl.lock_problems(tightened, lock))
    # a dependency removed from pyproject.toml but still a direct one in the lock
    removed = pyproject.replace('"rich>=13",', "")
    assert any("rich" in p and "no longer declares" in p for p in cl.lock_problems(removed, lock))
    # a lock that pins the checkout itself
    assert any("pins mantra itself" in p
               for p in cl.lock_problems(pyproject, lock + "mantra @ file:///x\n"))


def test_every_install_goes_through_the_lock():
    boot = (ROOT / "scripts/bootstrap.sh").read_text()
    assert "-c requirements.lock" in boot and "--no-deps" not in boot
    assert "requirements.lock" in (ROOT / "README.md").read_text()
    assert not (ROOT / "constraints.txt").exists(), "one lock: constraints.txt is gone"


def test_metadata_carried_inside_a_wheel_is_not_an_install_of_its_own(tmp_path):
    """The ROS 2 wheels (ros-rclpy) carry their package's egg-info (rclpy-...egg-info): it
    is a file of the wheel, while an egg-info no wheel lists is an install of its own."""
    import importlib.metadata as md

    di = tmp_path / "ros_foo-1.0.dist-info"
    di.mkdir()
    (di / "METADATA").write_text("Metadata-Version: 2.1\nName: ros-foo\nVersion: 1.0\n")
    (di / "RECORD").write_text("foo-1.0-py3.11.egg-info/PKG-INFO,,\nros_foo-1.0.dist-info/"
                               "RECORD,,\n")
    for egg in ("foo-1.0-py3.11.egg-info", "bar-2.0-py3.11.egg-info"):
        (tmp_path / egg).mkdir()
        name, version = egg.split("-")[:2]
        (tmp_path / egg / "PKG-INFO").write_text(
            f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    dists = list(md.distributions(path=[str(tmp_path)]))
    inside = _check_lock()._metadata_shipped_inside_another(dists)
    assert {md.PathDistribution(Path(p)).metadata["Name"] for p in inside} == {"foo"}
