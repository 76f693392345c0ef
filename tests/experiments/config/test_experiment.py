"""Experiment configs: validation errors name the file and the dotted key; overrides; hashing."""

from __future__ import annotations

from pathlib import Path

import pytest

from cosim.errors import UnitError
from experiments.config import load_config, parse_overrides
from experiments.errors import ConfigError

CONFIGS = Path(__file__).parents[3] / "experiments" / "configs"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "cfg.toml"
    path.write_text(text, encoding="utf-8")
    return path


# A config that is refused: (the file below ``name = "x"``, what the error says); each case is
# named for the behaviour it checks.
BAD_CONFIGS = [
    pytest.param("[babbling]\nduraton_s = 3.0\n",
                 r"cfg\.toml: key 'babbling\.duraton_s': unknown key",
                 id="unknown_key_is_named_with_its_dotted_path"),
    pytest.param('control_step_s = "fast"\n', r"key 'control_step_s'.*valid number.*'fast'",
                 id="wrong_type_is_named"),
    pytest.param("[[conditions]]\nid = 2\nhip_height_m = -0.4\n",
                 r"key 'conditions\[id=2\]\.hip_height_m'.*greater than 0",
                 id="out_of_range_value_of_a_condition_is_named_by_the_condition_id"),
    pytest.param('[sweep]\n"babbling.duration_s" = [4.0, -1.0]\n',
                 r"key 'sweep\.babbling\.duration_s'\[1\] = -1\.0",
                 id="bad_sweep_value_names_the_sweep_key_and_index"),
    pytest.param('[plant]\ntendon_stiffness = "stiff"\n', r"key 'plant'.*tendon_stiffness.*number",
                 id="plant_override_must_be_a_number"),
    pytest.param("[plant]\nhip_height = 0.4\n", "hip_height.*set by each condition",
                 id="hip_height_is_reserved_for_the_conditions"),
    # failing trials are the tests' own trial functions, never a key of a study's config
    pytest.param("[faults]\ntrials = []\n", r"key 'faults': unknown key",
                 id="a_faults_table_is_not_part_of_a_config"),
    pytest.param("[trajectory]\nperiod = 1.3\n", r"key 'trajectory\.period': unknown key",
                 id="unknown_trajectory_field_is_named"),
    pytest.param('parameter_file = "nope.toml"\n', r"key 'parameter_file': no such file",
                 id="missing_parameter_file_is_named"),
    pytest.param('[plant]\nbackend = "mujoco"\n', r"key 'plant\.backend'.*'exudyn' or 'compiled'",
                 id="unknown_plant_backend_is_named"),
    pytest.param('[reference]\ntrials = 1\nbackend = "exudyn"\n',
                 r"key 'reference\.backend'.*plant's own backend",
                 id="reference_on_the_plants_own_backend_is_refused_naming_the_key"),
    pytest.param('[plant]\nbackend = "compiled"\n[reference]\nrtol = 0\n', r"key 'reference\.rtol'",
                 id="reference_tolerance_out_of_range_is_named"),
    pytest.param("[plant]\ntendon_stifness = 2000.0\n",
                 r"cfg\.toml: key 'plant\.tendon_stifness': unknown key, did you mean "
                 r"'tendon_stiffness'\? \(known: .*carriage_friction_force",
                 id="misspelled_plant_key_is_named_with_the_closest_plant_parameter"),
    pytest.param("[plant.leaves.carriage]\nviscus_friction = 1.5\n",
                 r"cfg\.toml: key 'plant\.leaves\.carriage\.viscus_friction': not a leaf of the "
                 r"parameter file",
                 id="an_unknown_plant_leaf_is_refused_naming_it"),
    pytest.param('[plant.leaves]\n"tendon.slack" = 0.001\n[plant.leaves.tendon]\nslack = 0.002\n',
                 r"key 'plant\.leaves': 'tendon\.slack' is given twice",
                 id="a_plant_leaf_given_twice_is_refused"),
    pytest.param("[plant.leaves.carriage]\nfriction_velocity = 0.0\n",
                 r"key 'plant\.leaves': the plant refuses the overrides"
                 r".*carriage\.friction_velocity",
                 id="a_plant_leaf_the_plant_refuses_is_named"),
    pytest.param("[plant]\ntendon_stiffness = 9000.0\n[plant.leaves.tendon]\nstiffness = 30000.0\n",
                 r"key 'plant\.leaves\.tendon\.stiffness': the plant parameter override "
                 r"'plant\.tendon_stiffness'",
                 id="a_plant_leaf_beside_an_override_of_the_same_quantity_is_refused"),
    pytest.param('[tracking]\nstart_pose = "crouched"\n', "tracking.start_pose",
                 id="an_unknown_start_pose_is_refused_naming_the_key"),
    pytest.param('[plant.leaves.gantry]\nvertical_support = "hanging"\n',
                 r"key 'plant\.leaves': the plant refuses the overrides.*vertical_support",
                 id="an_unknown_choice_of_a_leaf_is_refused_by_the_plants_check"),
    pytest.param("[coupling]\nrtol = 0.1\n", r"needs \[plant\] mode = \"split\"",
                 id="a_coupling_section_without_split_mode_is_refused"),
    pytest.param('[plant]\nmode = "split"\n[coupling]\nstep_s = 0.003\n',
                 r"control_step_s = 0.005 s must be a whole multiple of coupling.step_s",
                 id="a_macro_step_that_does_not_divide_the_control_step_is_refused"),
    pytest.param('[plant]\nmode = "split"\n[coupling]\nrtol = 0.1\nmax_step_s = 5e-5\n',
                 r"coupling.max_step_s = 5e-05 s is below coupling.min_step_s",
                 id="an_adaptive_maximum_below_the_minimum_is_refused"),
    pytest.param('[plant]\nmode = "split"\n[coupling]\nextrapolation = "cubic"\n',
                 r"coupling.extrapolation",
                 id="an_unknown_coupling_extrapolation_is_refused_naming_the_key"),
    pytest.param('[plant.leaves.tendon]\nslack = "loose"\n',
                 r"key 'plant\.leaves\.tendon\.slack': the leaf is a number .*got 'loose'",
                 id="a_string_for_a_number_leaf_is_refused_naming_the_leaf"),
]


