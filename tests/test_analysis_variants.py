"""Tests for gaitopt.analysis.variants: parameter files with changed values and their URDF."""

import pytest

from gaitopt.analysis.variants import get_value, set_values, variant_biped, with_fixed_total, write_variant
from gaitopt.errors import InputError
from gaitopt.provenance import problems_dir
from gaitopt.robot.model import check_urdf_current, load_biped, urdf_path_for
from gaitopt.robot.params import load_params

BASE = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"


def test_set_values_changes_only_the_named_entries(tmp_path):
    text = BASE.read_text()
    new = set_values(text, {"segments.shank_length": 0.31, "joints.hip_roll.upper": 0.3},
                     source={"joints.hip_roll.upper": 'calibrated: "test"'})
    changed = [(a, b) for a, b in zip(text.split("\n"), new.split("\n")) if a != b]
    assert len(changed) == 2
    path = tmp_path / "v.toml"
    path.write_text(new)
    p = load_params(path)
    assert get_value(p, "segments.shank_length") == 0.31
    assert p.joints["hip_roll"].upper.value == 0.3 and p.joints["hip_roll"].lower.value == -0.5
    assert p.joints["hip_roll"].upper.source == 'calibrated: "test"'


def test_set_values_refuses_unknown_entries():
    with pytest.raises(InputError, match="not found"):
        set_values(BASE.read_text(), {"segments.arm_length": 0.3})
    with pytest.raises(InputError, match="not found"):
        set_values(BASE.read_text(), {"bodies.wing.mass": 1.0})


def test_fixed_total_mass_moves_the_trunk():
    p = load_params(BASE)
    ch = with_fixed_total(p, {"bodies.thigh.mass": 4.5, "bodies.foot.mass": 1.0})
    expected = p.bodies["trunk"].mass.value - 2 * (4.5 - 4.075) - 2 * (1.0 - p.bodies["foot"].mass.value)
    assert ch["bodies.trunk.mass"] == pytest.approx(expected, abs=1e-12)
    with pytest.raises(InputError, match="trunk"):
        with_fixed_total(p, {"bodies.thigh.mass": 20.0})


def test_variant_is_a_current_robot(tmp_path):
    b = variant_biped(BASE, {"bodies.thigh.mass": 4.5, "segments.thigh_length": 0.32}, tmp_path)
    assert b.mass == pytest.approx(40.75, abs=1e-9)
    check_urdf_current(b.params, b.urdf_path)
    assert b.params.segments["thigh_length"].value == 0.32
    assert load_biped(BASE).params.segments["thigh_length"].value == 0.294  # the base file is untouched


def test_invalid_variant_writes_nothing(tmp_path):
    with pytest.raises(InputError, match="must be > 0"):
        write_variant(BASE, {"segments.shank_length": -0.1}, tmp_path / "bad.toml")
    assert list(tmp_path.iterdir()) == []
    assert not urdf_path_for(tmp_path / "bad.toml").exists()


def test_header_and_name_are_replaced(tmp_path):
    out = write_variant(BASE, {"segments.shank_length": 0.31}, tmp_path / "c.toml", name="calibrated",
                        header="# A calibrated robot.\n# Second line.")
    text = out.read_text()
    assert text.startswith("# A calibrated robot.\n# Second line.\n#\n# Every entry is {value, unit, source}.")
    assert "anthropometric reconstruction" not in text.split("[robot]")[0]
    assert load_params(out).name == "calibrated"
    with pytest.raises(InputError, match="comment"):
        write_variant(BASE, {}, tmp_path / "d.toml", header="not a comment")
    assert not (tmp_path / "d.toml").exists()
