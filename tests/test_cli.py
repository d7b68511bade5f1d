"""The command line (DESIGN section 6), run as ``python -m rigtools`` in subprocesses.

All the processes of this module are started together once (a module fixture) and
run in parallel; each test then reads the result it needs.
"""
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from rigtools.records import make_record, save_record
from rigtools.virtual_rig.datasets import STROKE_RIG

ROOT = Path(__file__).resolve().parents[1]
STROKE = "data/shaker/stroke.csv"
INLINE = "data/shaker/stroke_inline.csv"

KINDS = ["shaker-stroke", "shaker-frame", "servo", "mount", "axis-friction", "axis-dynamics", "isolation",
         "potentiometer", "inverter"]  # DESIGN section 5, and the two calibration records of Part I


# --- records ----------------------------------------------------------------------------------

def stroke_lines():
    """The shipped stroke record: 4 metadata lines, the header on line 5, data from line 6."""
    lines = (ROOT / STROKE).read_text(encoding="utf-8").splitlines()
    assert lines[4] == "x [mm],omega [rad/s],a [m/s^2]"
    return lines


def servo_lines(n=60):
    """A valid servo record at 100 Hz: 3 metadata lines, the header on line 4, data from line 5."""
    lines = ["# experiment: servo", "# title: carriage servo, 2 V steps", "# sample_rate_hz: 100",
             "time [s],u [V],x [mm]"]
    lines += [f"{k / 100!r},{2.0 if k % 20 < 10 else 0.0!r},{50.0 + 0.1 * k!r}" for k in range(n)]
    return lines


def _set_field(lines, line_no, col, value):
    out = list(lines)
    fields = out[line_no - 1].split(",")
    fields[col] = value
    out[line_no - 1] = ",".join(fields)
    return out


def _malformed():
    """name -> (lines or None for a missing file, the line at fault or None, words of the message)."""
    s = stroke_lines()
    v = servo_lines()
    cases = {}
    cases["unknown-experiment"] = (["# experiment: shaker-strok"] + s[1:], 1, "unknown experiment")
    cases["missing-column"] = (s[:4] + [",".join(line.split(",")[:2]) for line in s[4:]], 5,
                               "missing required column")
    cases["extra-column"] = (s[:4] + [s[4] + ",T [degC]"] + [line + ",21.5" for line in s[5:]], 5,
                             "extra column")
    cases["wrong-unit"] = (s[:4] + ["x [cm],omega [rad/s],a [m/s^2]"] + s[5:], 5, "wrong unit")
    cases["non-numeric"] = (_set_field(s, 12, 1, "fast"), 12, "non-numeric")
    cases["non-finite-nan"] = (_set_field(s, 20, 2, "nan"), 20, "non-finite")
    cases["non-finite-inf"] = (_set_field(s, 21, 0, "inf"), 21, "non-finite")
    ragged = list(s)
    ragged[30 - 1] = ",".join(s[30 - 1].split(",")[:2])
    cases["ragged-row"] = (ragged, 30, "ragged row")
    t_dup = list(v)
    t_dup[5 + 10 - 1] = _set_field(v, 5 + 10, 0, "0.09")[5 + 10 - 1]  # row 10 repeats t = 0.09
    cases["time-not-increasing"] = (t_dup, 15, "not strictly increasing")
    cases["time-not-uniform"] = (_set_field(v, 5 + 10, 0, "0.103"), 15, "not uniformly sampled")
    cases["too-few-rows"] = (s[:5 + 5], None, "too few rows")
    cases["missing-file"] = (None, None, "not found")
    cases["no-experiment-key"] = (s[1:], None, "missing metadata key 'experiment'")
    return cases


MALFORMED = _malformed()


def _write_stroke(path, x, w):
    """A valid stroke record of the approximate model (5.47)."""
    a = 9.0 / 207.0 * x * 1e-3 * w**2
    save_record(make_record("shaker-stroke", {"x [mm]": x, "omega [rad/s]": w, "a [m/s^2]": a}), path)
    return str(path)


# --- running ----------------------------------------------------------------------------------

