"""The command line: contracts users script against, and refusal of bad input."""

import argparse
import json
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
        (["eigen", "--modes", "0"], "--modes must satisfy 1 <= modes <= 16, got 0"),
        (["eigen", "--modes", "40"], "--modes must satisfy 1 <= modes <= 16"),
        (["eigen", "--amplitude", "-1"], "--amplitude must satisfy 1e-10 <= amplitude <= 0.01, got -1"),
        (["eigen", "--elastomer", "soft"], "invalid choice"),
        (["eigen", "--rpm=-50:100:10"], "--rpm must satisfy 1 <= rpm <= 10000"),
        (["eigen", "--rpm", "-50:100:10"], "--rpm must satisfy 1 <= rpm <= 10000"),
        (["eigen", "--blade-basis", "fe", "--elements", "0"], "--elements must satisfy 3 <= elements <= 200, got 0"),
        (["eigen", "--blade-basis", "fe", "--elements", "-4"], "--elements must satisfy 3 <= elements <= 200, got -4"),
        (["eigen", "--blade-basis", "fe", "--elements", "100000"], "--elements must satisfy 3 <= elements <= 200, got 100000"),
        (["eigen", "--elements", "2.5"], "argument --elements: invalid int value: '2.5'"),
        (["eigen", "--blade-basis", "beam"], "argument --blade-basis: invalid choice: 'beam'"),
        (["optimize", "--vary", "zeta_roll=0:0.1", "--blade-basis", "fe"], "--blade-basis must be cantilever here, got 'fe'"),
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


def test_the_blade_basis_from_the_options_or_the_config_file_is_the_python_one(tmp_path, capsys):
    """--blade-basis fe --elements N and the same lines in a model file give eigen_sweep(Model(blade_basis="fe", ...))."""
    from groundres.runtime.eigen import eigen_sweep
    from groundres.runtime.parameters import Model

    config = tmp_path / "fe.toml"
    config.write_text('blade_basis = "fe"\nelements = 12\n')
    by_flags, by_file, published = tmp_path / "flags.csv", tmp_path / "file.csv", tmp_path / "published.csv"
    assert run(["eigen", "--rpm", "520", "--blade-basis", "fe", "--elements", "12", "--out", str(by_flags)], capsys)[0] == 0
    assert run(["eigen", "--rpm", "520", "--config", str(config), "--out", str(by_file)], capsys)[0] == 0
    assert run(["eigen", "--rpm", "520", "--out", str(published)], capsys)[0] == 0
    expected = eigen_sweep(Model(blade_basis="fe", elements=12), [520.0])
    for path in (by_flags, by_file):
        pd.testing.assert_frame_equal(pd.read_csv(path), expected, rtol=1e-12, check_dtype=False)
    sigma = lambda p: pd.read_csv(p).set_index("mode")["sigma_per_s"]  # noqa: E731
    assert (sigma(by_flags) - sigma(published)).abs().max() > 1e-3  # the basis matters


