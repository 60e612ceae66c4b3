import json

import pytest

import mantra
from helpers import run_cli
from mantra.config import pipeline_schema
from mantra.errors import ConfigError
from mantra.grasp.pipeline import GraspPipeline

GOOD = """
pipeline: grasp
hand: {name: placeholder_hand_replaced_in_test}
density: {name: gmm}
experts:
  - name: axis_alignment
    params: {axis: [0, 0, -1], concentration: 2.0}
"""

THREE_BAD = """
pipeline: grasp
hand: {name: anything}
experts:
  - name: axis_alignmnet
  - name: axis_alignment
    params: {concentraton: 2.0}
  - name: axis_alignment
    params: {concentration: high}
"""




def test_three_problems_in_one_error():
    with pytest.raises(ConfigError) as ei:
        mantra.load_pipeline(THREE_BAD)
    msg = str(ei.value)
    assert "experts.0.name: unknown expert 'axis_alignmnet'" in msg
    assert "'axis_alignment'" in msg  # the allowed names are listed
    assert "experts.1.params.concentraton: unknown parameter" in msg
    assert "experts.2.params.concentration" in msg and "'high'" in msg
    assert len(ei.value.problems) >= 3


def test_shape_errors_collected_with_resolution_errors():
    bad = THREE_BAD + "synthesis: {n_candidates: lots, bogus_key: 1}\n"
    with pytest.raises(ConfigError) as ei:
        mantra.load_pipeline(bad)
    probs = "\n".join(ei.value.problems)
    assert "synthesis.n_candidates" in probs and "synthesis.bogus_key" in probs
    assert "experts.0.name" in probs


def test_unknown_pipeline_and_bad_yaml():
    with pytest.raises(ConfigError, match="unknown pipeline"):
        mantra.load_pipeline({"pipeline": "nope"})
    with pytest.raises(ConfigError, match=r"line \d+, column \d+"):
        mantra.load_pipeline("pipeline: grasp\nhand: [unclosed\n")
    with pytest.raises(ConfigError, match="does not exist"):
        mantra.load_pipeline("no/such/file.yaml")


def test_valid_config_resolves(tmp_path):
    hands = mantra.registry.names("hand")
    densities = mantra.registry.names("density")
    if not hands or not densities:
        # resolution of an expert-only config still exercises phase 2
        doc = {"pipeline": "grasp", "hand": {"name": "h"}, "experts": [{"name": "axis_alignment"}]}
        with pytest.raises(ConfigError) as ei:
            mantra.load_pipeline(doc)
        assert all("experts" not in p for p in ei.value.problems)
        return
    text = GOOD.replace("placeholder_hand_replaced_in_test", hands[0])
    p = tmp_path / "c.yaml"
    p.write_text(text)
    cfg = mantra.load_pipeline(str(p))
    assert isinstance(cfg, GraspPipeline)
    assert cfg.experts[0].params["concentration"] == 2.0


def test_disabled_plugins_setting():
    doc = {"pipeline": "grasp", "hand": {"name": "h"},
           "settings": {"disabled_plugins": ["axis_alignment"]},
           "experts": [{"name": "axis_alignment"}]}
    with pytest.raises(ConfigError) as ei:
        mantra.load_pipeline(doc)
    assert any("experts.0.name: unknown expert 'axis_alignment'" in p for p in ei.value.problems)


def test_schema_is_json_schema():
    s = pipeline_schema()
    assert "GraspPipeline" in json.dumps(s)


def test_cli_reports_each_problem_on_its_own_line_exit_2(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(THREE_BAD)
    r = run_cli("config", "validate", str(p))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert lines[0].startswith("error: invalid configuration")
    assert sum("experts." in ln for ln in lines) >= 3
    # --debug shows the traceback
    r = run_cli("--debug", "config", "validate", str(p))
    assert r.returncode != 0 and "Traceback" in r.stderr


def test_cli_schema():
    r = run_cli("config", "schema")
    assert r.returncode == 0, r.stderr
    assert "pipeline" in json.loads(r.stdout)["discriminator"]["propertyName"]


def test_renamed_synthesis_fields_say_what_replaced_them():
    doc = {"pipeline": "grasp", "hand": {"name": "wsg50"},
           "synthesis": {"query_samples": 1000, "annealing_iterations": 50}}
    with pytest.raises(ConfigError) as ei:
        mantra.load_pipeline(doc)
    msg = str(ei.value)
    assert "'query_samples' is now n_query_samples" in msg
    assert "'annealing_iterations' is now n_iterations" in msg


def test_a_component_may_be_named_alone():
    """``- contact_query`` is ``- {name: contact_query}``: the component with its default
    parameters, checked like any other (a typo in the bare name is still an error)."""
    cfg = mantra.load_pipeline("pipeline: grasp\nhand: wsg50\ndensity: kde\nexperts:\n"
                               "  - contact_query\n  - {name: collision, params: {penalty: 1.0}}\n"
                               "  - contact_presence\n")
    assert (cfg.hand.name, cfg.density.name) == ("wsg50", "kde")
    assert [(e.name, e.params) for e in cfg.experts] == [
        ("contact_query", {}), ("collision", {"penalty": 1.0}), ("contact_presence", {})]
    with pytest.raises(ConfigError, match="experts.1.name: unknown expert 'contact_presenc'"):
        mantra.load_pipeline("pipeline: grasp\nhand: wsg50\nexperts: [contact_query, "
                             "contact_presenc]\n")