@pytest.mark.parametrize(("table", "message"), BAD_CONFIGS)
def test_a_bad_config_is_refused_with_an_error_naming_file_and_key(tmp_path, table, message):
    with pytest.raises(ConfigError, match=message):
        load_config(write(tmp_path, 'name = "x"\n' + table))


def test_missing_file_and_bad_toml_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match="no such config file"):
        load_config(tmp_path / "absent.toml")
    with pytest.raises(ConfigError, match=r"cfg\.toml: not valid TOML"):
        load_config(write(tmp_path, "name = \n"))


def test_parse_overrides_names_the_option_it_parses():
    with pytest.raises(ConfigError, match=r"--arg 'mode': expected KEY=VALUE"):
        parse_overrides(["mode"], option="--arg")


def test_defaults_are_the_papers_protocol(tmp_path):
    cfg = load_config(write(tmp_path, 'name = "x"\n'))
    assert cfg.babbling.duration_s == 120.0
    assert cfg.control_step_s == 0.005
    assert [(c.id, c.hip_height_m, c.time_limit_s, c.success_distance_m)
            for c in cfg.conditions] == [(1, 0.60, 60.0, 0.40), (2, 0.40, 60.0, 0.40),
                                         (3, 0.39, 60.0, 0.40)]
    assert cfg.parameter_path().name == "paper_biped.toml"


def test_overrides_use_dotted_keys_and_star_for_every_list_element(tmp_path):
    cfg = load_config(write(tmp_path, 'name = "x"\n'), overrides={
        "babbling.duration_s": 4.0, "conditions.*.time_limit_s": 2.0})
    assert cfg.babbling.duration_s == 4.0
    assert {c.time_limit_s for c in cfg.conditions} == {2.0}


def test_override_of_unknown_key_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"key 'babbling\.speed': unknown key"):
        load_config(write(tmp_path, 'name = "x"\n'), overrides={"babbling.speed": 1.0})


def test_batch_hash_ignores_workers_and_output_dir_but_not_content(tmp_path):
    path = write(tmp_path, 'name = "x"\n')
    base = load_config(path).batch_hash()
    assert load_config(path, {"workers": 7, "output_dir": "elsewhere"}).batch_hash() == base
    assert load_config(path, {"babbling.duration_s": 5.0}).batch_hash() != base


@pytest.mark.parametrize(
    "name", ["paper.toml", "paper_n20.toml", "compliance_sweep.toml", "drive_voltage_sweep.toml",
             "vertical_support.toml"])
def test_shipped_configs_are_valid(name):
    cfg = load_config(CONFIGS / name)
    assert cfg.name


def test_paper_config_has_four_seeds_per_babbling_type_and_three_conditions():
    cfg = load_config(CONFIGS / "paper.toml")
    assert len(cfg.seeds) == 4 and set(cfg.babbling.types) == {"naive", "natural"}
    assert [c.id for c in cfg.conditions] == [1, 2, 3]