@pytest.mark.parametrize("text, words", [
    ('blade_basis = "beam"\n', "blade_basis must be one of cantilever, fe, got 'beam'"),
    ('blade_basis = "fe"\nelements = 0\n', "elements must satisfy 3 <= elements <= 200, got 0"),
    ('blade_basis = "fe"\nelements = 20.5\n', "elements must be of type int, got 20.5"),
])
def test_a_bad_blade_basis_in_a_config_file_names_the_field_and_the_file(text, words, tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text(text)
    code, _, err = run(["eigen", "--config", str(config), "--out", str(tmp_path / "x.csv")], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and words in lines[0] and str(config) in lines[0]


def test_unwritable_output_fails_before_computing(tmp_path, capsys):
    code, _, err = run(["eigen", "--out", str(tmp_path / "missing" / "x.csv")], capsys)
    assert code == 2 and "does not exist" in err


def test_console_script_and_derive_check():
    """The installed entry point runs, and the committed generated/ matches derive/."""
    result = subprocess.run([sys.executable, "-m", "groundres.runtime.cli", "derive", "--check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    result = subprocess.run([sys.executable, "-m", "groundres.runtime.cli", "eigen", "--rpm", "x"], capture_output=True, text=True)
    assert result.returncode == 2 and result.stderr.count("\n") == 1


# --------------------------------------------------------------------------- light registration
#
# ``--help`` must not pay for the analysis: registering a command imports none of the
# heavy libraries nor the analysis modules; they load when a command runs.

HEAVY = ("pandas", "matplotlib", "scipy", "casadi", "sympy", "dask", "tqdm")
#: runtime modules a parser may be built from (plain Python; of the package ``timedomain``, whose
#: ``__init__`` imports on first use, only ``timedomain.constants``).
LIGHT = {"cli", "parameters", "errors", "output", "contract", "timedomain"}

LIST_MODULES = """
import json, sys
{body}
heavy = {heavy!r}
light = {light!r}
bad = sorted(m for m in sys.modules if m.split(".")[0] in heavy
             or m.startswith("groundres.runtime.") and m.split(".")[2] not in light
             or m.startswith("groundres.runtime.timedomain.") and m != "groundres.runtime.timedomain.constants"
             or m.startswith("groundres.derive.") and m != "groundres.derive.cli")
print(json.dumps(bad), file=sys.stderr)
"""


def _heavy_imports(body, heavy=HEAVY):
    script = LIST_MODULES.format(body=body, heavy=heavy, light=LIGHT)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    return json.loads(result.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize("module", ["eigen", "report", "lag", "derive", "timedomain"])
def test_registering_a_command_module_imports_no_analysis(module):
    register = ("from groundres.derive.cli import register" if module == "derive"
                else f"from groundres.runtime.cli.{module} import register")
    body = f"""
from groundres.runtime.cli import Parser
{register}
register(Parser().add_subparsers(parser_class=Parser))
"""
    assert _heavy_imports(body, HEAVY + ("numpy",)) == []  # NumPy alone costs about 0.1 s


def _commands():
    from groundres.runtime.cli import build_parser

    return [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)][0].choices


@pytest.mark.parametrize("argv", [["--help"]] + [[name, "--help"] for name in sorted(_commands())])
def test_help_imports_no_analysis(argv):
    """``groundres --help`` and ``groundres COMMAND --help`` as a user runs them."""
    assert _heavy_imports(f"from groundres.runtime.cli import main\nassert main({argv!r}) == 0") == []


# --------------------------------------------------------------------------- one vocabulary


def test_describing_variant_flag_and_its_deprecated_alias(tmp_path, capsys):
    new, old = tmp_path / "new.csv", tmp_path / "old.csv"
    code, _, err = run(["eigen", "--rpm", "400", "--describing", "published", "--amplitude", "0.0003", "--out", str(new)], capsys)
    assert code == 0 and "deprecated" not in err
    code, _, err = run(["eigen", "--rpm", "400", "--elastomer", "published", "--amplitude", "0.0003", "--out", str(old)], capsys)
    assert code == 0 and "groundres eigen: warning: --elastomer is deprecated, use --describing" in err
    assert new.read_text() == old.read_text()
    code, _, _ = run(["eigen", "--rpm", "400", "--amplitude", "0.0003", "--out", str(old)], capsys)
    assert new.read_text() != old.read_text()  # exact and published differ at 2 mm


@pytest.mark.parametrize("command", ["eigen", "locations", "elastomer", "hysteresis"])
def test_every_command_with_the_variant_has_describing_and_the_alias(command):
    options = {s for a in _commands()[command]._actions for s in a.option_strings}
    assert {"--describing", "--elastomer"} <= options


def test_library_errors_are_translated_to_flags(tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text("K1 = -5.0\n")
    code, _, err = run(["eigen", "--config", str(config), "--out", str(tmp_path / "x.csv")], capsys)
    assert code == 2 and err.strip() == (f"groundres eigen: error: K1 must satisfy 100 <= K1 <= 1e+10 N/m, got -5 "
                                         f"(in --config {config})")
    config.write_text("xi1 = 0.3\n")
    code, _, err = run(["eigen", "--config", str(config), "--out", str(tmp_path / "x.csv")], capsys)
    assert "error: xi1 and xi2 must satisfy" in err and "in --config" in err  # from the file, not --xi1
    code, _, err = run(["eigen", "--config", str(config), "--xi2", "0.2", "--out", str(tmp_path / "x.csv")], capsys)
    assert "error: xi1 and --xi2 must satisfy" in err


def test_translation_uses_the_parameter_or_the_leading_word():
    from groundres.runtime.cli import build_parser, translate
    from groundres.runtime.errors import ValidationError

    parser = build_parser()
    hysteresis = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)][0].choices["hysteresis"]
    args = parser.parse_args(["hysteresis", "--amplitude-mm", "1"])
    err = ValidationError("amplitude_mm must satisfy 1e-06 <= amplitude_mm <= 100 mm, got 1e+308", "amplitude_mm")
    assert translate(err, hysteresis, args) == "--amplitude-mm must satisfy 1e-06 <= amplitude_mm <= 100 mm, got 1e+308"
    assert translate(ValidationError("samples must be even, got 7"), hysteresis, args) == "--samples must be even, got 7"
    # a parameter no option set is left as the library spelled it
    assert translate(ValidationError("variant must be one of exact", "variant"), hysteresis, args) == "variant must be one of exact"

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


def test_a_closed_pipe_on_standard_output_ends_quietly():
    """``groundres ... | head -c 10``: no traceback when the reader of standard output goes away."""
    child = subprocess.Popen([sys.executable, "-m", "groundres.runtime.cli", "hysteresis", "--amplitude-mm", "1.5,2"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    child.stdout.close()  # the reader is gone before the table is printed
    err = child.stderr.read().decode()
    assert child.wait() == 141
    assert "Traceback" not in err and "Exception ignored" not in err
