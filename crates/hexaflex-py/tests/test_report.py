"""Model.report: the command's report, page for page, and its refusals."""

import html
import re
from pathlib import Path

import pytest

import hexaflex
from conftest import MODELS, args, load


def _closing_line(stderr: str):
    """The counts of the command's last line: figures, passed, checked, not applicable."""
    m = re.search(
        r"wrote .*index\.html \((\d+) figures; (\d+) of (\d+) checks passed(?:, (\d+) not applicable)?\)",
        stderr,
    )
    assert m, stderr
    figures, passed, checked, na = m.groups()
    return int(figures), int(passed), int(checked), int(na or 0)


@pytest.mark.parametrize("path", MODELS)
def test_report_is_the_commands(cli, tmp_path, path):
    m = load(path)
    ours = tmp_path / "package"
    d = m.report(ours)
    theirs = tmp_path / "command"
    code, _, err = cli("report", *args(path), "--out", str(theirs))
    assert code == 0, err
    # The same page and the same figures, byte for byte: one build, two front ends.
    assert (ours / "index.html").read_text() == (theirs / "index.html").read_text()
    names = sorted(p.name for p in (ours / "figures").iterdir())
    assert names == sorted(p.name for p in (theirs / "figures").iterdir())
    assert sorted(d["figures"]) == names
    for n in names:
        assert (ours / "figures" / n).read_bytes() == (theirs / "figures" / n).read_bytes(), n
    # The summary counts what the command's closing line counts, and lists every check.
    figures, passed, checked, na = _closing_line(err)
    assert (len(d["figures"]), d["passed"], d["passed"] + d["failed"], d["not_applicable"]) == (
        figures, passed, checked, na,
    )
    assert len(d["checks"]) == d["passed"] + d["failed"] + d["not_applicable"]
    assert d["failed"] == 0 and d["passed"] > 0
    assert Path(d["index"]) == ours / "index.html"
    for c in d["checks"]:
        assert c["outcome"] in ("pass", "fail", "not applicable")
        if c["outcome"] == "pass":
            v, t = c["value"], c["threshold"]
            assert v <= t if c["relation"] == "<=" else v > t, c
        else:
            assert c["outcome"] != "not applicable" or c["reason"]
    # Every check the page shows is in the summary (by name).
    page = html.unescape((ours / "index.html").read_text())
    for c in d["checks"]:
        assert c["name"] in page, c["name"]


def test_report_options_and_force(tmp_path):
    m = hexaflex.Model.paper_case()
    out = tmp_path / "r"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    # A non-empty directory is refused, and left as it was.
    with pytest.raises(hexaflex.ModelError, match="not empty.*--force"):
        m.report(out)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    # With force, only the report's own files are written; `figures` copies the figures.
    figs = tmp_path / "figs"
    figs.mkdir()
    d = m.report(out, force=True, impulse=0.02, figures=figs)
    assert (out / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in figs.iterdir()) == sorted(d["figures"])
    assert "0.02" in (out / "index.html").read_text()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(impulse=-1.0), "--impulse -1: must be a positive number"),
        (dict(impulse=float("nan")), "--impulse NaN: must be a positive number"),
        (dict(figures="does/not/exist"), "--figures does/not/exist: not an existing directory"),
    ],
)
def test_bad_report_options_raise_model_error(tmp_path, kwargs, message):
    m = hexaflex.Model.paper_case()
    with pytest.raises(hexaflex.ModelError, match=re.escape(message)):
        m.report(tmp_path / "r", **kwargs)
    assert not (tmp_path / "r").exists()


def test_a_report_into_a_missing_parent_raises_model_error(tmp_path):
    with pytest.raises(hexaflex.ModelError, match="parent directory .* does not exist"):
        hexaflex.Model.paper_case().report(tmp_path / "no" / "r")


def test_ctrl_c_stops_a_report_and_writes_nothing(tmp_path):
    import signal
    import threading
    import time

    # A report that takes seconds (the paper case's now takes less than the timer): the
    # as-built hexapod's long, beating records.
    model = hexaflex.Model.from_file("examples/as_built_asymmetric.toml")
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            model.report(tmp_path / "r")
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # Give an abandoned computation the time to write, were it still running.
    time.sleep(1.0)
    assert list(tmp_path.iterdir()) == []
