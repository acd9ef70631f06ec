"""roughscan.Scenario and roughscan.run against the CLI's loader and `roughscan run`."""
import json
import os
import sys

import pytest

import roughscan
from conftest import ROOT, SMALL, cli

sys.path.insert(0, str(ROOT / "scripts"))
import compare_reports  # noqa: E402

QUICKSTART = ROOT / "scenarios" / "quickstart.yaml"


def test_load_applies_overrides_in_order():
    s = roughscan.Scenario.load(QUICKSTART, {"frames": 7, "processing.extraction": "max",
                                             "terrain.size_m": [0.8, 0.5]})
    d = s.to_dict()
    assert s.name == "quickstart" and s.frames == 7 and s.backend == "sim"
    assert d["frames"] == 7
    assert d["processing"]["extraction"] == "max"
    assert d["terrain"]["size_m"] == [0.8, 0.5]
    # Without overrides the file's own values.
    assert roughscan.Scenario.load(QUICKSTART).to_dict()["frames"] == 100


def test_validation_errors_are_the_clis(exe, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(QUICKSTART.read_text().replace("focal_px: 450", "focal_px: -450"))
    rc, _, err = cli(exe, "run", bad, "--out", tmp_path / "o", "--quiet")
    assert rc == 2
    with pytest.raises(ValueError) as e:
        roughscan.Scenario.load(bad)
    assert err.strip() == "roughscan: error: " + str(e.value)
    assert "key 'sensor.camera.focal_px' must be > 0 and <= 100000, got -450" in str(e.value)


def test_override_errors_name_the_override():
    with pytest.raises(ValueError, match=r"^overrides frames=abc: key 'frames' must be an integer, got 'abc'$"):
        roughscan.Scenario.load(QUICKSTART, {"frames": "abc"})
    with pytest.raises(ValueError, match=r"unknown key 'sensor.camera.focal'.*did you mean 'focal_px'\?"):
        roughscan.Scenario.load(QUICKSTART, {"sensor.camera.focal": 400})


def test_missing_files_raise_file_not_found(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(FileNotFoundError, match=r"nope.yaml: cannot open the scenario file$"):
        roughscan.Scenario.load(missing)
    with pytest.raises(FileNotFoundError):
        roughscan.run(missing)


def test_run_gives_the_clis_report(exe, tmp_path):
    sets = {**SMALL, "frames": "6"}
    args = [a for k, v in sets.items() for a in ("--set", f"{k}={v}")]
    rc, _, err = cli(exe, "run", QUICKSTART, *args, "--no-figures", "--quiet",
                     "--out", tmp_path / "cli")
    assert rc == 0, err
    cli_report = json.loads((tmp_path / "cli" / "report.json").read_text())
    report = roughscan.run(QUICKSTART, sets, out=tmp_path / "py")
    # Same numbers (timing keys aside); paths differ only by the output folder.
    cli_report = compare_reports.replace_strings(cli_report, [(str(tmp_path / "cli"), str(tmp_path / "py"))])
    differences = []
    compare_reports.diff(cli_report, report, "", set(), 0.0, differences)
    assert differences == []
    on_disk = json.loads((tmp_path / "py" / "report.json").read_text())
    differences = []
    compare_reports.diff(on_disk, report, "", set(), 0.0, differences)
    assert differences == []
    assert (tmp_path / "py" / "series.csv").exists()


def test_run_without_out_keeps_no_files(tmp_path):
    import tempfile
    before = set(os.listdir(tempfile.gettempdir()))
    s = roughscan.Scenario.load(QUICKSTART, {**SMALL, "frames": 3})
    report = roughscan.run(s)
    assert report["scenario"] == "quickstart"
    leftover = [f for f in set(os.listdir(tempfile.gettempdir())) - before if f.startswith("roughscan_py_")]
    assert leftover == []
