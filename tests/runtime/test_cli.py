"""The command line: contracts users script against, and refusal of bad input."""

import subprocess
import sys

import pandas as pd
import pytest

from groundres.runtime.cli import main


def run(args, capsys):
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_eigen_defaults_are_the_baseline_study(tmp_path, capsys):
    out = tmp_path / "eigen.csv"
    code, _, err = run(["eigen", "--out", str(out), "--plot", str(tmp_path / "eigen.png")], capsys)
    assert code == 0, err
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["rpm", "mode", "freq_hz", "sigma_per_s",
                                   "damping_ratio", "lag_fraction", "roll_fraction", "pitch_fraction"]
    assert len(frame) == 131 * 4 and frame["rpm"].min() == 50 and frame["rpm"].max() == 700
    assert set(frame["mode"]) == {"lag_regressive", "lag_progressive", "body_pitch", "body_roll"}
    assert (tmp_path / "eigen.png").stat().st_size > 10_000


def test_locations_contract(tmp_path, capsys):
    out = tmp_path / "loc.csv"
    code, _, err = run(["locations", "--xi1", "0.05:0.1:0.05", "--xi2", "0.2,0.3", "--rpm", "450:600:10",
                        "--out", str(out), "--plot", str(tmp_path / "loc.svg")], capsys)
    assert code == 0, err
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["xi1", "xi2", "max_sigma_roll_per_s", "rpm_at_max_roll",
                                   "max_sigma_pitch_per_s", "rpm_at_max_pitch", "max_sigma_per_s", "rpm_at_max", "mode_at_max"]
    assert len(frame) == 4
    assert (tmp_path / "loc.svg").read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize(
    "args, words",
    [
        (["eigen", "--rpm", "700:50:5"], "--rpm 700:50:5: stop must be >= start"),
        (["eigen", "--rpm", "50:700:0"], "step must be > 0"),
        (["eigen", "--rpm", "fast"], "is not a number"),
        (["eigen", "--xi1", "0.3", "--xi2", "0.2"], "0 < xi1 < xi2 < 1"),
        (["eigen", "--modes", "0"], "modes must be >= 1"),
        (["eigen", "--modes", "40"], "modes must satisfy 1 <= modes <= 16"),
        (["eigen", "--amplitude", "-1"], "amplitude must be > 0"),
        (["eigen", "--elastomer", "soft"], "invalid choice"),
        (["eigen", "--rpm=-50:100:10"], "rpm must satisfy 1 <= rpm <= 10000"),
    ],
)
def test_bad_input_gives_one_line_and_exit_code_2(args, words, tmp_path, capsys):
    code, _, err = run(args + ["--out", str(tmp_path / "x.csv")], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0]
    assert not (tmp_path / "x.csv").exists()


def test_bad_config_file(tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text("xi1 = 0.1\nwing_span = 3\n")
    code, _, err = run(["eigen", "--config", str(config), "--out", str(tmp_path / "x.csv")], capsys)
    assert code == 2 and "unknown key(s) wing_span" in err


def test_config_file_values_are_used(tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text("zeta_roll = 0.082\nzeta_pitch = 0.0529\n")
    damped, plain = tmp_path / "d.csv", tmp_path / "p.csv"
    assert run(["eigen", "--rpm", "520", "--config", str(config), "--out", str(damped)], capsys)[0] == 0
    assert run(["eigen", "--rpm", "520", "--out", str(plain)], capsys)[0] == 0
    roll = lambda p: pd.read_csv(p).set_index("mode").loc["body_roll", "sigma_per_s"]  # noqa: E731
    assert roll(damped) < roll(plain)


def test_unwritable_output_fails_before_computing(tmp_path, capsys):
    code, _, err = run(["eigen", "--out", str(tmp_path / "missing" / "x.csv")], capsys)
    assert code == 2 and "does not exist" in err


def test_console_script_and_derive_check():
    """The installed entry point runs, and the committed generated/ matches derive/."""
    result = subprocess.run([sys.executable, "-m", "groundres.runtime.cli", "derive", "--check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    result = subprocess.run([sys.executable, "-m", "groundres.runtime.cli", "eigen", "--rpm", "x"], capture_output=True, text=True)
    assert result.returncode == 2 and result.stderr.count("\n") == 1


def test_locations_plots_a_grid_of_one_row(tmp_path, capsys):
    """A grid that cannot be contoured (one xi1) is drawn as lines, after the CSV, without a traceback."""
    code, _, err = run(["locations", "--xi1", "0.05", "--xi2", "0.2,0.3", "--rpm", "450:600:50",
                        "--out", str(tmp_path / "l.csv"), "--plot", str(tmp_path / "l.png")], capsys)
    assert code == 0, err
    assert len(pd.read_csv(tmp_path / "l.csv")) == 2 and (tmp_path / "l.png").stat().st_size > 10_000


def test_locations_refuses_a_grid_too_large_before_computing(tmp_path, capsys):
    code, _, err = run(["locations", "--rpm", "250:700:0.05", "--out", str(tmp_path / "l.csv")], capsys)
    assert code == 2 and "10 x 21 x 9001 = 1,890,210 operating points" in err and err.count("\n") == 1
    assert not (tmp_path / "l.csv").exists()


def test_eigen_never_writes_a_row_that_is_not_finite(tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text("F = 1e308\n")
    code, _, err = run(["eigen", "--config", str(config), "--rpm", "450", "--out", str(tmp_path / "e.csv")], capsys)
    # refused by the eigenanalysis (K'' overflows), or by a documented range of F once Model has one
    assert code == 2 and err.startswith("groundres eigen: error:") and err.count("\n") == 1
    assert not (tmp_path / "e.csv").exists()