def run(*args):
    return subprocess.run([sys.executable, "-m", "rigtools", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, env={**os.environ, "PYTHONWARNINGS": "ignore"})


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("records")
    paths = {}
    for name, (lines, _, _) in MALFORMED.items():
        path = folder / f"{name}.csv"
        if lines is not None:
            path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        paths[name] = str(path)
    # a valid record of a kind that has no diagnosis catalogue (a calibration record)
    nocat = folder / "potentiometer.csv"
    nocat.write_text("# experiment: potentiometer\ny_s [V],x_s [mm]\n"
                     + "".join(f"{v:.1f},{12.1 * v + 0.64:.2f}\n" for v in range(9)), encoding="utf-8")
    paths["nocat"] = str(nocat)
    # valid records the stroke models cannot use: one carriage position; positions beyond
    # the linkage's reach (the bar E-D, 175 mm, reaches x_E = 101 mm only from x < 276 mm)
    x, w = np.full(10, 50.0), np.linspace(30.0, 150.0, 10)
    paths["single-x"] = _write_stroke(folder / "single-x.csv", x, w)
    x, w = np.repeat(np.linspace(5.0, 300.0, 10), 3), np.tile([40.0, 80.0, 120.0], 10)
    paths["far-x"] = _write_stroke(folder / "far-x.csv", x, w)

    jobs = {
        "catalogue": ("catalogue",),
        "stroke-json": ("diagnose", STROKE, "--json"),
        "inline-json": ("diagnose", INLINE, "--json"),
        "stroke-report": ("diagnose", STROKE),
        "validate-good": ("validate", STROKE),
        "validate-nocat": ("validate", paths["nocat"]),
        "diagnose-nocat": ("diagnose", paths["nocat"]),
        "bench": ("bench", "--json", "--quick", "--only", "kinematics,diagnose"),
        "validate-single-x": ("validate", paths["single-x"]),
        "diagnose-single-x": ("diagnose", paths["single-x"]),
        "validate-far-x": ("validate", paths["far-x"]),
        "diagnose-far-x": ("diagnose", paths["far-x"], "--json"),
    }
    for name in MALFORMED:
        jobs[("diagnose", name)] = ("diagnose", paths[name])
        jobs[("validate", name)] = ("validate", paths[name])
    with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
        futures = {key: pool.submit(run, *args) for key, args in jobs.items()}
        out = {key: f.result() for key, f in futures.items()}
    out["paths"] = paths
    return out


def assert_one_line_failure(proc, path, words, line=None):
    text = proc.stdout + proc.stderr
    assert "Traceback" not in text, proc.stderr
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stdout == ""
    assert proc.stderr.endswith("\n") and len(proc.stderr.splitlines()) == 1, repr(proc.stderr)
    message = proc.stderr.strip()
    assert path in message
    assert words in message, message
    if line is not None:
        assert f"line {line}:" in message, message


# --- catalogue --------------------------------------------------------------------------------

def test_catalogue_lists_kinds_and_causes(results):
    proc = results["catalogue"]
    assert proc.returncode == 0 and proc.stderr == ""
    listed = [line.split(":")[0] for line in proc.stdout.splitlines() if not line.startswith(" ")]
    assert sorted(listed) == sorted(KINDS)
    assert "mounting-offset (h_mm, b_mm)" in proc.stdout
    assert "accelerometer-lowpass (fc_Hz)" in proc.stdout
    assert "nominal (ax, bx_mm)" in proc.stdout


# --- diagnose ---------------------------------------------------------------------------------

def _json(proc):
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return json.loads(proc.stdout)  # the whole of stdout is one JSON object


def check_contract(out, record):
    assert isinstance(out, dict)
    assert out["record"] == record
    assert out["experiment"] == "shaker-stroke"
    assert set(out["nominal"]) >= {"parameters", "fit_percent"}
    assert set(out["nominal"]["parameters"]) == {"ax", "bx_mm"}
    assert isinstance(out["nominal"]["fit_percent"], float)
    assert isinstance(out["findings"], list)
    for f in out["findings"]:
        assert set(f) >= {"cause", "parameters", "fit_percent", "gain_points", "evidence"}
        assert isinstance(f["evidence"], str) and f["evidence"]
        assert all(isinstance(v, float) for v in f["parameters"].values())
    gains = [f["gain_points"] for f in out["findings"]]
    assert gains == sorted(gains, reverse=True)
    assert set(out["extended"]) >= {"causes", "fit_percent"}
    assert sorted(out["extended"]["causes"]) == sorted(f["cause"] for f in out["findings"])
    assert isinstance(out["unexplained"], bool)


def test_diagnose_json_names_the_mounting_offset(results):
    out = _json(results["stroke-json"])
    check_contract(out, STROKE)
    first = out["findings"][0]
    assert first["cause"] == "mounting-offset"
    assert set(first["parameters"]) == {"h_mm", "b_mm"}
    h_true = STROKE_RIG.geometry.h
    assert h_true == 17.0
    assert first["parameters"]["h_mm"] == pytest.approx(h_true, rel=0.3)
    # the rig reads the carriage 2 mm short: the fitted b absorbs it, 45 + 2 mm
    assert first["parameters"]["b_mm"] == pytest.approx(STROKE_RIG.geometry.b + STROKE_RIG.position_offset_mm,
                                                        abs=1.5)
    assert first["gain_points"] > 0
    assert first["fit_percent"] == pytest.approx(out["nominal"]["fit_percent"] + first["gain_points"], abs=0.02)
    assert out["extended"]["causes"] == ["mounting-offset"]
    assert out["extended"]["fit_percent"] == pytest.approx(first["fit_percent"], abs=0.01)
    assert out["unexplained"] is False


def test_diagnose_json_clean_record(results):
    out = _json(results["inline-json"])
    check_contract(out, INLINE)
    assert out["findings"] == []
    assert out["extended"]["causes"] == []
    assert out["unexplained"] is False
    # exact reading and gain: the calibration (5.49) finds no scale and no bias
    assert abs(out["nominal"]["parameters"]["ax"]) < 0.01
    assert abs(out["nominal"]["parameters"]["bx_mm"]) < 0.5
    assert out["nominal"]["fit_percent"] > 99.0


def test_diagnose_readable_report(results):
    proc = results["stroke-report"]
    assert proc.returncode == 0 and "Traceback" not in proc.stderr
    assert "mounting-offset" in proc.stdout
    assert STROKE in proc.stdout
    with pytest.raises(json.JSONDecodeError):
        json.loads(proc.stdout)


def test_diagnose_kind_without_catalogue(results):
    assert results["validate-nocat"].returncode == 0
    assert_one_line_failure(results["diagnose-nocat"], results["paths"]["nocat"], "potentiometer")


def test_diagnose_unidentifiable_record(results):
    # a valid record that cannot identify the nominal model: exit 2, one line, saying why
    assert results["validate-single-x"].returncode == 0
    assert_one_line_failure(results["diagnose-single-x"], results["paths"]["single-x"],
                            "single carriage position")


def test_diagnose_record_beyond_the_linkage(results):
    # a valid record with carriage positions the linkage cannot reach: the diagnosis may
    # refuse it (exit 2, one line) or report without the linkage cause (exit 0), never crash
    assert results["validate-far-x"].returncode == 0
    proc = results["diagnose-far-x"]
    assert "Traceback" not in proc.stdout + proc.stderr, proc.stderr[-600:]
    assert proc.returncode in (0, 2), proc.returncode
    if proc.returncode == 2:
        assert_one_line_failure(proc, results["paths"]["far-x"], "")
    else:
        assert json.loads(proc.stdout)["experiment"] == "shaker-stroke"


# --- bad records ------------------------------------------------------------------------------

@pytest.mark.parametrize("command", ["diagnose", "validate"])
@pytest.mark.parametrize("case", list(MALFORMED))
def test_bad_record_exits_2_with_one_line(results, command, case):
    _, line, words = MALFORMED[case]
    assert_one_line_failure(results[(command, case)], results["paths"][case], words, line)


def test_validate_good_record(results):
    proc = results["validate-good"]
    assert proc.returncode == 0 and proc.stderr == ""
    assert STROKE in proc.stdout and "shaker-stroke" in proc.stdout and "139 rows" in proc.stdout


# --- bench ------------------------------------------------------------------------------------

def test_bench_quick_json(results):
    proc = results["bench"]
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["kinematics_speedup"] > 1
    assert isinstance(out["diagnose_seconds_median"], float) and out["diagnose_seconds_median"] > 0
