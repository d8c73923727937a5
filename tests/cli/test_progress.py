"""Progress and logs of the command line: a tqdm bar on a terminal, plain lines at an
interval elsewhere, nothing with -q; notes, warnings and -v's debug lines through logging.

The clock is a fake one: nothing sleeps and nothing is timed.
"""

import io
import logging
import sys
import warnings

import pytest

from kinkmap.cli import ProgressBar, UI, logging_to_stderr, main
from kinkmap.cli import info as info_command
from kinkmap.cli.progress import ENV_SECONDS, LOG_SECONDS, log_seconds, program

SMALL = """\
D = { start = 0.05, stop = 0.95, num = 12 }
sigma1 = { start = 1e-4, stop = 1.0, num = 9, spacing = "log" }
c = 0.01
method = ["exact", "ebm"]
"""


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


class Clock:
    """A clock that moves only when told."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# -- off a terminal: plain lines --------------------------------------------------------

def test_plain_lines_at_the_interval_and_at_the_end():
    stream, clock = io.StringIO(), Clock()
    with program("kinkmap sweep"):
        bar = ProgressBar(stream=stream, methods=["exact", "ebm"], interval=10.0, clock=clock)
    for done in range(0, 4_100_001, 100_000):     # one call every 5 s, 42 calls
        bar(done, 4_100_000, "exact")
        clock.now += 5.0
    bar.close()
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert len(lines) == 21                       # every 10 s, and the last call at close
    assert lines[0] == ("kinkmap sweep: 200,000/4,100,000 points (5%), 10 s, about "
                        "3 min 15 s left; exact (1/2)")
    assert all(ln.startswith("kinkmap sweep: ") and " points (" in ln for ln in lines)
    assert lines[-1] == ("kinkmap sweep: 4,100,000/4,100,000 points (100%), 3 min 25 s; "
                         "exact (1/2)")


def test_no_line_for_work_shorter_than_the_interval():
    stream, clock = io.StringIO(), Clock()
    bar = ProgressBar(stream=stream, interval=30.0, clock=clock)
    for done in range(11):
        bar(done, 10, "x")
        clock.now += 1.0
    bar.close()
    assert stream.getvalue() == ""


def test_a_new_phase_has_its_own_time_left():
    stream, clock = io.StringIO(), Clock()
    bar = ProgressBar(stream=stream, interval=0.0, clock=clock)
    bar(0, 100, "exact")
    clock.now += 10.0
    bar(50, 100, "exact")                         # 5 points/s: 10 s left
    clock.now += 10.0
    bar(0, 100, "ebm")
    clock.now += 1.0
    bar(50, 100, "ebm")                           # 50 points/s: 1 s left
    bar.close()
    lines = stream.getvalue().splitlines()
    assert "about 10 s left" in lines[1] and "about 1.0 s left" in lines[3]


def test_the_interval_from_the_environment(monkeypatch):
    monkeypatch.delenv(ENV_SECONDS, raising=False)
    assert log_seconds() == LOG_SECONDS == 30.0
    monkeypatch.setenv(ENV_SECONDS, "0.5")
    assert log_seconds() == 0.5 and ProgressBar(stream=io.StringIO()).interval == 0.5
    assert ProgressBar(stream=FakeTTY()).interval == 0.1      # a terminal's redraws
    for bad in ("soon", "-1", "inf", "nan"):
        monkeypatch.setenv(ENV_SECONDS, bad)
        with pytest.raises(ValueError, match=f"{ENV_SECONDS} must be a number of seconds "
                                             f">= 0.*got '{bad}'"):
            log_seconds()


def test_cli_sweep_lines_and_quiet(tmp_path, capsys, config, monkeypatch):
    monkeypatch.setenv(ENV_SECONDS, "0")           # a line at every report
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "m.nc")
    assert status == 0
    lines = [ln for ln in err.splitlines() if ln.startswith("kinkmap sweep: ")]
    assert lines and "\r" not in err
    assert lines[-1].startswith("kinkmap sweep: 108/108 points (100%), ")
    status, stdout, err = run(capsys, "sweep", config, "-o", tmp_path / "q.nc", "-q")
    assert status == 0 and stdout == "" and err == ""


def test_cli_bad_interval_is_one_line(tmp_path, capsys, config, monkeypatch):
    monkeypatch.setenv(ENV_SECONDS, "often")
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "m.nc")
    assert status == 2 and err.strip() == (
        f"kinkmap: error: {ENV_SECONDS} must be a number of seconds >= 0 (the interval "
        "between progress lines), got 'often'")
    assert not (tmp_path / "m.nc").exists()
    assert run(capsys, "sweep", config, "-o", tmp_path / "m.nc", "-q")[0] == 0  # not read


# -- on a terminal: tqdm ----------------------------------------------------------------

def test_a_terminal_draws_through_tqdm(monkeypatch):
    tqdm = pytest.importorskip("tqdm.std").tqdm
    drawn = []
    display = tqdm.display
    monkeypatch.setattr(tqdm, "display", lambda self, *a, **k: (drawn.append(str(self)),
                                                                 display(self, *a, **k))[1])
    stream, clock = FakeTTY(), Clock()
    bar = ProgressBar(stream=stream, methods=["exact", "ebm"], interval=0.0, clock=clock)
    bar(0, 2000, "exact")
    clock.now += 2.0
    bar(1000, 2000, "exact")
    clock.now += 2.0
    bar(2000, 2000, "ebm")                        # the end: drawn by close
    assert len(drawn) == 2
    bar.close()
    assert len(drawn) == 3 and stream.getvalue().endswith("\n")
    assert drawn[1] == (" 50.0%|############            | 1k/2k points  2.0 s, ETA 2.0 s, "
                        "500 points/s  exact (1/2)")
    assert drawn[2].startswith("100.0%|####") and drawn[2].endswith("ebm (2/2)")


def test_a_line_beside_a_bar_redraws_the_bar(monkeypatch):
    tty = FakeTTY()
    monkeypatch.setattr(sys, "stderr", tty)
    bar = ProgressBar(interval=0.0)
    bar(1, 4, "exact")
    with logging_to_stderr(UI()):
        logging.getLogger("kinkmap").info("half way")
    bar.close()
    before, after = tty.getvalue().split("kinkmap: note: half way\n")
    assert " 25.0%" in before and before.endswith("\r")     # the bar cleared first
    assert " 25.0%" in after and after.endswith("\n")       # and drawn again below


# -- logging: notes, warnings, -v ---------------------------------------------------------

def test_verbose_shows_debug_lines(tmp_path, capsys, config):
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "m.nc", "--chunk-points", 50)
    assert status == 0 and "debug" not in err
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "v.nc", "--chunk-points", 50,
                         "-v")
    assert status == 0
    debug = [ln for ln in err.splitlines() if ln.startswith("kinkmap: debug: ")]
    assert "kinkmap: debug: computed chunk 0 (1/3 chunks done)" in debug
    assert any(ln.startswith("kinkmap: debug: estimate: peak memory ") for ln in debug)
    assert sum(ln.startswith("kinkmap: debug: writing ") for ln in debug) == 1  # not each %
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "w.nc", "-q", "-v")
    assert status == 2 and err == ("kinkmap: error: give -q/--quiet or -v/--verbose, "
                                   "not both\n")


def test_notes_and_warnings_through_logging(capsys, monkeypatch):
    seen = []

    def execute(args, ui):
        ui.note("a note")
        ui.debug("a detail")
        warnings.warn("a file\nwarning", UserWarning)
        logging.getLogger("kinkmap.sweep").debug("from the library")
        seen.append(logging.getLogger("kinkmap").level)

    monkeypatch.setattr(info_command, "execute", execute)
    showwarning = warnings.showwarning
    assert run(capsys, "info", "x.nc") == (0, "", "kinkmap: note: a note\n"
                                                  "kinkmap: warning: a file warning\n")
    assert run(capsys, "info", "x.nc", "-q")[2] == "kinkmap: warning: a file warning\n"
    assert run(capsys, "info", "x.nc", "-v")[2] == (
        "kinkmap: note: a note\nkinkmap: debug: a detail\nkinkmap: warning: a file warning\n"
        "kinkmap: debug: from the library\n")
    assert seen == [logging.INFO, logging.WARNING, logging.DEBUG]
    # and all is as it was: no handler left, warnings shown as before
    assert logging.getLogger("kinkmap").handlers == []
    assert all(isinstance(h, logging.NullHandler)
               for h in logging.getLogger("py.warnings").handlers)
    assert warnings.showwarning is showwarning
