"""Broken and hostile rotor files: each must fail with one exact, one-line error.

The corpus lives in ``tests/bad_rotor_files/`` (one YAML file per case, its
first line a comment saying what is wrong, except where a comment would
change the case).  :data:`CASES` below states, for every file, the line, the
field path and the exact message of the :class:`RotorFileError` it must give;
a test checks that the table and the directory list the same files, so no
file goes unchecked.  Cases that cannot be a static file (too large, not
readable, not a regular file, missing) are built in ``tmp_path``.
"""

from __future__ import annotations

import os
import stat
import sys
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from asymrotor_cli.errors import RotorFileError
from asymrotor_cli.rotorfile import safe_yaml
from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.rotorfile.safe_yaml import MAX_FILE_BYTES, MAX_NODES

CORPUS = Path(__file__).parent / "bad_rotor_files"

# (file, line or None, field path or None, exact message)
CASES: list[tuple[str, int | None, str | None, str]] = [
    ('a_directory.yaml', None, None,
     'is a directory; expected a rotor file (YAML)'),
    ('absurd_magnitude.yaml', 18, 'sections[2].shape.diameter',
     'expected a length of magnitude 1e-30 to 1e+30 m (or zero), got "1e300"'),
    ('alias_bomb.yaml', 3, 'templates.a5[0][6][8][8][8][7]',
     'the file holds more than 200000 YAML values after expanding aliases (an alias bomb?); a rotor file needs far fewer'),
    ('angle_in_mil.yaml', 17, 'sections[1].angle',
     'expected an angle (e.g. "30 deg" or a number in rad), got "30 mil" (dimension [length]: "mil" is a thousandth of an inch (a length) here; write an angle in mrad or deg)'),
    ('angle_bare_degrees.yaml', 17, 'sections[1].angle',
     'expected an angle (e.g. "30 deg" or a number in rad), got 90: a bare number is read in rad and 90 rad is more than a full turn; write "90 deg" if degrees are meant'),
    ('bad_explicit_tag_value.yaml', 3, 'include_shaft_mass',
     'cannot read "maybe" as true or false'),
    ('bearing_at_no_station.yaml', 22, 'supports[1].station',
     'no station is named "bearing_right"; stations are: left, brg_left, center, brg_right, right'),
    ('binary_tag.yaml', 2, 'name',
     'the YAML tag "!!binary" is not allowed; a rotor file holds plain values only (numbers, text, true/false, lists and mappings)'),
    ('complex_key.yaml', 3, None,
     'a key must be a plain name, not a list or a mapping'),
    ('custom_tag.yaml', 2, 'stations[0].z',
     'the YAML tag "!length" is not allowed; a rotor file holds plain values only (numbers, text, true/false, lists and mappings)'),
    ('damping_hyphen.yaml', 20, 'supports[0].damping',
     'expected a damping coefficient (e.g. "1.63 lbf s/in" or a number in N s/m), got "1.63 lbf-s/in" (a "-" between units is not a product; write "1.63 lbf*s/in")'),
    ('deep_nesting.yaml', None, None,
     'nested too deeply (more than 32 levels of lists and mappings)'),
    ('duplicate_key_block.yaml', 17, 'sections[1].material',
     'duplicate key "material" (first on line 16); YAML would silently keep only the last one: remove one of them'),
    ('duplicate_key_station.yaml', 8, 'stations[2].mass',
     'duplicate key "mass" (first on line 8); YAML would silently keep only the last one: remove one of them'),
    ('duplicate_key_top.yaml', 28, 'probes',
     'duplicate key "probes" (first on line 27); YAML would silently keep only the last one: remove one of them'),
    ('duplicate_station_name.yaml', 9, 'stations[3].name',
     'station name "brg_left" is already used by stations[1]'),
    ('duplicate_support_name.yaml', 21, 'supports[1].name',
     'support name "brg_left" is already used by supports[0]; give each support its own name'),
    ('empty.yaml', None, None,
     "the file is empty; expected a YAML mapping with at least 'stations' (see docs/rotor-file.md)"),
    ('empty_stations.yaml', 5, 'stations',
     'expected at least one station, got an empty list'),
    ('explicit_without_kappa.yaml', 17, 'sections[1].shape.shear_coefficient',
     'an explicit shape needs a shear_coefficient (or shear: false on the section)'),
    ('flats_wider_than_diameter.yaml', 17, 'sections[1].shape.across_flats',
     'expected the distance across the flats to be at most the major diameter (0.0651 m), got 0.066 m'),
    ('hollow_inner_too_big.yaml', 18, 'sections[2].shape.inner_diameter',
     'expected an inner diameter below the outer diameter (0.0651 m), got 0.07 m'),
    ('impossible_inertia.yaml', 8, 'stations[2].polar_inertia',
     'no body has a polar inertia (0.5 kg m^2) above twice its transverse inertia (2 x 0.2 kg m^2): Jp <= Jt1 + Jt2; check that the two are not swapped'),
    ('inf_value.yaml', 20, 'supports[0].stiffness',
     'expected a stiffness (e.g. "9983 lbf/in" or a number in N/m), got .inf (not a finite number)'),
    ('list_where_mapping.yaml', 12, 'sections[0].shape',
     'expected a mapping, got a list'),
    ('mapping_where_list.yaml', 6, 'stations',
     'expected a list, got a mapping'),
    ('missing_density.yaml', 4, 'materials.steel.density',
     'missing required key "density"'),
    ('missing_shape_key.yaml', 17, 'sections[1].shape.across_flats',
     'missing required key "across_flats"'),
    ('missing_shape_type.yaml', 12, 'sections[0].shape.type',
     'missing required key "type" (one of: circle, hollow, flats, keyway, slotted, explicit)'),
    ('missing_stations.yaml', None, 'stations',
     'missing required key "stations"'),
    ('missing_z.yaml', 7, 'stations[1].z',
     'missing required key "z"'),
    ('moderate_nesting.yaml', 2, 'stations[0][0]',
     'nested too deeply (more than 32 levels of lists and mappings)'),
    ('multiple_documents.yaml', 3, None,
     'invalid YAML: expected a single document in the stream, but found another document'),
    ('nan_value.yaml', 4, 'materials.steel.elastic_modulus',
     'expected a modulus (e.g. "200 GPa" or a number in Pa), got .nan (not a finite number)'),
    ('negative_density.yaml', 4, 'materials.steel.density',
     'expected a density > 0, got "-7850 kg/m^3"'),
    ('negative_inertia.yaml', 8, 'stations[2].transverse_inertia',
     'expected a moment of inertia >= 0, got "-0.2 kg m^2"'),
    ('negative_length.yaml', 17, 'sections[1].shape.across_flats',
     'expected a length > 0, got "-4.48 cm"'),
    ('negative_mass.yaml', 6, 'stations[0].mass',
     'expected a mass >= 0, got "-4.94 kg"'),
    ('non_text_key.yaml', 3, None,
     'a key must be text, got 42 (quote it)'),
    ('non_utf8.yaml', 2, None,
     'is not UTF-8 text (byte 0xe9 cannot be decoded)'),
    ('not_a_number.yaml', 10, 'stations[4].mass',
     'expected a mass (e.g. "4.94 kg" or a number in kg), got "heavy" (not a number with a unit)'),
    ('not_yaml_prose.yaml', 1, None,
     'expected a mapping of keys (name, materials, stations, sections, supports, ...) at the top level, got "This is a note about the rotor, not a..."'),
    ('nul_character.yaml', 3, None,
     'invalid YAML: the character #x0000 is not allowed in a YAML file'),
    ('null_value.yaml', 7, 'stations[1].z',
     'expected a length (e.g. "6.51 cm" or a number in m), got null (no value)'),
    ('only_comments.yaml', None, None,
     "the file is empty; expected a YAML mapping with at least 'stations' (see docs/rotor-file.md)"),
    ('overflow_value.yaml', 4, 'materials.steel.density',
     'expected a density (e.g. "7850 kg/m^3" or a number in kg/m^3), got "1e999 kg/m^3" (not a finite number)'),
    ('poisson_and_shear_modulus.yaml', 4, 'materials.steel',
     'give exactly one of poisson_ratio and shear_modulus'),
    ('poisson_out_of_range.yaml', 4, 'materials.steel.poisson_ratio',
     "expected a Poisson's ratio between -1 and 0.5, got 0.6"),
    ('polar_without_transverse.yaml', 10, 'stations[4].polar_inertia',
     'no body has a polar inertia (0.001 kg m^2) above twice its transverse inertia (2 x 0 kg m^2): Jp <= Jt1 + Jt2; check that the two are not swapped'),
    ('probe_at_no_station.yaml', 27, 'probes[1]',
     'no station is named "disk"; stations are: left, brg_left, center, brg_right, right'),
    ('python_name_tag.yaml', 2, 'stations[0].z',
     'the YAML tag "!!python/name:os.system" is not allowed; a rotor file holds plain values only (numbers, text, true/false, lists and mappings)'),
    ('python_object_tag.yaml', 2, 'name',
     'the YAML tag "!!python/object/apply:os.system" is not allowed; a rotor file holds plain values only (numbers, text, true/false, lists and mappings)'),
    ('recursive_alias.yaml', 2, 'stations[1]',
     'a recursive alias (an anchor used inside itself)'),
    ('refinement_too_fine.yaml', 28, 'analysis.max_field_length',
     'splitting the fields to at most 0.0001 m would make 10501 stations; at most 5000 are allowed'),
    ('scalar_where_mapping.yaml', 4, 'materials.steel',
     'expected a mapping, got "structural steel"'),
    ('section_backwards.yaml', 18, 'sections[2].to',
     'expected a station after "right" (z = 1.05 m), got "brg_right" (z = 0.83 m)'),
    ('section_gap.yaml', 12, 'sections',
     'no section covers the gap between stations "brg_right" and "right"; every gap needs exactly one section'),
    ('section_overlap.yaml', 13, 'sections[1]',
     'overlaps section "shaft_left" between stations "brg_left" and "center"'),
    ('section_unknown_material.yaml', 18, 'sections[2].material',
     'no material is named "titanium"; materials are: steel'),
    ('section_unknown_station.yaml', 14, 'sections[1].from',
     'no station is named "bearing_left"; stations are: left, brg_left, center, brg_right, right'),
    ('shear_modulus_too_small.yaml', 4, 'materials.steel.shear_modulus',
     "expected a shear modulus above E/3 = 6.9e+10 Pa (Poisson's ratio below 0.5), got 6e+10 Pa"),
    ('speed_bare_reference.yaml', 29, 'reference.predicted_threshold_speed',
     'expected an angular speed with a unit (e.g. "9200 rpm"), got 9200 (a bare number: a speed must carry its unit, e.g. "9200 rpm" or "9200 rad/s")'),
    ('speed_bare_speed_to.yaml', 28, 'analysis.speed_to',
     'expected an angular speed with a unit (e.g. "9200 rpm"), got 12000 (a bare number: a speed must carry its unit, e.g. "12000 rpm" or "12000 rad/s")'),
    ('speed_bare_string.yaml', 28, 'analysis.speed_to',
     'expected an angular speed with a unit (e.g. "9200 rpm"), got "12000" (a bare number: a speed must carry its unit, e.g. "12000 rpm" or "12000 rad/s")'),
    ('speed_bare_table_row.yaml', 25, 'supports[1].table[1].speed',
     'expected an angular speed with a unit (e.g. "9200 rpm"), got 1256.6 (a bare number: a speed must carry its unit, e.g. "1256.6 rpm" or "1256.6 rad/s")'),
    ('speed_per_second.yaml', 28, 'analysis.speed_to',
     'expected an angular speed with a unit (e.g. "9200 rpm"), got "1200 1/s" (a speed needs an angle per time: write rad/s, rev/s, rpm or Hz)'),
    ('speed_range_reversed.yaml', 28, 'analysis.speed_to',
     'expected a speed above speed_from (12000 rpm), got 6000 rpm'),
    ('stations_coincident.yaml', 9, 'stations[3].z',
     'expected stations in strictly increasing z: z = 0.525 m coincides with the previous station "center" (z = 0.525 m)'),
    ('stations_out_of_order.yaml', 9, 'stations[3].z',
     'expected stations in strictly increasing z: z = 0.5 m lies before the previous station "center" (z = 0.525 m)'),
    ('stiffness_pound_mass.yaml', 20, 'supports[0].stiffness',
     'expected a stiffness (e.g. "9983 lbf/in" or a number in N/m), got "9983 lb/in" (dimension [mass] / [length]: "lb" is a pound of mass; write "9983 lbf/in" (pound-force))'),
    ('syntax_error.yaml', 4, None,
     "invalid YAML: while parsing a flow mapping, did not find expected ',' or '}'"),
    ('tab_indentation.yaml', 3, None,
     'invalid YAML: while scanning for the next token, found character that cannot start any token'),
    ('table_and_constants.yaml', 23, 'supports[1].stiffness',
     "give the coefficients either directly or in 'table', not both"),
    ('table_not_increasing.yaml', 25, 'supports[1].table[1].speed',
     "expected speeds in strictly increasing order: 0 rpm does not exceed the previous row's 0 rpm"),
    ('table_one_row.yaml', 24, 'supports[1].table',
     'expected at least 2 rows, got 1'),
    ('table_too_short_for_range.yaml', 24, 'supports[1].table',
     'the table covers 0 rpm to 12000 rpm, but the analysis speed range is 0 rpm to 15000 rpm; extend the table'),
    ('top_level_list.yaml', 2, None,
     'expected a mapping of keys (name, materials, stations, sections, supports, ...) at the top level, got a list'),
    ('unbalance_at_no_station.yaml', 26, 'unbalances[0].station',
     'no station is named "centre"; stations are: left, brg_left, center, brg_right, right'),
    ('undefined_alias.yaml', 2, None,
     "invalid YAML: found undefined alias 'origin'"),
    ('unknown_key_analysis.yaml', 28, 'analysis.speed_step',
     'unknown key "speed_step" (did you mean "speed_to"?); expected one of: speed_from, speed_to, speed_count, frequency_factor, max_field_length'),
    ('unknown_key_material.yaml', 4, 'materials.steel.poisson',
     'unknown key "poisson" (did you mean "poisson_ratio"?); expected one of: elastic_modulus, poisson_ratio, shear_modulus, density'),
    ('unknown_key_reference.yaml', 29, 'reference.verdict',
     'unknown key "verdict"; expected one of: predicted_threshold_speed, observed_threshold_speed, stable, source'),
    ('unknown_key_section.yaml', 17, 'sections[1].orientation',
     'unknown key "orientation"; expected one of: name, from, to, material, angle, shape, shear'),
    ('unknown_key_shape.yaml', 17, 'sections[1].shape.accross_flats',
     'unknown key "accross_flats" (did you mean "across_flats"?); expected one of: type, major_diameter, across_flats, inner_diameter, shear_coefficient'),
    ('unknown_key_station.yaml', 7, 'stations[1].weight',
     'unknown key "weight"; expected one of: name, z, mass, transverse_inertia, polar_inertia'),
    ('unknown_key_support.yaml', 20, 'supports[0].stifness',
     'unknown key "stifness" (did you mean "stiffness"?); expected one of: name, station, stiffness, cross_stiffness, damping, cross_damping, angular_stiffness, angular_cross_stiffness, angular_damping, angular_cross_damping, stiffness_xx, stiffness_xy, stiffness_yx, stiffness_yy, damping_xx, damping_xy, damping_yx, damping_yy, table, journal_bearing'),
    ('unknown_key_table_row.yaml', 25, 'supports[1].table[1].rpm',
     'unknown key "rpm"; expected one of: speed, stiffness, cross_stiffness, damping, cross_damping, angular_stiffness, angular_cross_stiffness, angular_damping, angular_cross_damping, stiffness_xx, stiffness_xy, stiffness_yx, stiffness_yy, damping_xx, damping_xy, damping_yx, damping_yy'),
    ('unknown_key_top.yaml', 5, 'station',
     'unknown key "station" (did you mean "stations"?); expected one of: name, description, include_shaft_mass, materials, stations, sections, supports, unbalances, probes, analysis, reference, templates'),
    ('unknown_key_unbalance.yaml', 26, 'unbalances[0].phase',
     'unknown key "phase"; expected one of: station, amount, angle'),
    ('unknown_shape_type.yaml', 17, 'sections[1].shape.type',
     'unknown shape type "flat"; expected one of: circle, hollow, flats, keyway, slotted, explicit'),
    ('unknown_unit.yaml', 4, 'materials.steel.density',
     'expected a density (e.g. "7850 kg/m^3" or a number in kg/m^3), got "7850 kgs/m^3" (unknown unit "kgs")'),
    ('wrong_dimension.yaml', 7, 'stations[1].z',
     'expected a length (e.g. "6.51 cm" or a number in m), got "5 s" (dimension [time])'),
    ('wrong_dimension_stiffness.yaml', 20, 'supports[0].stiffness',
     'expected a stiffness (e.g. "9983 lbf/in" or a number in N/m), got "1e7 N s/m" (dimension [mass] / [time])'),
    ('wrong_type_bool_mass.yaml', 10, 'stations[4].mass',
     'expected a mass (e.g. "4.94 kg" or a number in kg), got true'),
    ('wrong_type_bool_name.yaml', 7, 'stations[1].name',
     'expected a name (up to 64 letters, digits, "_" or "-", starting with a letter or "_"), got false (YAML reads yes/no/on/off/true/false as booleans: quote the name)'),
    ('wrong_type_flag.yaml', 29, 'reference.stable',
     'expected true or false, got "unstable"'),
    ('wrong_type_list_value.yaml', 20, 'supports[0].stiffness',
     'expected a stiffness (e.g. "9983 lbf/in" or a number in N/m), got a list'),
    ('wrong_type_number_name.yaml', 7, 'stations[1].name',
     'expected a name (up to 64 letters, digits, "_" or "-", starting with a letter or "_"), got 7 (a name must start with a letter or _)'),
    ('wrong_type_speed_count.yaml', 28, 'analysis.speed_count',
     'expected a whole number from 2 to 20000, got 10.5'),
    ('zero_diameter.yaml', 18, 'sections[2].shape.diameter',
     'expected a length > 0, got 0'),
    ('zero_modulus.yaml', 4, 'materials.steel.elastic_modulus',
     'expected a modulus > 0, got "0 GPa"'),
]


