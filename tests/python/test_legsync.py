"""The legsync Python module (python/legsync_module.cpp, docs/python.md).

ctest runs this with /usr/bin/python3 -m pytest, PYTHONPATH at the module's build folder,
LEGSYNC_CLI the command line and LEGSYNC_SOURCE_DIR the source tree (tests/CMakeLists.txt).
The truths: the paper's sync times (as tests/sim/paper_test.cpp), the metrics recomputed
here from the returned columns by their definition (MODEL.md, "Synchronization measures"),
the command line's own timeseries.csv and summary.json, and the scenario reader's refusals.
"""

import csv
import json
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import legsync

SOURCE = pathlib.Path(os.environ.get("LEGSYNC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("LEGSYNC_CLI")
COLUMNS = ("t,qd1,qd2,qm1,qm2,dqm1,dqm2,qs1,qs2,dqs1,dqs2,tau_m1,tau_m2,tau_s1,tau_s2,em1,em2,es1,es2,"
           "xd,yd,xm,ym,xs,ys,qrs1,qrs2").split(",")


def paper_with(old, new):
    """The paper scenario's text with `old` replaced by `new` (which must be there)."""
    text = legsync.paper_scenario()
    assert old in text, old
    return text.replace(old, new, 1)


def short_paper(duration="1.0"):
    return paper_with("duration   = 15.0", "duration   = " + duration)


def settling_time(t, error, tolerance):
    """MODEL.md's sync time: the row after the last one with |error| >= tolerance."""
    above = np.nonzero(np.abs(error) >= tolerance)[0]
    if above.size == 0:
        return 0.0
    if above[-1] == t.size - 1:
        return None
    return float(t[above[-1] + 1])


@pytest.fixture(scope="module")
def paper():
    return legsync.run("paper")


def test_version_is_the_librarys():
    assert legsync.__version__ == (SOURCE / "CMakeLists.txt").read_text().split("project(legsync VERSION ")[1].split()[0]


def test_paper_scenario_is_the_shipped_file():
    assert legsync.paper_scenario() == (SOURCE / "scenarios" / "paper.toml").read_text()


def test_paper_sync_times(paper):
    # The paper's section 6: the slave's joint 1 synchronizes in 0.586 s (the paper: 0.596 s),
    # joint 2 from the start.
    sync = paper["summary"]["sync_time"]
    assert sync[0] == pytest.approx(0.586, abs=5e-4)
    assert sync[1] == 0.0
    # The same from the returned columns, by the definition.
    c = paper["columns"]
    for joint in (0, 1):
        reference = c["qrs%d" % (joint + 1)]
        tolerance = 0.01 * 0.5 * (reference.max() - reference.min())
        assert tolerance == pytest.approx(paper["summary"]["sync_tolerance_rad"][joint], rel=1e-15)
        assert settling_time(c["t"], c["es%d" % (joint + 1)], tolerance) == sync[joint]


def test_columns_are_every_timeseries_column_with_one_value_per_millisecond(paper):
    c = paper["columns"]
    assert list(c) == COLUMNS
    assert legsync.columns == COLUMNS
    for name, values in c.items():
        assert isinstance(values, np.ndarray) and values.dtype == np.float64, name
        assert values.shape == (15001,), name
        assert np.all(np.isfinite(values)), name
    assert paper["summary"]["rows"] == 15001
    np.testing.assert_allclose(c["t"], np.arange(15001) * 1e-3, rtol=0, atol=1e-12)
    assert c["t"][-1] == 15.0
    # The columns are consistent with each other: e_s = q_rs - q_s and e_m = q_d - q_m, and
    # with the constant gains |tau| <= k.
    for j in ("1", "2"):
        np.testing.assert_allclose(c["es" + j], c["qrs" + j] - c["qs" + j], rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["em" + j], c["qd" + j] - c["qm" + j], rtol=0, atol=1e-12)
    assert np.max(np.abs(c["tau_s1"])) == pytest.approx(1218.36, rel=1e-12)


def test_summary_has_summary_jsons_keys(paper):
    s = paper["summary"]
    for key in ("name", "sync_time", "tracking_time", "rms_es", "rms_em", "max_abs_tau_m", "max_abs_tau_s",
                "steps", "rhs_evaluations", "wall_time_s", "warnings", "legsync_version"):
        assert key in s, key
    assert s["name"] == "paper-circle"
    assert s["legsync_version"] == legsync.__version__
    # RMS errors from the columns.
    for j in (0, 1):
        es = paper["columns"]["es%d" % (j + 1)]
        assert s["rms_es"][j] == pytest.approx(np.sqrt(np.mean(es**2)), rel=1e-12)
    assert paper["warnings"] == s["warnings"] == []


@pytest.mark.skipif(not CLI, reason="LEGSYNC_CLI is not set")
def test_equals_the_command_lines_results(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(short_paper("0.5"))
    out = tmp_path / "out"
    subprocess.run([CLI, "run", "-q", "--no-figures", str(scenario), "--out", str(out)], check=True)
    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == COLUMNS
    table = np.array(rows[1:], dtype=np.float64)
    result = legsync.run(scenario)  # a pathlib.Path
    assert table.shape == (501, len(COLUMNS))
    for k, name in enumerate(COLUMNS):
        # Shortest round-trip decimals in the file: the same doubles exactly.
        np.testing.assert_array_equal(result["columns"][name], table[:, k], err_msg=name)
    summary = json.loads((out / "summary.json").read_text())
    mine = result["summary"]
    assert set(mine) == set(summary)
    for key in summary:
        if key != "wall_time_s":
            assert mine[key] == summary[key], key


@pytest.mark.skipif(not CLI, reason="LEGSYNC_CLI is not set")
def test_numpy_reads_the_command_lines_npy_as_its_csv(tmp_path):
    # numpy's own reader of its format (numpy.lib.format), against the CSV of the same run.
    scenario = tmp_path / "short.toml"
    scenario.write_text(short_paper("0.5"))
    out = tmp_path / "out"
    subprocess.run([CLI, "run", "-q", "--no-figures", str(scenario), "--out", str(out),
                    "--timeseries", "both"], check=True)
    array = np.load(out / "timeseries.npy", allow_pickle=False)
    assert array.shape == (501,)
    assert list(array.dtype.names) == COLUMNS
    assert all(array.dtype[name] == np.dtype(np.float64) for name in COLUMNS)
    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    table = np.array(rows[1:], dtype=np.float64)
    for k, name in enumerate(COLUMNS):
        np.testing.assert_array_equal(array[name], table[:, k], err_msg=name)
    # And the module's own columns, which are the run's rows.
    result = legsync.run(scenario)
    np.testing.assert_array_equal(result["columns"]["qs1"], array["qs1"])


@pytest.mark.skipif(not CLI, reason="LEGSYNC_CLI is not set")
def test_recorded_walking_has_the_command_lines_gait_columns(tmp_path):
    # scenarios/walking.toml names its recording relative to itself: read from its folder.
    scenario = SOURCE / "scenarios" / "walking.toml"
    result = legsync.run(scenario)
    assert legsync.run("paper")["gait"] == {}
    gait = result["gait"]
    out = tmp_path / "out"
    subprocess.run([CLI, "run", "-q", "--no-figures", str(scenario), "--out", str(out)], check=True)
    with open(out / "gait.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert list(gait) == rows[0] == ["t", "qo1", "qo2", "eo1", "eo2", "period", "cycle_phase",
                                     "period_trusted", "safe_state"]
    table = np.array(rows[1:], dtype=np.float64)
    for k, name in enumerate(rows[0]):
        np.testing.assert_array_equal(gait[name], table[:, k], err_msg=name)
    np.testing.assert_array_equal(gait["t"], result["columns"]["t"])
    # The fixed delay's period, the scenario's 1.224 s, on every row.
    assert np.all(gait["period"] == 1.224)
    # The other leg's measures, as summary.json has them.
    with open(out / "summary.json") as f:
        assert result["summary"]["other_leg"] == json.load(f)["other_leg"]
    assert result["summary"]["other_leg"]["rows"] > 1000
    assert "other_leg" not in legsync.run("paper")["summary"]


def test_scenario_as_text_as_str_path_and_as_pathlib_path_agree(tmp_path):
    text = short_paper("0.2")
    file = tmp_path / "s.toml"
    file.write_text(text)
    runs = [legsync.run(text), legsync.run(str(file)), legsync.run(file)]
    for other in runs[1:]:
        for name in COLUMNS:
            np.testing.assert_array_equal(other["columns"][name], runs[0]["columns"][name])
    assert runs[0]["columns"]["t"][-1] == 0.2


def test_overrides_are_the_command_lines():
    rk4 = legsync.run(short_paper("0.2"), integrator="rk4", step=1e-4)
    assert rk4["summary"]["simulation"]["integrator"] == "rk4"
    assert rk4["summary"]["steps"] == 2000
    # rk4 ignores rtol, atol and max_step: the run says so.
    assert any("ignored" in w for w in rk4["warnings"])
    tight = legsync.run(short_paper("0.2"), rtol=1e-6, atol=1e-9)
    assert tight["summary"]["simulation"]["rtol"] == 1e-6
    assert tight["summary"]["steps"] > legsync.run(short_paper("0.2"))["summary"]["steps"]


def test_bad_scenario_is_a_value_error_naming_the_key():
    with pytest.raises(ValueError, match=r"slave\.controller\.k\[1\]"):
        legsync.run(paper_with("k              = [1218.36, 150.44]", "k              = [1218.36, -1.0]"))
    with pytest.raises(legsync.ScenarioError, match=r"simulation\.dt: unknown key"):
        legsync.run(paper_with("output_dt  = 0.001", "output_dt  = 0.001\ndt = 1"))
    with pytest.raises(ValueError, match="not valid TOML"):
        legsync.run("name = \n[[[\n")
    with pytest.raises(ValueError, match=r"simulation\.integrator"):
        legsync.run("paper", integrator="euler")
    with pytest.raises(ValueError, match=r"simulation\.rtol"):
        legsync.run("paper", rtol=-1.0)
    assert issubclass(legsync.ScenarioError, ValueError)


def test_missing_file_and_wrong_type():
    with pytest.raises(FileNotFoundError, match="no-such.toml"):
        legsync.run("no-such.toml")
    with pytest.raises(FileNotFoundError):
        legsync.run(pathlib.Path("/nonexistent/dir/s.toml"))
    with pytest.raises(TypeError):
        legsync.run(42)


def test_failed_run_is_a_runtime_error_naming_time_and_state():
    # rk4 with a step far beyond its stability limit (as tests/cli/cli_test.cpp): the state
    # overflows.
    text = short_paper("1.0")
    with pytest.raises(RuntimeError, match=r"at t = .* s") as failure:
        legsync.run(text, integrator="rk4", step=0.05)
    assert isinstance(failure.value, legsync.RunError)
    assert "state" in str(failure.value)


def test_the_gil_is_released_during_a_run():
    # Another Python thread counts while a run is in C++. With the GIL released it counts at
    # its full rate through the whole simulation (summary's wall_time_s); with the GIL held
    # it could count only while the run is in Python, before and after the simulation. A
    # long run with few rows makes the simulation nearly all of it: held, the other thread
    # gets a few percent of the simulation's time; released, all of it.
    import time

    text = paper_with("output_dt  = 0.001", "output_dt  = 0.1").replace("duration   = 15.0", "duration   = 60.0")
    legsync.run(text)  # imports and first-call costs out of the way

    def count_for(seconds, counter, stop):
        end = time.perf_counter() + seconds
        while not stop.is_set() and (seconds == 0 or time.perf_counter() < end):
            counter[0] += 1

    alone = [0]
    start = time.perf_counter()
    count_for(0.2, alone, threading.Event())
    rate = alone[0] / (time.perf_counter() - start)  # counts per second with no other thread

    counter, stop = [0], threading.Event()
    counting = threading.Thread(target=count_for, args=(0, counter, stop))
    counting.start()
    try:
        before = counter[0]
        result = legsync.run(text)
        during = counter[0] - before
    finally:
        stop.set()
        counting.join()
    simulated = result["summary"]["wall_time_s"]
    print("counted %.0f%% of the full rate during the simulation" % (100 * during / (rate * simulated)))
    assert during > 0.5 * rate * simulated, (during, rate, simulated)


def test_sweep_matches_plain_runs(tmp_path):
    """legsync.sweep on two boundary layers of a short paper run: each case's sync times are
    those of legsync.run on the same scenario, and the table is the command line's."""
    base = tmp_path / "base.toml"
    base.write_text(short_paper("2.0").replace("output_dt  = 0.001", "output_dt  = 0.01"))
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "py"\nbase = "base.toml"\n[design]\ntype = "grid"\n'
                    '[[parameters]]\nkey = "slave.controller.boundary_layer"\nvalues = [0.05, 0.1]\n')
    result = legsync.sweep(spec, str(tmp_path / "out"), threads=2)
    assert result["cases"] == 2 and result["ok"] == 2 and result["complete"]
    assert list(result["values"]["slave.controller.boundary_layer"]) == [0.05, 0.1]
    for i, layer in enumerate([0.05, 0.1]):
        # The slave's boundary layer: the last one in the file (the master's comes first).
        head, _, tail = base.read_text().rpartition("boundary_layer = 0.05")
        text = head + "boundary_layer = %r" % layer + tail
        times = legsync.run(text)["summary"]["sync_time"]
        for j in range(2):
            expected = times[j]
            got = result["sync_time_%d" % (j + 1)][i]
            assert (np.isnan(got) and expected is None) or got == expected
    assert pathlib.Path(result["table"]).is_file()
    again = legsync.sweep(spec, str(tmp_path / "out"))
    assert again["skipped"] == 2


def test_sweep_keeps_cases_as_npy_that_numpy_reads(tmp_path):
    base = tmp_path / "base.toml"
    base.write_text(short_paper("0.5").replace("output_dt  = 0.001", "output_dt  = 0.01"))
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "py"\nbase = "base.toml"\n[design]\ntype = "grid"\n'
                    '[[parameters]]\nkey = "slave.controller.boundary_layer"\nvalues = [0.05, 0.1]\n')
    out = tmp_path / "out"
    result = legsync.sweep(spec, str(out), threads=1, keep_cases=True, timeseries="npy")
    assert result["ok"] == 2
    case0 = out / "cases" / "0"
    assert not (case0 / "timeseries.csv").exists()
    array = np.load(case0 / "timeseries.npy", allow_pickle=False)
    assert list(array.dtype.names) == COLUMNS and array.shape == (51,)
    # Case 0 is the base scenario itself (boundary layer 0.05): its run's columns.
    run = legsync.run(base)
    for name in COLUMNS:
        np.testing.assert_array_equal(array[name], run["columns"][name], err_msg=name)
    with pytest.raises(ValueError, match="timeseries"):
        legsync.sweep(spec, str(out), keep_cases=True, timeseries="parquet")


def test_sweep_bad_spec_is_a_value_error(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "py"\nbase = "paper"\n[design]\ntype = "grid"\n'
                    '[[parameters]]\nkey = "slave.leg.nothing"\nvalues = [1.0]\n')
    with pytest.raises(ValueError, match="slave.leg.nothing"):
        legsync.sweep(spec, str(tmp_path / "out"))
