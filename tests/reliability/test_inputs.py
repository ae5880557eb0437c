"""Every input answered: extreme and malformed values get one line and an exit code, never a traceback.

The cases of the reliability review (issue 10, items 5, 11-13), run in process through
``groundres.runtime.cli.main`` (each is refused before any long computation). Bad input
exits 2 with ``groundres COMMAND: error: ...``; a result that cannot be written exits 1
naming the file; an output that is a special file is written to, never replaced.
"""

import argparse
import os
import stat

import numpy as np
import pytest

from groundres.runtime.cli import build_parser, main
from groundres.runtime.output import atomic_path, write_csv


def _commands():
    return [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)][0].choices


def _run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err.strip().splitlines()


def _refused(argv, capsys, words=""):
    code, _, err = _run(argv, capsys)
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith(f"groundres {argv[0]}: error: "), err
    assert words in err[0], err
    return err[0]


#: (command, action) of every option that takes a range (its type is made by ``options.range_type``).
RANGE_OPTIONS = [(name, action) for name, sub in _commands().items() for action in sub._actions
                 if getattr(action.type, "__qualname__", "").startswith("range_type.")]


def test_range_options_are_found():
    found = {(name, action.option_strings[0]) for name, action in RANGE_OPTIONS}
    assert {("eigen", "--rpm"), ("locations", "--xi1"), ("stability-map", "--roll0-deg"),
            ("frequency-amplitude", "--tip-amplitude"), ("hysteresis", "--amplitude-mm")} <= found


@pytest.mark.parametrize("text, words", [
    ("0:1e308:1e-308", "points, at most 100000 allowed"),  # the count overflows
    ("-1e308:1e308:1e300", "points, at most 100000 allowed"),  # the span overflows
    ("inf", "must be finite"),
    ("nan", "must be finite"),
    ("1:nan:1", "must be finite"),
    ("-inf:0:1", "must be finite"),
    ("1,2,x", "is not a number"),
])
@pytest.mark.parametrize("command, action", RANGE_OPTIONS, ids=[f"{c}{a.option_strings[0]}" for c, a in RANGE_OPTIONS])
def test_every_range_option_refuses_overflow_inf_and_nan(command, action, text, words, capsys):
    line = _refused([command, action.option_strings[0], text], capsys, words)
    assert f"argument {action.option_strings[0]}: {action.option_strings[0]} " in line


