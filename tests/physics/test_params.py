"""Gear-set files: every invalid input is rejected with a message naming the key."""

from __future__ import annotations

import copy
import math

import pytest

from fmu_gearbox.errors import ParameterError
from fmu_gearbox.physics.params import load_gearset, preset_names

from .gearsets import doc


def _reject(d, *fragments):
    with pytest.raises(ParameterError) as info:
        load_gearset(d)
    msg = str(info.value)
    for f in fragments:
        assert f in msg, f"{f!r} not in {msg!r}"
    return msg


def test_valid_document_loads_with_given_values():
    gs = load_gearset(doc(3))
    assert gs.planets == 3
    assert gs.members["sun"].mass_kg == 0.4
    assert gs.members["sun"].equivalent_mass_kg == pytest.approx(0.39)
    assert gs.mesh_stiffness_N_per_m["sun_planet"] == 5e8


def test_unknown_key_has_did_you_mean():
    d = doc(3)
    d["sun"]["mas_kg"] = 1.0
    _reject(d, "[sun] mas_kg: unknown key", "did you mean 'mass_kg'")


def test_unknown_table_has_did_you_mean():
    d = doc(3)
    d["gearsett"] = {}
    _reject(d, "gearsett", "did you mean 'gearset'")


def test_wrong_type():
    d = doc(3)
    d["gearset"]["module_mm"] = "2"
    _reject(d, "[gearset] module_mm: must be a number, got str")


def test_missing_required_key():
    d = doc(3)
    del d["planet"]["bearing_stiffness_N_per_m"]
    _reject(d, "[planet] bearing_stiffness_N_per_m: required key is missing")


def test_missing_gearset_table():
    d = doc(3)
    del d["gearset"]
    _reject(d, "[gearset] table is missing")


@pytest.mark.parametrize("section,key,value", [
    ("sun", "mass_kg", -1.0), ("sun", "mass_kg", 0.0), ("ring", "bearing_stiffness_N_per_m", 0.0),
    ("gearset", "module_mm", 0.0), ("gearset", "module_mm", -2.0),
])
def test_non_positive_values(section, key, value):
    d = doc(3)
    d[section][key] = value
    _reject(d, f"[{section}] {key}: must be > 0")


def test_non_positive_mesh_stiffness():
    d = doc(3)
    d["mesh"]["sun_planet"]["stiffness_N_per_m"] = -5e8
    _reject(d, "[mesh.sun_planet] stiffness_N_per_m: must be > 0")


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_rejected(value):
    d = doc(3)
    d["carrier"]["mass_kg"] = value
    _reject(d, "[carrier] mass_kg: must be finite")


def test_nan_inside_pair_rejected():
    d = doc(3)
    d["sun"]["bearing_stiffness_N_per_m"] = [1e8, math.nan]
    _reject(d, "[sun] bearing_stiffness_N_per_m[1]: must be finite")


def test_non_integer_teeth():
    d = doc(3)
    d["gearset"]["sun_teeth"] = 30.5
    _reject(d, "[gearset] sun_teeth: must be an integer")


def test_bool_is_not_a_number():
    d = doc(3)
    d["gearset"]["planets"] = True
    _reject(d, "[gearset] planets: must be an integer")


def test_too_few_teeth():
    d = doc(3)
    d["gearset"]["planet_teeth"] = 4
    _reject(d, "[gearset] planet_teeth: must be >= 6")


def test_planets_below_one():
    d = doc(3)
    d["gearset"]["planets"] = 0
    _reject(d, "[gearset] planets: must be >= 1")


def test_planets_that_cannot_be_assembled():
    d = doc(3)
    d["gearset"].update(planets=3, sun_teeth=31, planet_teeth=24, ring_teeth=79)  # 110 / 3 not integer
    _reject(d, "cannot be assembled", "planet 2")


def test_unequal_angles_that_cannot_be_assembled():
    d = doc(3)
    zs, zr = d["gearset"]["sun_teeth"], d["gearset"]["ring_teeth"]
    step = 360.0 / (zs + zr)  # the angular pitch of allowed positions
    d["gearset"]["planet_angles_deg"] = [0.0, 20.5 * step, 45 * step]
    _reject(d, "[gearset] planet_angles_deg: planet 2", "cannot be assembled")


def test_wrong_number_of_angles():
    d = doc(3)
    d["gearset"]["planet_angles_deg"] = [0.0, 120.0]
    _reject(d, "planet_angles_deg: needs one angle per planet (3), got 2")


def test_overlapping_tip_circles():
    d = doc(3)
    # 6 planets of 24 teeth round a 12-tooth sun: (12 + 60) / 6 = 12 assembles, but the planets collide
    d["gearset"].update(planets=6, sun_teeth=12, planet_teeth=24, ring_teeth=60)
    _reject(d, "tip circles overlap")


def test_centre_distances_that_disagree():
    d = doc(3)
    d["gearset"]["profile_shift"] = {"sun": 0.3, "planet": 0.0, "ring": 0.0}
    _reject(d, "[gearset] profile_shift: sun-planet centre distance", "differ by")


