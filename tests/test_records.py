"""Tests of rigtools.records (DESIGN section 4); the experiment table is tests/test_experiments.py."""
import pickle

import numpy as np
import pytest

from rigtools.experiments import EXPERIMENTS
from rigtools.records import (
    Record,
    RecordError,
    format_record,
    load_record,
    make_record,
    parse_record,
    save_record,
    validate_file,
)

# A valid servo record: 3 metadata lines, header on line 4, 50 data rows on
# lines 5..54 at 100 Hz.  Data row k (0-based) is on line 5 + k.
N_SERVO = 50
HEADER_LINE = 4


def servo_lines(n=N_SERVO):
    lines = [
        "# experiment: servo",
        "# title: carriage servo, 2 V steps",
        "# sample_rate_hz: 100",
        "time [s],u [V],x [mm]",
    ]
    for k in range(n):
        lines.append(f"{k / 100!r},{2.0 if k % 20 < 10 else 0.0!r},{50.0 + 0.1 * k!r}")
    return lines


def line_of_row(k):
    return HEADER_LINE + 1 + k


def write(tmp_path, lines, name="rec.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def expect_error(path, line, *words):
    """Load `path`, require a RecordError naming the file, `line` and `words`."""
    with pytest.raises(RecordError) as info:
        load_record(path)
    err = info.value
    message = str(err)
    assert "\n" not in message
    assert err.path == str(path)
    assert err.line == line
    if line is None:
        assert message == f"{path}: {err.fault}"
        assert ": line " not in message
    else:
        assert message == f"{path}: line {line}: {err.fault}"
    for word in words:
        assert word in err.fault, (word, message)
    return err


# ---------------------------------------------------------------- valid input


def test_valid_servo_parses(tmp_path):
    rec = load_record(write(tmp_path, servo_lines()))
    assert rec.experiment == "servo"
    assert list(rec.metadata) == ["experiment", "title", "sample_rate_hz"]
    assert rec.metadata["title"] == "carriage servo, 2 V steps"
    assert rec.names == ("time", "u", "x")
    assert rec.units == ("s", "V", "mm")
    assert rec.columns == ["time [s]", "u [V]", "x [mm]"]
    assert len(rec) == 50
    assert rec.data.shape == (50, 3) and rec.data.dtype == np.float64
    assert rec["x"][3] == 50.0 + 0.1 * 3
    assert rec["time"][49] == 0.49
    assert rec.sample_rate_hz == 100.0
    assert rec.path == str(tmp_path / "rec.csv")
    assert rec.spec is EXPERIMENTS["servo"]
    assert rec.unit("u") == "V"


def test_sample_rate_from_time_column_without_metadata(tmp_path):
    lines = servo_lines()
    del lines[2]
    rec = load_record(write(tmp_path, lines))
    assert rec.sample_rate_hz == pytest.approx(100.0, rel=1e-12)
    assert "sample_rate_hz" not in rec.metadata


def test_sample_rate_of_table_kind_raises():
    rec = make_record("axis-friction", {"v [rad/s]": np.linspace(-5, 5, 8),
                                        "T [N m]": np.linspace(-1, 1, 8)})
    with pytest.raises(ValueError, match="not a time series"):
        rec.sample_rate_hz


def test_getitem_unknown_column_lists_names(tmp_path):
    rec = load_record(write(tmp_path, servo_lines()))
    with pytest.raises(KeyError) as info:
        rec["y"]
    assert "'y'" in str(info.value) and "time, u, x" in str(info.value)


def test_data_is_read_only(tmp_path):
    rec = load_record(write(tmp_path, servo_lines()))
    with pytest.raises(ValueError):
        rec.data[0, 0] = 1.0
    with pytest.raises(ValueError):
        rec["x"][0] = 1.0


def test_column_order_of_file_is_kept(tmp_path):
    lines = servo_lines()
    rows = [ln.split(",") for ln in lines[4:]]
    lines = lines[:3] + ["x [mm], time [s] ,u [V]"] + [
        f"{x},{t},{u}" for t, u, x in rows]
    rec = load_record(write(tmp_path, lines))
    assert rec.names == ("x", "time", "u")
    assert rec.columns == ["x [mm]", "time [s]", "u [V]"]
    assert rec["time"][10] == 0.1
    assert rec["x"][0] == 50.0


def test_blank_trailing_lines_and_crlf_allowed(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(("\r\n".join(servo_lines()) + "\r\n\r\n   \n\n").encode())
    rec = load_record(path)
    assert len(rec) == 50
    assert rec["x"][-1] == 50.0 + 0.1 * 49


def test_utf8_bom_accepted(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(("\ufeff" + "\n".join(servo_lines()) + "\n").encode())
    assert load_record(path).experiment == "servo"


def test_validate_file_returns_record(tmp_path):
    path = write(tmp_path, servo_lines())
    assert validate_file(path) == load_record(path)


def _valid_columns(spec, n, rng):
    cols = {}
    for name, unit in spec.columns:
        if name == "time":
            values = np.arange(n) / 1000.0
        else:
            values = rng.normal(size=n)
        cols[f"{name} [{unit}]"] = values
    return cols


@pytest.mark.parametrize("kind", sorted(EXPERIMENTS))
def test_valid_record_of_every_kind_parses(tmp_path, kind):
    spec = EXPERIMENTS[kind]
    rng = np.random.default_rng(3)
    rec = make_record(kind, _valid_columns(spec, spec.min_rows, rng), source="test")
    path = save_record(rec, tmp_path / f"{kind}.csv")
    back = load_record(path)
    assert back == rec
    assert back.experiment == kind
    assert back.names == spec.names
    assert len(back) == spec.min_rows
    text = path.read_text()
    assert text.splitlines()[0] == f"# experiment: {kind}"
    assert text.splitlines()[2] == spec.header


@pytest.mark.parametrize("kind", sorted(EXPERIMENTS))
def test_one_row_short_of_every_kind_is_refused(kind):
    spec = EXPERIMENTS[kind]
    cols = _valid_columns(spec, spec.min_rows - 1, np.random.default_rng(0))
    with pytest.raises(RecordError) as info:
        make_record(kind, cols)
    assert f"{spec.min_rows - 1} data row(s)" in info.value.fault
    assert f"at least {spec.min_rows}" in info.value.fault


# ---------------------------------------------------------------- round trip


def test_round_trip_bit_exact(tmp_path):
    rng = np.random.default_rng(12345)
    n = 300
    special = np.array([1e-300, -0.0, 0.0, 0.1, 123456789.123, 5e-324, -5e-324,
                        1.7976931348623157e308, -1.7976931348623157e308,
                        2.2250738585072014e-308, 1 / 3, -2 / 3, 1e16, 1e22,
                        123456789012345678.0, 0.30000000000000004])
    u = rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, size=n)
    u[: special.size] = special
    x = rng.standard_normal(n)
    x[-special.size:] = special[::-1]
    t = np.arange(n) * 0.001 + 12.5  # uniform, not round numbers
    rec = make_record("servo", {"time [s]": t, "u [V]": u, "x [mm]": x},
                      title="round trip", sample_rate_hz=1000, note="a: b, c")
    text = format_record(rec)
    back = parse_record(text)
    assert back.data.tobytes() == rec.data.tobytes()
    assert np.signbit(back["u"][1]) and back["u"][1] == 0.0   # -0.0 survives
    assert back["u"][0] == 1e-300 and back["u"][5] == 5e-324
    assert list(back.metadata.items()) == [
        ("experiment", "servo"), ("title", "round trip"), ("sample_rate_hz", "1000"),
        ("note", "a: b, c")]
    assert back == rec
    assert format_record(back) == text
    path = save_record(rec, tmp_path / "rt.csv")
    again = load_record(path)
    assert again.data.tobytes() == rec.data.tobytes()
    assert again.metadata == rec.metadata
    assert path.read_text().splitlines()[6].split(",")[1] == "-0.0"
    assert "123456789.123" in path.read_text()


def test_format_record_text_exact():
    rec = make_record("axis-friction",
                      {"v [rad/s]": [0.1 * k for k in range(1, 9)],
                       "T [N m]": [1e-300, -0.0, 0.1, 123456789.123, 1, 2, 3, 4]},
                      title="t")
    assert format_record(rec).splitlines()[:5] == [
        "# experiment: axis-friction", "# title: t", "v [rad/s],T [N m]",
        "0.1,1e-300", "0.2,-0.0"]
    assert format_record(rec).splitlines()[5] == "0.30000000000000004,0.1"


def test_error_is_one_line_and_pickles():
    err = RecordError("data/a.csv", 7, "bad\nthing")
    assert str(err) == "data/a.csv: line 7: bad thing"
    assert str(RecordError("a.csv", None, "empty file")) == "a.csv: empty file"
    again = pickle.loads(pickle.dumps(err))
    assert (again.path, again.line, again.fault) == ("data/a.csv", 7, "bad thing")
    assert isinstance(err, ValueError)


# ---------------------------------------------------------------- bad files


def test_missing_file(tmp_path):
    expect_error(tmp_path / "nope.csv", None, "file not found")


def test_unreadable_directory(tmp_path):
    (tmp_path / "dir.csv").mkdir()
    expect_error(tmp_path / "dir.csv", None, "directory")


def test_not_utf8(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"# experiment: servo\n# title: caf\xe9\n")
    expect_error(path, 2, "not valid UTF-8", "0xe9")


def test_empty_file(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"")
    expect_error(path, None, "empty file")
    path.write_text("\n  \n")
    expect_error(path, None, "empty file")


def test_bad_metadata_line(tmp_path):
    lines = servo_lines()
    lines.insert(1, "# just a note")
    expect_error(write(tmp_path, lines), 2, "not of the form '# key: value'",
                 "'# just a note'")


def test_metadata_with_empty_value(tmp_path):
    lines = servo_lines()
    lines[1] = "# title:"
    expect_error(write(tmp_path, lines), 2, "not of the form '# key: value'")


def test_duplicate_metadata_key(tmp_path):
    lines = servo_lines()
    lines.insert(3, "# title: again")
    expect_error(write(tmp_path, lines), 4, "duplicate metadata key 'title'",
                 "first on line 2")


def test_missing_experiment_key(tmp_path):
    lines = servo_lines()[1:]
    expect_error(write(tmp_path, lines), None, "missing metadata key 'experiment'")


def test_experiment_key_wrong_case(tmp_path):
    lines = servo_lines()
    lines[0] = "# Experiment: servo"
    expect_error(write(tmp_path, lines), None, "missing metadata key 'experiment'",
                 "case-sensitive")


def test_unknown_experiment(tmp_path):
    lines = servo_lines()
    lines[1], lines[0] = lines[0].replace("servo", "srvo"), lines[1]
    err = expect_error(write(tmp_path, lines), 2, "unknown experiment 'srvo'",
                       "did you mean 'servo'", "known kinds:")
    for kind in EXPERIMENTS:
        assert kind in err.fault


def test_no_header_file_ends(tmp_path):
    expect_error(write(tmp_path, servo_lines()[:3]), None, "no header line",
                 "time [s],u [V],x [mm]")


def test_no_header_data_instead(tmp_path):
    lines = servo_lines()
    del lines[3]
    expect_error(write(tmp_path, lines), 4, "no header line", "holds data")


def test_header_column_not_name_unit(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u,x [mm]"
    expect_error(write(tmp_path, lines), 4, "header column 2 'u'",
                 "not of the form 'name [unit]'")


def test_header_column_empty_unit(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u [],x [mm]"
    expect_error(write(tmp_path, lines), 4, "header column 2 'u []'")


def test_duplicate_column(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u [V],u [V]"
    expect_error(write(tmp_path, lines), 4, "duplicate column 'u'")


def test_missing_required_column(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u [V]"
    lines[4:] = [ln.rsplit(",", 1)[0] for ln in lines[4:]]
    err = expect_error(write(tmp_path, lines), 4, "missing required column(s) 'x [mm]'")
    assert "extra" not in err.fault


def test_missing_two_columns(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s]"
    lines[4:] = [ln.split(",")[0] for ln in lines[4:]]
    expect_error(write(tmp_path, lines), 4, "missing required column(s) 'u [V]', 'x [mm]'")


def test_extra_column(tmp_path):
    lines = servo_lines()
    lines[3] += ",y [mm]"
    lines[4:] = [ln + ",1.0" for ln in lines[4:]]
    err = expect_error(write(tmp_path, lines), 4, "extra column(s) 'y [mm]'")
    assert "missing" not in err.fault


def test_renamed_column_is_missing_and_extra(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u [V],pos [mm]"
    expect_error(write(tmp_path, lines), 4, "missing required column(s) 'x [mm]'",
                 "extra column(s) 'pos [mm]'")


def test_wrong_unit(tmp_path):
    lines = servo_lines()
    lines[3] = "time [s],u [V],x [m]"
    expect_error(write(tmp_path, lines), 4, "wrong unit for column 'x'",
                 "expected [mm]", "found [m]")


def test_ragged_row_short(tmp_path):
    lines = servo_lines()
    lines[line_of_row(5) - 1] = "0.05,2.0"
    expect_error(write(tmp_path, lines), 10, "ragged row", "2 field(s), expected 3")


def test_ragged_row_long(tmp_path):
    lines = servo_lines()
    lines[line_of_row(7) - 1] += ",9"
    expect_error(write(tmp_path, lines), 12, "ragged row", "4 field(s), expected 3")


def test_empty_field(tmp_path):
    lines = servo_lines()
    lines[line_of_row(5) - 1] = "0.05, ,50.5"
    expect_error(write(tmp_path, lines), 10, "empty field in column 'u'")


def test_non_numeric_value(tmp_path):
    lines = servo_lines()
    lines[line_of_row(8) - 1] = "0.08,abc,50.8"
    expect_error(write(tmp_path, lines), 13, "non-numeric value 'abc'", "column 'u'")


@pytest.mark.parametrize("text", ["1_0", "0x10", "1,5".replace(",", ";"), "2 V"])
def test_non_numeric_lookalikes(tmp_path, text):
    lines = servo_lines()
    lines[line_of_row(2) - 1] = f"0.02,2.0,{text}"
    expect_error(write(tmp_path, lines), 7, f"non-numeric value {text!r}", "column 'x'")


@pytest.mark.parametrize("text", ["nan", "NaN", "inf", "-inf", "Infinity", "1e400"])
def test_non_finite_value(tmp_path, text):
    lines = servo_lines()
    lines[line_of_row(3) - 1] = f"0.03,2.0,{text}"
    expect_error(write(tmp_path, lines), 8, f"non-finite value {text!r}", "column 'x'")


def test_time_not_strictly_increasing(tmp_path):
    lines = servo_lines()
    lines[line_of_row(20) - 1] = "0.19,0.0,52.0"   # repeats row 19's time
    expect_error(write(tmp_path, lines), 25, "time not strictly increasing",
                 "0.19 s follows 0.19 s at line 24")


def test_time_decreasing(tmp_path):
    lines = servo_lines()
    lines[line_of_row(30) - 1] = "0.1,0.0,53.0"
    expect_error(write(tmp_path, lines), 35, "time not strictly increasing",
                 "0.1 s follows 0.29 s")


def test_time_not_uniformly_sampled(tmp_path):
    lines = servo_lines()
    lines[line_of_row(12) - 1] = "0.1202,2.0,51.2"  # step 0.0102 s: 2 % off
    expect_error(write(tmp_path, lines), 17, "time not uniformly sampled",
                 "median step", "2 %")


def test_time_jitter_below_one_percent_accepted(tmp_path):
    lines = servo_lines()
    lines[line_of_row(12) - 1] = "0.12005,2.0,51.2"  # 0.5 % off
    assert len(load_record(write(tmp_path, lines))) == 50


def test_gap_in_time_refused(tmp_path):
    lines = servo_lines()
    del lines[line_of_row(20) - 1]                  # a dropped sample
    lines.append("0.5,0.0,55.0")
    expect_error(write(tmp_path, lines), 25, "time not uniformly sampled",
                 "step 0.02 s", "median step 0.01 s", "100 %")


@pytest.mark.parametrize("value", ["abc", "-100", "0", "nan", "inf"])
def test_sample_rate_not_positive_number(tmp_path, value):
    lines = servo_lines()
    lines[2] = f"# sample_rate_hz: {value}"
    expect_error(write(tmp_path, lines), 3, f"sample_rate_hz {value!r}",
                 "not a positive number")


def test_sample_rate_disagrees_with_time(tmp_path):
    lines = servo_lines()
    lines[2] = "# sample_rate_hz: 98"
    expect_error(write(tmp_path, lines), 3, "sample_rate_hz 98 disagrees",
                 "100 Hz")


def test_sample_rate_within_one_percent_accepted(tmp_path):
    lines = servo_lines()
    lines[2] = "# sample_rate_hz: 100.5"
    assert load_record(write(tmp_path, lines)).sample_rate_hz == 100.5


def test_too_few_rows(tmp_path):
    expect_error(write(tmp_path, servo_lines(49)), None, "too few rows",
                 "49 data row(s)", "'servo' needs at least 50")


def test_no_rows_at_all(tmp_path):
    expect_error(write(tmp_path, servo_lines(0)), None, "0 data row(s)", "at least 50")


def test_blank_line_inside_data(tmp_path):
    lines = servo_lines()
    lines.insert(line_of_row(10) - 1, "")
    expect_error(write(tmp_path, lines), 15, "blank line inside the data")


def test_metadata_line_after_header(tmp_path):
    lines = servo_lines()
    lines.insert(line_of_row(1) - 1, "# late: key")
    expect_error(write(tmp_path, lines), 6, "metadata line after the header")


def test_blank_line_before_header(tmp_path):
    lines = servo_lines()
    lines.insert(3, "")
    expect_error(write(tmp_path, lines), 4, "no header line", "blank line")


def test_parse_record_uses_source_name():
    with pytest.raises(RecordError) as info:
        parse_record("# experiment: mount\nf [Hz],base [m/s^2],top [m/s^2]\n1,2\n",
                     source="upload.csv")
    assert str(info.value) == (
        "upload.csv: line 3: ragged row: 2 field(s), expected 3 (f, base, top)")


# ---------------------------------------------------------------- make_record


def servo_columns(n=N_SERVO):
    t = np.arange(n) / 100
    return {"time [s]": t, "u [V]": np.ones(n), "x [mm]": 50 + t}


def test_make_record_valid():
    rec = make_record("servo", servo_columns(), title="steps", sample_rate_hz=100)
    assert rec.path is None
    assert list(rec.metadata.items()) == [
        ("experiment", "servo"), ("title", "steps"), ("sample_rate_hz", "100")]
    assert rec.sample_rate_hz == 100.0


def test_make_record_non_finite_names_row():
    cols = servo_columns()
    cols["x [mm]"][17] = np.nan
    with pytest.raises(RecordError) as info:
        make_record("servo", cols)
    assert str(info.value) == (
        "<make_record>: non-finite value nan in column 'x' (row index 17)")


def test_make_record_non_uniform_names_row():
    cols = servo_columns()
    cols["time [s]"][30:] += 0.005
    with pytest.raises(RecordError) as info:
        make_record("servo", cols)
    assert "time not uniformly sampled" in info.value.fault
    assert "row index 30" in info.value.fault


def test_make_record_unknown_kind_missing_and_unit():
    with pytest.raises(RecordError, match="unknown experiment 'servoo'"):
        make_record("servoo", servo_columns())
    cols = servo_columns()
    del cols["u [V]"]
    with pytest.raises(RecordError, match=r"missing required column\(s\) 'u \[V\]'"):
        make_record("servo", cols)
    cols = servo_columns()
    cols["u [mV]"] = cols.pop("u [V]")
    with pytest.raises(RecordError, match=r"expected \[V\], found \[mV\]"):
        make_record("servo", cols)


def test_make_record_ragged_and_bad_key_and_strings():
    cols = servo_columns()
    cols["u [V]"] = cols["u [V]"][:-1]
    with pytest.raises(RecordError, match="ragged columns: lengths time=50, u=49, x=50"):
        make_record("servo", cols)
    cols = servo_columns()
    cols["u"] = cols.pop("u [V]")
    with pytest.raises(RecordError, match="column key 'u' is not of the form"):
        make_record("servo", cols)
    cols = servo_columns()
    cols["u [V]"] = ["1.0"] * 50
    with pytest.raises(RecordError, match="non-numeric values in column 'u'"):
        make_record("servo", cols)


def test_make_record_bad_metadata():
    with pytest.raises(RecordError, match="one line"):
        make_record("servo", servo_columns(), title="two\nlines")
    with pytest.raises(RecordError, match="sample_rate_hz '-1' is not a positive number"):
        make_record("servo", servo_columns(), sample_rate_hz=-1)


def test_save_record_refuses_invalid_record(tmp_path):
    rec = Record("servo", {"experiment": "servo"}, ("time", "u", "x"), ("s", "V", "mm"),
                 np.zeros((50, 3)))
    with pytest.raises(RecordError, match="time not strictly increasing"):
        save_record(rec, tmp_path / "bad.csv")
    assert not (tmp_path / "bad.csv").exists()


def test_record_constructor_checks_structure():
    with pytest.raises(ValueError, match="does not match"):
        Record("servo", {"experiment": "servo"}, ("time", "u"), ("s", "V", "mm"),
               np.zeros((5, 3)))
    with pytest.raises(ValueError, match="metadata\\['experiment'\\]"):
        Record("servo", {"experiment": "mount"}, ("time",), ("s",), np.zeros((5, 1)))