def _load_error(path: Path) -> RotorFileError:
    with pytest.raises(RotorFileError) as caught:
        load_rotor(path)
    return caught.value


def test_corpus_has_at_least_forty_cases_and_every_file_is_checked() -> None:
    on_disk = sorted(p.name for p in CORPUS.iterdir() if p.name.endswith(".yaml"))
    assert len(on_disk) >= 40
    assert on_disk == sorted(case[0] for case in CASES)


@pytest.mark.parametrize(("name", "line", "field_path", "message"), CASES, ids=[c[0] for c in CASES])
def test_bad_file_gives_its_exact_error(
    name: str, line: int | None, field_path: str | None, message: str
) -> None:
    error = _load_error(CORPUS / name)
    assert (error.line, error.field_path, error.message) == (line, field_path, message)
    assert error.file == str(CORPUS / name)


@pytest.mark.parametrize("name", [c[0] for c in CASES])
def test_bad_file_message_is_one_clean_line(name: str) -> None:
    text = str(_load_error(CORPUS / name))
    where = str(CORPUS / name)
    assert text.startswith(where + ":")
    assert "\n" not in text and "\r" not in text
    for boilerplate in ("pydantic", "http", "Traceback", "validation error", "input_value", "For further"):
        assert boilerplate not in text


def test_message_format_names_file_line_and_path() -> None:
    path = CORPUS / "negative_mass.yaml"
    assert str(_load_error(path)) == f'{path}:6: stations[0].mass: expected a mass >= 0, got "-4.94 kg"'


