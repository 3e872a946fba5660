"""compare, mc, verify and study: the command line's results, as lists of dicts."""
import csv
import re

import pytest

import strata
from conftest import run_cli


def test_compare_is_strata_compare(tmp_path):
    flags = ["--width", "16", "--height", "12", "--sampler", "independent", "-q"]
    for seed in (1, 2):
        code, _, err = run_cli("render", "cornell-box", *flags, "--spp", 4 * seed, "--seed", seed,
                               "-o", tmp_path / f"{seed}.exr")
        assert code == 0, err
    code, out, _ = run_cli("compare", tmp_path / "1.exr", tmp_path / "2.exr")
    printed = dict(line.split(None, 1) for line in out.splitlines())
    c = strata.compare(tmp_path / "1.exr", strata.read_exr(tmp_path / "2.exr"))
    assert f"{c['mse']:.6g}" == printed["MSE"].split()[0]
    assert f"{c['rel_mse']:.6g}" == printed["relMSE"].split()[0]
    assert [f"{z:+.3f}" for z in c["z"]] == re.findall(r"[-+]\d+\.\d+", printed["z"])[:3]
    sobol = strata.render("cornell-box", width=16, height=12, spp=4)
    assert strata.compare(sobol, sobol)["z"] is None  # s²/n of a correlated sampler: no z
    with pytest.raises(ValueError, match="16x12, the reference 8x8"):
        strata.compare(sobol, strata.render("cornell-box", width=8, height=8, spp=1))


def test_mc_is_strata_mc(tmp_path):
    code, _, err = run_cli("mc", "integral", "--samples", 10000, "--seed", 5,
                           "--csv", tmp_path / "mc.csv")
    assert code == 0, err
    with open(tmp_path / "mc.csv") as f:
        expected = list(csv.DictReader(line for line in f if not line.startswith("#")))
    rows = strata.mc("integral", samples=10000, seed=5)
    assert len(rows) == len(expected) > 1
    for row, line in zip(rows, expected):
        assert row["experiment"] == "integral" and row["truth"] == 2
        numbers = [v for v in line.values()]
        assert f"{row['mean']:.9g}" in numbers or any(
            float(v) == pytest.approx(row["mean"], rel=1e-6) for v in numbers
            if re.fullmatch(r"[-+0-9.e]+", v))
    with pytest.raises(ValueError, match="experiment: unknown value 'poker'"):
        strata.mc("poker")
    with pytest.raises(ValueError, match="samples"):
        strata.mc("dice", samples=1)


VERIFY = dict(size=16, spp=32)


def test_verify_is_strata_verify():
    code, out, _ = run_cli("verify", "cornell-box", "--size", 16, "--spp", 32)
    lines = [l for l in out.splitlines() if l.split()[0] in ("PASS", "FAIL", "INCONCLUSIVE")]
    rows = strata.verify("cornell-box", **VERIFY)
    assert [r["technique"] for r in rows] == [f"--integrator {p}"
                                               for p in ("reference", "bsdf", "nee", "mis")]
    for row, line in zip(rows, lines):
        assert line.split()[0] == row["verdict"]
        z = re.search(r"image z = (\S+) (\S+) (\S+)", line).groups()
        assert list(z) == [f"{v:+.2f}" for v in row["image_z"]]
    assert code == {"PASS": 0, "FAIL": 1}.get(
        "FAIL" if any(r["verdict"] == "FAIL" for r in rows) else
        "PASS" if all(r["verdict"] == "PASS" for r in rows) else "", 3)
    with pytest.raises(ValueError, match="vary"):
        strata.verify("cornell-box", vary=["integrator"], **VERIFY)


def test_study_is_strata_study(tmp_path):
    args = ["--spp", "1,2", "--seeds", 1, "--size", 16, "--reference-spp", 16, "--no-report",
            "--vary", "integrator=nee,mis"]
    code, _, err = run_cli("study", "cornell-box", "-o", tmp_path / "cli", *args)
    assert code == 0, err
    rows = strata.study("cornell-box", tmp_path / "py", spp=[1, 2], seeds=1, size=16,
                        reference_spp=16, no_report=True, vary=["integrator=nee,mis"])
    with open(tmp_path / "cli" / "results.csv") as f:
        expected = list(csv.DictReader(line for line in f if not line.startswith("#")))
    assert len(rows) == len(expected) == 4
    for row, line in zip(rows, expected):
        assert row["technique"] == line["technique"] and str(row["budget"]) == line["budget"]
        assert f"{row['relmse']:.9g}" == line["relmse"]
    assert strata.study("cornell-box", tmp_path / "py", spp=[1, 2], seeds=1, size=16,
                        reference_spp=16, no_report=True, vary=["integrator=nee,mis"]) == rows
