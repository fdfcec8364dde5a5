"""Metric lookup by dotted path and the results table (CSV and Parquet), without FMUs."""

from __future__ import annotations

import math

import pytest

from fmu_gearbox.sweep.metrics import MetricError, extract, lookup, statistic
from fmu_gearbox.sweep.table import ResultTable

SUMMARY = {"lsc": {"overall": 1.02, "sun_planet": [1.01, 1.02, 0.99]},
           "mesh_force_N": {"sun_planet": {"max": [10.0, 11.0]}}, "run": {"wall_time_s": 1.5}}


def test_lookup_paths_and_one_based_indices():
    assert lookup(SUMMARY, "lsc.overall") == 1.02
    assert lookup(SUMMARY, "lsc.sun_planet[1]") == 1.01
    assert lookup(SUMMARY, "lsc.sun_planet[3]") == 0.99
    assert lookup(SUMMARY, "mesh_force_N.sun_planet.max[2]") == 11.0
    assert extract(SUMMARY, ["lsc.sun_planet", "run.wall_time_s"]) == {
        "lsc.sun_planet[1]": 1.01, "lsc.sun_planet[2]": 1.02, "lsc.sun_planet[3]": 0.99, "run.wall_time_s": 1.5}


def test_missing_metric_names_it_and_lists_the_available_ones():
    with pytest.raises(MetricError) as info:
        lookup(SUMMARY, "lsc.ovrall")
    msg = str(info.value)
    assert msg.startswith("metric 'lsc.ovrall': the run's summary has no 'ovrall' there; available: ")
    assert "lsc.overall" in msg and "lsc.sun_planet[1..3]" in msg and "run.wall_time_s" in msg
    with pytest.raises(MetricError, match=r"index \[4\] out of range \(1..3; indices start at 1\)"):
        lookup(SUMMARY, "lsc.sun_planet[4]")
    with pytest.raises(MetricError, match=r"metric 'mesh_force_N.sun_planet' is a table; name one of its keys: "
                                          r"mesh_force_N.sun_planet.max"):
        extract(SUMMARY, ["mesh_force_N.sun_planet"])


def test_statistics():
    xs = [1.0, -3.0, 2.0]
    assert statistic(xs, "mean") == 0.0
    assert statistic(xs, "max") == 2.0 and statistic(xs, "min") == -3.0 and statistic(xs, "absmax") == 3.0
    assert statistic(xs, "ptp") == 5.0 and statistic(xs, "last") == 2.0
    assert math.isclose(statistic(xs, "rms"), math.sqrt(14 / 3))
    assert math.isnan(statistic([], "mean"))


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_table_appends_widens_and_reads_back_exactly(tmp_path, fmt):
    t = ResultTable(tmp_path, fmt)
    assert not t.exists()
    t.append({"run_id": "000000000001", "index": 0, "a.x": 0.1, "status": "error", "error": "boom, \"quoted\"\nline 2"})
    t.append({"run_id": "0000000000a2", "index": 1, "a.x": 0.2, "status": "ok", "error": None, "m": 1 / 3})
    assert t.exists()
    rows = t.rows()
    assert [r["run_id"] for r in rows] == ["000000000001", "0000000000a2"]      # ids stay strings
    assert rows[0]["error"] == "boom, \"quoted\"\nline 2" and rows[0].get("m") is None
    assert rows[1]["m"] == 1 / 3 and rows[1]["a.x"] == 0.2                       # bit-exact floats
    t.close()
    # a new table object (a resumed sweep) sees the rows; a later row of a run wins
    t2 = ResultTable(tmp_path, fmt)
    t2.append({"run_id": "000000000001", "index": 0, "a.x": 0.1, "status": "ok", "error": None, "m": 2.0})
    assert t2.finished_ids() == {"000000000001", "0000000000a2"}
    assert t2.latest()["000000000001"]["m"] == 2.0
    assert len(t2.rows()) == 3
    t2.close()
    if fmt == "parquet":
        assert t2.path.is_file() and not t2.parts.exists()
    t2.clear()
    assert not t2.exists() and t2.rows() == []


def test_parquet_parts_are_read_before_close(tmp_path):
    t = ResultTable(tmp_path, "parquet")
    for i in range(3):
        t.append({"run_id": f"id{i}", "index": i, "status": "ok", "m": float(i)})
    # an interrupted sweep never closed the table: the parts are the results
    assert len(list(t.parts.glob("part-*.parquet"))) == 3
    assert ResultTable(tmp_path, "parquet").finished_ids() == {"id0", "id1", "id2"}