def test_profile_shifts_that_close_the_centre_distance_are_accepted():
    d = doc(3)
    # x_sun + x_planet = 0 and x_ring - x_planet = 0: both meshes stay at the standard distance.
    # (The ring shift is positive: a negative one would pull the ring tips inside the circle through
    # the planet's base tangent point of this 21/60 set, an interference the loader refuses.)
    d["gearset"]["profile_shift"] = {"sun": -0.25, "planet": 0.25, "ring": 0.25}
    gs = load_gearset(d)
    g = gs.geometry
    assert abs(g.sun_planet.centre_distance_m - g.ring_planet.centre_distance_m) < 1e-9


def test_unknown_member_in_profile_shift():
    d = doc(3)
    d["gearset"]["profile_shift"] = {"sunn": 0.1}
    _reject(d, "profile_shift: unknown member 'sunn'", "did you mean 'sun'")


def test_bad_choice_has_did_you_mean():
    d = doc(3)
    d["gearset"]["fixed_member"] = "rign"
    _reject(d, "fixed_member: must be one of", "did you mean 'ring'")


def test_two_ways_of_giving_one_value():
    d = doc(3)
    d["sun"]["inertia_kgm2"] = 1e-3
    _reject(d, "[sun] inertia_over_r2_kg, inertia_kgm2: give one of the two")


def test_every_problem_is_reported_at_once():
    d = doc(3)
    d["sun"]["mass_kg"] = -1.0
    d["ring"]["mas_kg"] = 1.0
    msg = _reject(d, "[sun] mass_kg", "[ring] mas_kg")
    assert len(msg.splitlines()) == 2


def test_omitted_masses_and_stiffness_are_derived_and_reported():
    d = doc(3)
    for m in ("sun", "planet", "ring", "carrier"):
        d[m].pop("mass_kg")
        d[m].pop("inertia_over_r2_kg")
    d["mesh"] = {}
    gs = load_gearset(d)
    keys = {x.key for x in gs.derived}
    assert {"sun.mass_kg", "planet.inertia_over_r2_kg", "mesh.sun_planet.stiffness_N_per_m"} <= keys
    # sun: solid steel cylinder of the pitch radius: m = rho pi r^2 b, I = m r^2 / 2
    r = 0.5 * d["gearset"]["sun_teeth"] * 2e-3
    m = 7850 * math.pi * r * r * 0.020
    assert gs.members["sun"].mass_kg == pytest.approx(m, rel=1e-12)
    assert gs.members["sun"].inertia_kgm2 == pytest.approx(0.5 * m * r * r, rel=1e-12)
    # ISO 6336-1: 14 (0.75 eps + 0.25) N/(mm um) x 20 mm
    eps = gs.contact_ratio["sun_planet"]
    assert gs.mesh_stiffness_N_per_m["sun_planet"] == pytest.approx(14 * (0.75 * eps + 0.25) * 20 * 1e6)


def test_torsional_stiffness_in_Nm_per_rad_is_converted():
    d = doc(3)
    d["sun"].pop("torsional_stiffness_N_per_m")
    d["sun"]["torsional_stiffness_Nm_per_rad"] = 1e5
    gs = load_gearset(d)
    assert gs.members["sun"].torsional_stiffness_N_per_m == pytest.approx(1e5 / gs.base_radius("sun") ** 2)


def test_unknown_preset_or_file():
    with pytest.raises(ParameterError, match="no such file, and no preset.*did you mean 'peng2022-loop'"):
        load_gearset("peng2022-lop")


def test_invalid_toml_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("name = \n")
    with pytest.raises(ParameterError, match="bad.toml: not valid TOML"):
        load_gearset(str(f))


def test_file_error_names_the_file(tmp_path):
    f = tmp_path / "set.toml"
    f.write_text('name = "x"\n[gearset]\nplanets = 3\n')
    with pytest.raises(ParameterError) as info:
        load_gearset(str(f))
    assert str(f) in str(info.value)
    assert "sun_teeth: required key is missing" in str(info.value)


def test_a_misspelt_required_key_is_one_problem_not_two(tmp_path):
    f = tmp_path / "set.toml"
    f.write_text('name = "x"\n[gearset]\nplanets = 3\nsun_teeh = 30\n')
    with pytest.raises(ParameterError) as info:
        load_gearset(str(f))
    text = str(info.value)
    assert "sun_teeh: unknown key (did you mean 'sun_teeth'? it is required and missing)" in text
    assert "sun_teeth: required key is missing" not in text
    assert "planet_teeth: required key is missing" in text    # the others still count


def test_all_ten_presets_are_shipped_and_load():
    expected = {"peng2022-loop", "guo2014-pg-a", "guo2014-pg-b", "hdbt450", "eecs-row1", "eecs-row2",
                "romax-f-stage1", "romax-f-stage2", "romax-nf-stage1", "romax-nf-stage2"}
    assert expected <= set(preset_names())
    for name in expected:
        gs = load_gearset(name)
        assert gs.name == name
        assert gs.params.source, f"{name} has no source"