def test_missing_file(tmp_path: Path) -> None:
    error = _load_error(tmp_path / "nowhere.yaml")
    assert (error.line, error.field_path, error.message) == (None, None, "no such file")


def test_path_through_a_file(tmp_path: Path) -> None:
    (tmp_path / "plain").write_text("x")
    error = _load_error(tmp_path / "plain" / "rotor.yaml")
    assert error.message == "no such file (a part of the path is not a directory)"


def test_file_over_the_size_limit_is_refused_unread(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text("# " + "x" * MAX_FILE_BYTES + "\n")

    def no_parsing(*args, **kwargs):  # pragma: no cover - must not be reached
        raise AssertionError("a file over the limit was parsed")

    monkeypatch.setattr(safe_yaml, "parse_yaml", no_parsing)
    error = _load_error(path)
    size = path.stat().st_size
    assert error.message == f"is {size} bytes; rotor files are limited to 1048576 bytes (1 MiB)"


def test_file_at_the_size_limit_is_read(tmp_path: Path) -> None:
    body = "stations: [{name: a, z: 0}]\n"
    path = tmp_path / "padded.yaml"
    path.write_text(body + "#" * (MAX_FILE_BYTES - len(body) - 1) + "\n")
    assert path.stat().st_size == MAX_FILE_BYTES
    assert load_rotor(path).station_count == 1


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_endless_device_is_refused_without_reading() -> None:
    error = _load_error(Path("/dev/zero"))
    assert error.message == "is not a regular file; expected a rotor file (YAML)"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_named_pipe_is_refused_without_blocking(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    error = _load_error(pipe)
    assert error.message == "is not a regular file; expected a rotor file (YAML)"


def test_unreadable_file(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "secret.yaml"
    path.write_text("stations: [{name: a, z: 0}]\n")

    def refuse(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "open", refuse)
    error = _load_error(path)
    assert (error.line, error.message) == (None, "cannot be read (permission denied)")


@pytest.mark.skipif(
    sys.platform == "win32" or os.geteuid() == 0, reason="root reads files whatever their mode"
)
def test_file_without_read_permission(tmp_path: Path) -> None:
    path = tmp_path / "secret.yaml"
    path.write_text("stations: [{name: a, z: 0}]\n")
    path.chmod(0)
    try:
        assert _load_error(path).message == "cannot be read (permission denied)"
    finally:
        path.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_python_tag_is_never_executed(tmp_path: Path) -> None:
    """The payload is live (an unsafe loader runs it), but loading the rotor file does not."""
    def payload(marker: Path) -> str:
        return f'name: !!python/object/apply:os.mkdir ["{marker}"]\nstations: [{{name: a, z: 0}}]\n'

    control = tmp_path / "made-by-unsafe-loader"
    yaml.unsafe_load(payload(control))
    assert control.is_dir(), "the payload should be able to create a directory"

    marker = tmp_path / "made-by-asymrotor"
    path = tmp_path / "hostile.yaml"
    path.write_text(payload(marker))
    error = _load_error(path)
    assert not marker.exists()
    assert (error.line, error.field_path) == (1, "name")
    assert error.message.startswith('the YAML tag "!!python/object/apply:os.mkdir" is not allowed')


def test_alias_bomb_stops_quickly() -> None:
    start = time.perf_counter()
    error = _load_error(CORPUS / "alias_bomb.yaml")
    assert "alias bomb" in error.message
    assert time.perf_counter() - start < 10.0


def _merge_bomb(levels: int, width: int = 10, keys: int = 50) -> str:
    """Mappings each merging the one before ``width`` times: work 10^levels, few keys, a small file."""
    lines = ["a0: &a0 {" + ", ".join(f"k{i}: 1" for i in range(keys)) + "}"]
    for n in range(1, levels):
        lines.append(f"a{n}: &a{n} {{<<: [" + ", ".join([f"*a{n - 1}"] * width) + "]}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("levels", [12, 200])
def test_merge_key_bomb_stops_at_the_node_budget(tmp_path: Path, levels: int) -> None:
    """Issue 19: merge keys got past the alias-bomb guard (a 66 KB file took 136 s to validate)."""
    path = tmp_path / "merge_bomb.yaml"
    path.write_text(_merge_bomb(levels))
    start = time.perf_counter()
    error = _load_error(path)
    assert error.message.startswith(f"the file holds more than {MAX_NODES} YAML values")
    assert time.perf_counter() - start < 5.0


def test_recursive_merge_key_is_one_line_not_a_recursion_error(tmp_path: Path) -> None:
    """Issue 19: a mapping merged into itself gave a RecursionError traceback."""
    path = tmp_path / "recursive_merge.yaml"
    path.write_text("name: x\nstations: &s {a: 1, <<: *s}\n")
    error = _load_error(path)
    assert (error.line, error.field_path) == (2, "stations")
    assert error.message == "a recursive merge key (a mapping merged into itself with <<)"


def test_ordinary_merge_keys_still_work(tmp_path: Path) -> None:
    from asymrotor_cli.rotorfile.safe_yaml import parse_yaml

    data = parse_yaml("base: &b {x: 1, y: 2}\nother: {<<: *b, y: 3}\nboth: {<<: [*b, {z: 4}]}\n", "t.yaml")[0]
    assert data["other"] == {"x": 1, "y": 3} and data["both"] == {"x": 1, "y": 2, "z": 4}


def test_dense_file_near_the_limit_stops_at_the_node_budget(tmp_path: Path) -> None:
    path = tmp_path / "dense.yaml"
    path.write_text("a: [" + "1," * (MAX_FILE_BYTES // 2 - 8) + "1]\n")
    error = _load_error(path)
    assert error.message.startswith(f"the file holds more than {MAX_NODES} YAML values")


def test_in_memory_data_errors_carry_no_line() -> None:
    raw = {"stations": [{"name": "a", "z": 0, "mass": -1}]}
    with pytest.raises(RotorFileError) as caught:
        model_from_data(raw, "scan of rotor.yaml")
    error = caught.value
    assert (error.file, error.line, error.field_path) == ("scan of rotor.yaml", None, "stations[0].mass")
    assert str(error) == "scan of rotor.yaml: stations[0].mass: expected a mass >= 0, got -1"


def test_in_memory_data_that_is_not_a_mapping() -> None:
    with pytest.raises(RotorFileError) as caught:
        model_from_data([1, 2], "data")  # type: ignore[arg-type]
    assert caught.value.message == "expected a mapping of keys at the top level, got a list"


# --------------------------------------------------------------------------
# Random mutations of a valid file: a clean RotorFileError or a model, nothing else
# --------------------------------------------------------------------------

# A valid file: the corpus's own base, with the one broken value of a case put right.
BASE = (CORPUS / "negative_mass.yaml").read_text().replace('"-4.94 kg"', '"4.94 kg"')

NASTY_VALUES = [
    None, True, False, 0, -1, 1e308, -1e-308, float("nan"), float("inf"), "", "5 s", "1e999 m",
    "nan", "-0", "1 Hz", "30 deg", "x" * 120, [], [1, 2], {}, {"type": "circle"}, "brg_left",
    "1 1/s", "2**9999 m", "5 m^99", "1 (m)", "1 m/", "1e-3 in^4", "\u00b5m", "1 \u00b5m",
]


def _outcome(load) -> None:
    """Run a load; it must give a model or a clean one-line RotorFileError."""
    try:
        load()
    except RotorFileError as error:
        text = str(error)
        assert "\n" not in text and "pydantic" not in text and "http" not in text


def _leaf_paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _leaf_paths(value, (*prefix, key))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield from _leaf_paths(value, (*prefix, index))


def test_the_mutation_base_is_valid() -> None:
    assert model_from_data(yaml.safe_load(BASE), "base").station_count == 5


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_data_fails_cleanly(data) -> None:
    raw = yaml.safe_load(BASE)
    paths = [p for p in _leaf_paths(raw) if p]
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        parent = raw
        try:
            for part in path[:-1]:
                parent = parent[part]
            action = data.draw(st.sampled_from(["replace", "delete", "extra", "text"]))
            if action == "replace":
                parent[path[-1]] = data.draw(st.sampled_from(NASTY_VALUES))
            elif action == "text":
                parent[path[-1]] = data.draw(st.text(max_size=12).map(lambda t: "1 " + t))
            elif action == "delete":
                del parent[path[-1]]
            elif isinstance(parent[path[-1]], dict):
                parent[path[-1]]["surprise"] = 1
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or replaced the parent
    _outcome(lambda: model_from_data(raw, "mutated"))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_text_fails_cleanly(tmp_path_factory, data) -> None:
    lines = BASE.splitlines()
    for _ in range(data.draw(st.integers(1, 3))):
        index = data.draw(st.integers(0, len(lines) - 1))
        action = data.draw(st.sampled_from(["delete", "duplicate", "insert", "truncate", "chars"]))
        if action == "delete":
            del lines[index]
        elif action == "duplicate":
            lines.insert(index, lines[index])
        elif action == "insert":
            lines.insert(index, data.draw(st.text(max_size=20)))
        elif action == "truncate":
            lines[index] = lines[index][: data.draw(st.integers(0, len(lines[index])))]
        else:
            position = data.draw(st.integers(0, len(lines[index])))
            extra = data.draw(st.sampled_from(list("{}[]:,&*!|>'\"#-?%@`\t\x00") + ["<<: ", " &a", " *a"]))
            lines[index] = lines[index][:position] + extra + lines[index][position:]
        if not lines:
            lines = [""]
    path = tmp_path_factory.mktemp("mutated") / "rotor.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogatepass")
    _outcome(lambda: load_rotor(path))
