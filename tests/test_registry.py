import json
import textwrap
from typing import ClassVar

import numpy as np
import pytest

import mantra
from helpers import make_fake_distribution, run_python
from mantra import Params, Registry
from mantra.errors import ConfigError, PluginError, UnknownComponentError
from mantra.interfaces.expert import BaseExpert


class _Good(BaseExpert):
    """A test expert."""

    name: ClassVar[str] = "good"

    class Params(Params):
        k: float = 1.0

    def log_value(self, grasps, context):
        return np.zeros(len(grasps))


def test_builtins_are_discovered_through_entry_points():
    assert "axis_alignment" in mantra.registry.names("expert")
    src = mantra.registry.source("expert", "axis_alignment")
    assert src.distribution == "mantra" and src.version == mantra.__version__


def test_add_get_names():
    reg = Registry(autoload=False)
    reg.add("expert", _Good)
    assert reg.get("expert", "good") is _Good
    assert reg.names("expert") == ["good"]
    assert reg.create("expert", "good", {"k": 2.0}).get_params() == {"k": 2.0}


def test_duplicate_is_an_error_unless_override():
    reg = Registry(autoload=False)
    reg.add("expert", _Good)

    class Other(_Good):
        """Another."""

    with pytest.raises(PluginError, match="already registered"):
        reg.add("expert", Other)
    reg.add("expert", Other, override=True)
    assert reg.get("expert", "good") is Other


def test_unknown_name_lists_available():
    reg = Registry(autoload=False)
    reg.add("expert", _Good)
    with pytest.raises(UnknownComponentError) as ei:
        reg.get("expert", "goood")
    assert "'good'" in str(ei.value) and "goood" in str(ei.value)
    with pytest.raises(UnknownComponentError, match="kind"):
        reg.names("not_a_kind")


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda c: setattr(c, "name", "Bad Name"), "not a valid component name"),
        (lambda c: setattr(c, "kind", "hand"), "expected 'expert'"),
    ],
)
def test_registration_is_validated(mutate, match):
    class C(_Good):
        """c"""

    mutate(C)
    with pytest.raises(PluginError, match=match):
        Registry(autoload=False).add("expert", C)


def test_wrong_base_and_params_rejected():
    reg = Registry(autoload=False)
    with pytest.raises(PluginError, match="does not derive"):
        reg.add("density", _Good)
    with pytest.raises(PluginError, match="unknown kind"):
        reg.add("gizmo", _Good)

    from pydantic import BaseModel

    class Loose(_Good):
        """loose"""

        name: ClassVar[str] = "loose"

        class Params(BaseModel):
            k: float = 1.0

    with pytest.raises(PluginError, match="extra='forbid'"):
        reg.add("expert", Loose)


def test_params_validation_message_names_field():
    with pytest.raises(ConfigError) as ei:
        _Good(k="high")
    assert "k" in str(ei.value) and "high" in str(ei.value)
    with pytest.raises(ConfigError, match="unknown parameter"):
        _Good(j=1)


BROKEN = """
import this_package_does_not_exist_xyz
"""
FINE = textwrap.dedent('''
    from typing import ClassVar
    import numpy as np
    from mantra import hookimpl, Params
    from mantra.interfaces.expert import BaseExpert

    class Fine(BaseExpert):
        """fine"""
        name: ClassVar[str] = "fine_expert"
        def log_value(self, grasps, context):
            return np.zeros(len(grasps))

    @hookimpl
    def mantra_register(registry):
        registry.add("expert", Fine)
''')
PROBE = textwrap.dedent("""
    import json, warnings
    warnings.simplefilter("ignore")
    import mantra
    names = mantra.registry.names("expert")
    print(json.dumps({"names": names, "failures": [vars(f) for f in mantra.registry.failures]}))
""")


def test_plugin_failing_at_import_is_reported_and_others_load(tmp_path):
    make_fake_distribution(
        tmp_path, "shaky-plugins", "1.2.3",
        {"broken": "broken_mod", "fine": "fine_mod"},
        {"broken_mod": BROKEN, "fine_mod": FINE},
        requires=['this_package_does_not_exist_xyz; extra == "fancy"'],
    )
    r = run_python(PROBE, [str(tmp_path)])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert "fine_expert" in out["names"] and "axis_alignment" in out["names"]
    (f,) = out["failures"]
    assert f["plugin"] == "broken" and f["distribution"] == "shaky-plugins"
    assert f["version"] == "1.2.3"
    assert f["missing_module"] == "this_package_does_not_exist_xyz"
    assert f["extra"] == "fancy"


def test_autoload_can_be_disabled(tmp_path):
    r = run_python(PROBE, env={"MANTRA_DISABLE_PLUGIN_AUTOLOAD": "1"})
    assert json.loads(r.stdout)["names"] == []
    r = run_python(PROBE, env={"MANTRA_DISABLED_PLUGINS": "axis_alignment"})
    assert "axis_alignment" not in json.loads(r.stdout)["names"]


def test_bad_registration_in_a_plugin_names_the_plugin(tmp_path):
    bad = FINE.replace('registry.add("expert", Fine)', 'registry.add("hand", Fine)')
    make_fake_distribution(tmp_path, "bad-reg", "0.0.1", {"badreg": "badreg_mod"},
                           {"badreg_mod": bad})
    r = run_python(PROBE, [str(tmp_path)])
    (f,) = json.loads(r.stdout)["failures"]
    assert f["plugin"] == "badreg" and "bad-reg" in f["message"] and "hand" in f["message"]