@pytest.mark.parametrize("name,teeth,planets", [
    ("peng2022-loop", (34, 36, 106), 4), ("hdbt450", (35, 36, 109), 4), ("guo2014-pg-a", (21, 39, 99), 3),
    ("guo2014-pg-b", (16, 26, 68), 3), ("eecs-row1", (27, 28, 83), 5), ("eecs-row2", (27, 53, 133), 4),
    ("romax-f-stage1", (56, 20, 96), 4), ("romax-f-stage2", (56, 20, 96), 8),
    ("romax-nf-stage1", (55, 21, 97), 4), ("romax-nf-stage2", (55, 21, 97), 8),
])
def test_presets_carry_the_seed_tooth_numbers(name, teeth, planets):
    gs = load_gearset(name)
    assert (gs.teeth["sun"], gs.teeth["planet"], gs.teeth["ring"]) == teeth
    assert gs.planets == planets


def test_loader_does_not_modify_its_input():
    d = doc(3)
    before = copy.deepcopy(d)
    load_gearset(d)
    assert d == before


# -- the one loader: parse -> override -> check -> build ------------------------------------------

def test_overrides_are_applied_before_the_check_and_named_in_the_origin():
    base = load_gearset("peng2022-loop")
    gs = load_gearset("peng2022-loop", {"mesh.sun_planet.backlash_um": 50.0, "sun.mass_kg": 2.0})
    assert gs.params.meshes["sun_planet"].settings["backlash_um"] == 50.0
    assert gs.params.members["sun"].mass_kg == 2.0
    assert gs.params.origin == "preset:peng2022-loop with overrides"
    assert base.params.meshes["sun_planet"].settings["backlash_um"] != 50.0
    # a bad value is found by the schema check, naming the key
    with pytest.raises(ParameterError, match=r"\[mesh.sun_planet\] backlash_um: must be >= 0"):
        load_gearset("peng2022-loop", {"mesh.sun_planet.backlash_um": -1.0})


def test_overrides_leave_the_callers_mapping_and_gearset_alone():
    d = doc(3)
    before = copy.deepcopy(d)
    gs = load_gearset(d, {"sun.mass_kg": 0.5})
    assert d == before and gs.members["sun"].mass_kg == 0.5
    again = load_gearset(gs, {"sun.mass_kg": 0.6})
    assert again.members["sun"].mass_kg == 0.6 and gs.members["sun"].mass_kg == 0.5
    assert load_gearset(gs) is gs


def test_an_override_of_none_removes_the_key():
    d = doc(3)
    d["sun"]["mass_kg"] = 0.4
    derived = load_gearset(d, {"sun.mass_kg": None})
    assert derived.members["sun"].mass_kg != 0.4          # derived from the geometry again


def test_an_unknown_override_key_has_did_you_mean_on_its_last_part():
    with pytest.raises(ParameterError) as info:
        load_gearset("peng2022-loop", {"gearbox.backlash_um": 50})
    assert str(info.value) == ("overrides['gearbox.backlash_um']: unknown gear-set key (did you mean "
                               "'mesh.ring_planet.backlash_um' or 'mesh.sun_planet.backlash_um'?)")
    with pytest.raises(ParameterError) as info:
        load_gearset("peng2022-loop", {"mesh.sun_plant.backlash_um": 50})
    assert "did you mean 'mesh.sun_planet.backlash_um'?" in str(info.value)
    with pytest.raises(ParameterError) as info:        # every bad key at once
        load_gearset("peng2022-loop", {"name.x": 1, "gearset.profile_shift.sunn": 0.1, "mesh.sun_planet": 3})
    assert info.value.problems == [
        "overrides['name.x']: name is a value, not a table",
        "overrides['gearset.profile_shift.sunn']: gearset.profile_shift has no member 'sunn' (did you mean 'sun'?); "
        "members: sun, planet, ring",
        "overrides['mesh.sun_planet']: mesh.sun_planet is a table; set one of its keys"]


@pytest.mark.parametrize("source,overrides,message", [
    (42, None, "source: must be a preset name, a gear-set file, a mapping or a GearSet, got int 42"),
    ("peng2022-loop", ["sun.mass_kg"], "overrides: must be a mapping of dotted gear-set keys to values, got list"),
    ("peng2022-loop", {3: 1.0}, "overrides[3]: must be a dotted gear-set key such as mesh.sun_planet.backlash_um, "
                                "got int 3"),
])
def test_wrong_types_name_the_argument(source, overrides, message):
    with pytest.raises(ParameterError) as info:
        load_gearset(source, overrides)
    assert str(info.value).startswith(message)


def test_a_caller_names_its_own_argument():
    with pytest.raises(ParameterError, match=r"^gearset: must be a preset name"):
        load_gearset(42, argument="gearset")