def test_compliance_sweep_spans_two_decades_of_tendon_stiffness():
    cfg = load_config(CONFIGS / "compliance_sweep.toml")
    values = cfg.sweep["plant.tendon_stiffness"]
    assert max(values) / min(values) >= 100.0


def test_drive_voltage_sweep_includes_the_papers_30_pwm_per_volt_and_the_nominal_24_v():
    cfg = load_config(CONFIGS / "drive_voltage_sweep.toml")
    values = cfg.sweep["plant.pwm_max_voltage"]
    assert 255.0 / 30.0 == pytest.approx(8.5, abs=0.01) and 8.5 in values and 24.0 in values


def test_set_overrides_parse_toml_values_by_dotted_key():
    items = ["babbling.duration_s=4", 'plant.backend="compiled"', "seeds=[1, 2]"]
    assert parse_overrides(items) == {
        "babbling.duration_s": 4, "plant.backend": "compiled", "seeds": [1, 2]}


@pytest.mark.parametrize("item, words", [("duration_s", "expected KEY=VALUE"),
                                         ("=4", "expected KEY=VALUE"),
                                         ("plant.backend=compiled", "not a TOML value")])
def test_set_override_that_does_not_parse_is_named(item, words):
    with pytest.raises(ConfigError, match=words) as caught:
        parse_overrides([item])
    assert repr(item) in str(caught.value)


def test_plant_backend_reaches_the_plant_and_defaults_to_exudyn(tmp_path):
    from cosim.parameters import load_parameters
    from experiments.trial.protocol import make_plant
    from models import PAPER_BIPED

    params = load_parameters(PAPER_BIPED)
    default = load_config(write(tmp_path, 'name = "x"\n'))
    compiled = load_config(write(tmp_path, 'name = "x"\n[plant]\nbackend = "compiled"\n'))
    assert make_plant(default, params).get("backend") == "exudyn"
    assert make_plant(compiled, params).get("backend") == "compiled"


@pytest.mark.parametrize(
    "name", ["paper.toml", "paper_n20.toml", "compliance_sweep.toml", "drive_voltage_sweep.toml",
             "vertical_support.toml"])
def test_shipped_configs_on_the_compiled_twin_repeat_a_trial_of_each_sweep_point_on_exudyn(name):
    from experiments.batch.grid import expand

    cfg = load_config(CONFIGS / name)
    assert cfg.plant.backend == "compiled" and cfg.reference.backend == "exudyn"
    refs = [s for s in expand(cfg) if s.reference_of is not None]
    points = {repr(sorted(s.sweep.items())) for s in expand(cfg)}
    assert {repr(sorted(s.sweep.items())) for s in refs} == points


def test_all_exudyn_paper_batch_is_one_override_pair_away():
    cfg = load_config(CONFIGS / "paper.toml",
                      {"plant.backend": "exudyn", "reference.trials": 0})
    assert cfg.plant.backend == "exudyn" and cfg.reference.trials == 0


def test_misspelled_plant_key_from_set_or_sweep_is_refused_at_load(tmp_path):
    path = write(tmp_path, 'name = "x"\n')
    with pytest.raises(ConfigError, match=r"key 'plant\.backnd': unknown key, did you mean "
                       r"'backend'\?"):
        load_config(path, overrides=parse_overrides(["plant.backnd=1"]))
    with pytest.raises(ConfigError, match=r"key 'sweep\.plant\.contact_stifness'\[0\] = 1000\.0 "
                       r"is invalid: key 'plant\.contact_stifness': unknown key"):
        load_config(path, overrides={"sweep": {"plant.contact_stifness": [1000.0]}})


def test_every_plant_key_the_config_accepts_is_a_parameter_the_plant_takes():
    from experiments.config import plant_parameter_names
    from models.biped import BipedPlant

    names = plant_parameter_names()
    assert "tendon_stiffness" in names and "start_q_knee_r" in names
    assert "hip_height" not in names  # set by each condition
    plant = BipedPlant("plant", **dict.fromkeys(names, 0.01))
    assert all(plant[name] == 0.01 for name in names)
    with pytest.raises(UnitError, match="backnd"):
        BipedPlant("plant", backnd=1.0)