@pytest.mark.parametrize("argv, words", [
    (["eigen", "--amplitude", "1e308"], "--amplitude must satisfy 1e-10 <= amplitude <= 0.01, got 1e+308"),
    (["eigen", "--amplitude", "1e-320"], "--amplitude must satisfy"),
    (["frequency-amplitude", "--tip-amplitude", "1e-320"], "--tip-amplitude must satisfy"),
    (["frequency-amplitude", "--tip-amplitude", "1e308"], "--tip-amplitude must satisfy"),
    (["hysteresis", "--frequency-rad-s", "inf"], "--frequency-rad-s must satisfy 0.001 <= frequency_rad_s <= 1000000 rad/s"),
    (["hysteresis", "--frequency-rad-s", "1e308"], "--frequency-rad-s must satisfy"),
    (["hysteresis", "--amplitude-mm", "1e308"], "--amplitude-mm must satisfy 1e-06 <= amplitude_mm <= 100 mm"),
    (["elastomer", "--amplitude-mm", "1e308,1e-320"], "--amplitude-mm must satisfy"),
    (["elastomer", "--amplitude-mm", "1e-320"], "--amplitude-mm must satisfy"),
    (["hysteresis", "--samples", "1000000000"], "--samples must satisfy 16 <= samples <= 1048576"),
])
def test_extreme_values_are_refused_with_their_range(argv, words, tmp_path, capsys):
    _refused(argv + ["--out", str(tmp_path / "x.csv")], capsys, words)
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("config, words", [
    ("length = 1e-300", "length must satisfy 0.1 <= length <= 200 m"),
    ("K3 = 1e300\nK5 = 1e300\nK7 = 1e300", "K3 must satisfy 0 <= K3 <= 1e+16 N/m^3"),
    ("F = 1e300", "F must satisfy 0 <= F <= 100000 N"),
    ("amplitude = 1e308", "amplitude must satisfy"),
])
@pytest.mark.parametrize("command", ["eigen", "hysteresis", "elastomer", "frequency-amplitude"])
def test_extreme_model_files_are_refused(command, config, words, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text(config + "\n")
    line = _refused([command, "--config", str(path), "--out", str(tmp_path / "x.csv")], capsys, words)
    assert f"(in --config {path})" in line


@pytest.mark.parametrize("command", ["eigen", "locations", "report", "simulate", "stability-map",
                                     "frequency-amplitude", "elastomer", "hysteresis"])
def test_config_that_is_not_utf8(command, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_bytes("# réglage\nxi1 = 0.1\n".encode("latin-1"))
    extra = {"simulate": ["--rpm", "450", "--roll0-deg", "1"], "stability-map": ["--rpm", "450", "--roll0-deg", "1"]}
    out = tmp_path / ("r" if command == "report" else "x.csv")
    _refused([command, *extra.get(command, []), "--config", str(path), "--out", str(out)], capsys, "is not UTF-8 text")


def test_hysteresis_without_friction_and_hysteresis_prints_finite_errors(tmp_path, capsys):
    path = tmp_path / "elastic.toml"
    path.write_text("F = 0.0\nh1 = 0.0\n")
    code, out, err = _run(["hysteresis", "--config", str(path), "--samples", "64"], capsys)
    assert code == 0, err
    rows = out.splitlines()[2:]
    assert len(rows) == 2 and not any(word in out.lower() for word in ("nan", "inf"))


@pytest.mark.parametrize("argv, words", [
    (["eigen", "--xi1", "-0.1"], "--xi1 must satisfy 0 < xi1 < 1, got -0.1"),
    (["eigen", "--xi1", "-1e-3"], "--xi1 must satisfy 0 < xi1 < 1, got -0.001"),
    (["eigen", "--zeta-roll", "-.5"], "--zeta-roll must satisfy 0 <= zeta_roll < 1"),
    (["hysteresis", "--amplitude-mm", "-1,2"], "--amplitude-mm must satisfy"),
    (["frequency-amplitude", "--tip-amplitude", "-0.01:0.01:0.01"], "--tip-amplitude must satisfy"),
])
def test_negative_values_need_no_equals_sign(argv, words, tmp_path, capsys):
    _refused(argv + ["--out", str(tmp_path / "x.csv")], capsys, words)


def test_negative_ranges_parse_without_equals_sign():
    parser = build_parser()
    args = parser.parse_args(["stability-map", "--rpm", "450", "--roll0-deg", "-2:2:1", "--out", "m.csv"])
    assert np.array_equal(args.roll0_deg, [-2, -1, 0, 1, 2])
    assert parser.parse_args(["simulate", "--rpm", "450", "--roll0-deg", "-2e-1"]).roll0_deg == -0.2


# --------------------------------------------------------------------------- outputs


def _full_device(tmp_path, name):
    """A path in ``tmp_path`` that is a symbolic link to ``/dev/full`` (every write fails with ENOSPC)."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full on this system")
    link = tmp_path / name
    link.symlink_to("/dev/full")
    return link


@pytest.mark.parametrize("argv", [
    ["eigen", "--rpm", "300"],
    ["elastomer", "--amplitude-mm", "1,2"],
    ["frequency-amplitude", "--tip-amplitude", "0.01"],
    ["hysteresis", "--samples", "16"],
])
def test_full_disk_on_out_is_one_line_naming_the_file(argv, tmp_path, capsys):
    full = _full_device(tmp_path, "x.csv")
    code, _, err = _run(argv + ["--out", str(full)], capsys)
    assert code == 1 and len(err) == 1, err
    assert err[0] == f"groundres {argv[0]}: error: cannot write {full}: No space left on device"
    assert stat.S_ISCHR(os.stat(full).st_mode)  # the link still leads to the device


def test_full_disk_on_plot_is_one_line_naming_the_file(tmp_path, capsys):
    full = _full_device(tmp_path, "e.png")
    code, _, err = _run(["elastomer", "--amplitude-mm", "1,2", "--out", str(tmp_path / "e.csv"), "--plot", str(full)], capsys)
    assert code == 1 and err == [f"groundres elastomer: error: cannot write {full}: No space left on device"]
    assert (tmp_path / "e.csv").exists()  # the CSV before it was written


def test_a_special_file_is_written_to_not_replaced(tmp_path):
    """Renaming onto a device or FIFO would replace it by a regular file (as root even /dev/full)."""
    import pandas as pd

    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so that the writer's open does not block
    try:
        write_csv(pd.DataFrame({"a": [1, 2]}), fifo)
        assert os.read(reader, 1000) == b"a\n1\n2\n"
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    full = _full_device(tmp_path, "full.csv")
    with pytest.raises(Exception, match="No space left on device"):
        write_csv(pd.DataFrame({"a": [1]}), full)
    assert full.is_symlink() and stat.S_ISCHR(os.stat(full).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full.csv", "pipe.csv"]  # no temporary files left


def test_a_failed_write_keeps_the_previous_file(tmp_path):
    import errno

    from groundres.runtime.errors import OutputError

    target = tmp_path / "kept.csv"
    target.write_text("previous\n")
    with pytest.raises(OutputError, match=f"cannot write {target}: No space left on device"):
        with atomic_path(target) as tmp:
            open(tmp, "w").write("half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert target.read_text() == "previous\n" and os.listdir(tmp_path) == ["kept.csv"]