def test_plant_leaves_nested_and_flat_spellings_are_one_override(tmp_path):
    nested = load_config(write(tmp_path, 'name = "x"\n[plant.leaves.carriage]\n'
                                         'viscous_friction = 1.5\n'))
    flat = load_config(write(tmp_path, 'name = "x"\n[plant.leaves]\n'
                                       '"carriage.viscous_friction" = 1.5\n'))
    assert nested.plant.leaf_values() == flat.plant.leaf_values() == {
        "carriage.viscous_friction": 1.5}
    assert nested.batch_hash() == flat.batch_hash()


@pytest.mark.slow
@pytest.mark.parametrize(("table", "field", "value"), [
    ("[plant.leaves.carriage]\nviscous_friction = 2.5\n", "carriage_viscous_friction", 2.5),
    ('[plant.leaves.gantry]\nvertical_support = "fixed"\n', "vertical_support", "fixed"),
])
def test_plant_leaves_reach_the_plant_numbers_and_choices(tmp_path, table, field, value):
    from cosim.parameters import load_parameters
    from experiments.trial.protocol import make_plant

    cfg = load_config(write(tmp_path, 'name = "x"\n[plant]\nbackend = "compiled"\n' + table))
    params = load_parameters(cfg.parameter_path()).with_values(cfg.plant.leaf_values())
    plant = make_plant(cfg, params)
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    try:
        assert getattr(plant.physical_parameters, field) == value
    finally:
        plant.terminate()


def test_a_config_without_leaves_or_sensitivity_hashes_without_them(tmp_path):
    from experiments.config import hashable

    cfg = load_config(write(tmp_path, 'name = "x"\n'))
    content = hashable(cfg.model_dump(mode="json"))
    assert "sensitivity" not in content and "leaves" not in content["plant"]


def test_all_unknown_keys_are_named_on_one_line(tmp_path):
    path = write(tmp_path, 'name = "x"\nseed = [1]\n[babbling]\nduraton_s = 3.0\n')
    with pytest.raises(ConfigError) as caught:
        load_config(path)
    message = str(caught.value)
    assert "\n" not in message
    assert "key 'seed': unknown key, did you mean 'seeds'?" in message
    assert "key 'babbling.duraton_s': unknown key, did you mean 'duration_s'?" in message


def test_a_condition_can_be_overridden_by_its_id():
    cfg = load_config(CONFIGS / "paper.toml",
                      overrides=parse_overrides(["conditions[id=3].time_limit_s=7"]))
    assert [c.time_limit_s for c in cfg.conditions if c.id == 3] == [7.0]
    assert all(c.time_limit_s == 60.0 for c in cfg.conditions if c.id != 3)


def test_an_override_of_a_condition_id_that_does_not_exist_lists_the_ids():
    with pytest.raises(ConfigError, match=r"key 'conditions\[id=5\]\.time_limit_s': no entry "
                       r"with id = 5 in 'conditions' \(ids: 1, 2, 3\)"):
        load_config(CONFIGS / "paper.toml", overrides={"conditions[id=5].time_limit_s": 7})


def test_condition_error_from_an_override_names_the_condition_by_id():
    with pytest.raises(ConfigError, match=r"key 'conditions\[id=2\]\.time_limit_s': Input should "
                       r"be greater than 0"):
        load_config(CONFIGS / "paper.toml", overrides={"conditions.1.time_limit_s": -1})


def test_a_parameter_file_the_plant_cannot_use_is_refused_at_load(tmp_path):
    from models import PAPER_BIPED

    bad = tmp_path / "params.toml"
    bad.write_text(Path(PAPER_BIPED).read_text().replace(
        'thigh_length = { value = 0.20, unit = "m"', 'thigh_length = { value = 0.20, unit = "mm"'))
    path = write(tmp_path, 'name = "x"\nparameter_file = "params.toml"\n')
    with pytest.raises(ConfigError, match=r"cfg\.toml: key 'parameter_file': .*"
                       r"geometry\.thigh_length"):
        load_config(path)


def test_the_straight_start_pose_hashes_as_a_config_without_it(tmp_path):
    plain = load_config(write(tmp_path, 'name = "x"\n'))
    straight = load_config(write(tmp_path, 'name = "x"\n[tracking]\nstart_pose = "straight"\n'))
    flexed = load_config(write(tmp_path, 'name = "x"\n[tracking]\n'
                               'start_pose = "feet_on_ground"\n'))
    assert straight.batch_hash() == plain.batch_hash() != flexed.batch_hash()


def test_a_choice_leaf_is_kept_as_its_string(tmp_path):
    cfg = load_config(write(tmp_path, 'name = "x"\n[plant.leaves.gantry]\n'
                                      'vertical_support = "fixed"\n'))
    assert cfg.plant.leaf_values() == {"gantry.vertical_support": "fixed"}

