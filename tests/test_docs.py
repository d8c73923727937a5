"""The documentation runs and quotes what the results hold.

* Python blocks (```python) of README.md and of each docs/*.md run in order in one
  namespace per file, in an empty temporary working directory. A block whose first line
  starts with ``>>>`` is a doctest: its printed output must match (``...`` and runs of
  whitespace match loosely).
* Shell blocks (```bash, ```console, ```sh): every line that starts with ``kinkmap``
  runs, in order per file, through ``kinkmap.cli.main`` in a temporary directory (a
  ``> FILE`` redirect writes FILE) and must exit with status 0, at the scale the line
  shows: a config sweep at its full size, a ``--scale`` as given. Only ``run`` and
  ``reproduce`` without a ``--scale`` of their own (whole scenes: 17 s for
  ``run --scene salts``, 35 s for ``reproduce`` on the 2-core machine) get a tiny one. Every command the docs name (```kinkmap CMD``` in text or a
  shell line; bad_input.md's invalid ones aside) has a working ``--help``.
* Every kink boundary a Python example keeps (a name bound to a
  :func:`kinkmap.boundary` result) has a traced value at each of its points, unless
  the example prints a NaN for the reader (a doctest whose output shows ``nan``).
* Tables and text in docs/benchmarks.md under a ``<!-- from results/FILE -->`` line are
  copies of what the benchmark scripts wrote: every line must still be in FILE.
* The README's findings are computed here from the maps in results/ (the default
  scene's, as ``kinkmap run`` writes them), and its speed figures must appear in
  results/benchmark_summary.md.
"""

from __future__ import annotations

import contextlib
import doctest
import io
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = {"bash", "console", "sh", "shell"}
TINY_SCALE = "0.02"            # the scene axes shrink to their minimum of 3 points
SCALED = {"run", "reproduce"}  # whole scenes: tiny unless the line gives its own --scale


def fenced_blocks(path):
    """(language, first line number, text, the non-blank line before the fence)."""
    blocks, lang, start, body, before = [], None, 0, [], ""
    previous = ""
    for number, line in enumerate(path.read_text().splitlines(), 1):
        fence = re.match(r"^```\s*([\w+-]*)\s*$", line)
        if lang is None:
            if fence:
                lang, start, body, before = fence.group(1).lower(), number + 1, [], previous
            elif line.strip():
                previous = line.strip()
        elif fence and not fence.group(1):
            blocks.append((lang, start, "\n".join(body) + "\n", before))
            lang = None
        else:
            body.append(line)
    assert lang is None, f"{path.name}: unclosed code block from line {start}"
    return blocks


def python_blocks(path):
    return [(start, text) for lang, start, text, _ in fenced_blocks(path) if lang == "python"]


def shell_commands(path):
    """The ``kinkmap ...`` lines of a file's shell blocks, ``$ `` prompts removed."""
    out = []
    for lang, start, text, _ in fenced_blocks(path):
        if lang not in SHELL:
            continue
        for offset, line in enumerate(text.splitlines()):
            line = line.strip().removeprefix("$ ")
            if line.startswith("kinkmap "):
                out.append((start + offset, line))
    return out


def _name(path):
    return str(path.relative_to(ROOT))


WITH_PYTHON = [p for p in DOCS if python_blocks(p)]
WITH_SHELL = [p for p in DOCS if shell_commands(p)]


def test_the_docs_have_examples():
    assert ROOT / "README.md" in WITH_PYTHON and ROOT / "README.md" in WITH_SHELL
    assert len(WITH_PYTHON) >= 3, [_name(p) for p in WITH_PYTHON]


@pytest.mark.parametrize("path", WITH_PYTHON, ids=_name)
def test_python_examples_run(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # the examples read the recorded maps as a user in the repository would, from
    # results/; they run in a scratch directory that links those maps, read-only use
    (tmp_path / "results").mkdir()
    for recorded in (ROOT / "results").glob("*.nc"):
        (tmp_path / "results" / recorded.name).symlink_to(recorded)
    namespace = {"__name__": f"docs_{path.stem}"}
    runner = doctest.DocTestRunner(
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    parser = doctest.DocTestParser()
    boundaries = {}
    for start, text in python_blocks(path):
        where = f"{_name(path)}:{start}"
        shows_nan = False
        if text.lstrip().startswith(">>>"):
            test = parser.get_doctest(text, namespace, where, str(path), start - 1)
            report = io.StringIO()
            result = runner.run(test, out=report.write, clear_globs=False)
            assert result.failed == 0, f"doctest block at {where}:\n{report.getvalue()}"
            namespace.update(test.globs)       # DocTest works on a copy of the namespace
            shows_nan = any("nan" in example.want for example in test.examples)
        else:
            with contextlib.redirect_stdout(io.StringIO()):
                exec(compile(text, where, "exec"), namespace)
        for name, value in namespace.items():
            if isinstance(value, xr.Dataset) and \
                    value.attrs.get("kinkmap_format") == "kinkmap-boundary":
                # a NaN the docs print for the reader is one they show on purpose
                boundaries.setdefault(id(value), (f"{where}: {name}", value, shows_nan))
    for what, bnd, shown in boundaries.values():
        if not shown:
            _check_traced(what, bnd)


def _check_traced(what, bnd):
    """An example's boundary shows a boundary: a traced value at each of its points
    (the exact one; the EBM's may lie elsewhere), not NaN for a search range that
    misses it."""
    crit = bnd[f"{bnd.attrs.get('along', 'sigma1')}_critical"]
    missing = ~np.isfinite(np.asarray(crit.values, float))
    if missing.any():
        meanings = bnd.reason.attrs["flag_meanings"].split()
        reasons = sorted({meanings[int(c)] for c in np.asarray(bnd.reason.values)[missing]})
        raise AssertionError(f"{what}: {crit.name} is NaN at {int(missing.sum())} of "
                             f"{missing.size} points ({', '.join(reasons)})")


def _tiny(line):
    """(argv after ``kinkmap``, stdout redirect target or None) for a documented line:
    the comment dropped, ``--scale TINY_SCALE`` added to a whole scene's ``run`` or
    ``reproduce`` that gives no ``--scale`` of its own; every other line as written."""
    tokens = shlex.split(line, comments=True)[1:]
    target = None
    if ">" in tokens:
        i = tokens.index(">")
        tokens, target = tokens[:i], tokens[i + 1]
    command = tokens[0] if tokens else ""
    if command in SCALED and "--scale" not in tokens:
        tokens += ["--scale", TINY_SCALE]
    return tokens, target


def run_cli(argv):
    """``kinkmap.cli.main(argv)`` in this process: (exit status, stdout, stderr)."""
    from kinkmap.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:        # argparse's own exit, if main lets it through
            status = exc.code
    return status, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("path", WITH_SHELL, ids=_name)
def test_shell_examples_run(path, tmp_path, monkeypatch):
    # in-process (the entry point `python -m kinkmap` itself is tested in test_cli.py)
    monkeypatch.chdir(tmp_path)
    for number, line in shell_commands(path):
        argv, target = _tiny(line)
        status, out, err = run_cli(argv)
        assert status == 0, f"{_name(path)}:{number}: {line}\n-> {argv}: exit {status}\n{err}"
        if target is not None:
            (tmp_path / target).write_text(out)


def _named_commands():
    names = set()
    for path in DOCS:
        if path.name == "bad_input.md":      # names a command that does not exist, on purpose
            continue
        text = path.read_text()
        names |= set(re.findall(r"`kinkmap ([a-z]+)\b", text))
        names |= {line.split()[1] for _, line in shell_commands(path)}
    return sorted(names)


@pytest.mark.parametrize("command", _named_commands())
def test_named_commands_have_help(command):
    status, out, _ = run_cli([command, "--help"])
    assert status == 0 and f"kinkmap {command}" in out, command


def copied_sections(path):
    """(results file, copied lines) for each ``<!-- from results/FILE -->`` in path."""
    out, source, lines, fenced = [], None, [], False
    for line in path.read_text().splitlines():
        marker = re.match(r"^<!-- from (results/[\w./-]+) -->$", line.strip())
        if marker:
            source, lines, fenced = marker.group(1), [], False
            continue
        if source is None:
            continue
        if line.startswith("```"):
            if fenced:
                out.append((source, lines))
                source = None
            fenced = True
            continue
        if fenced or line.startswith("|"):
            lines.append(line)
        elif lines:                      # the end of a table
            out.append((source, lines))
            source = None
    if source is not None and lines:
        out.append((source, lines))
    return out


def test_copied_tables_are_the_results():
    sections = copied_sections(ROOT / "docs" / "benchmarks.md")
    assert len(sections) >= 5
    for source, lines in sections:
        recorded = set((ROOT / source).read_text().splitlines())
        assert lines, source
        missing = [line for line in lines if line not in recorded]
        assert not missing, f"not in {source}: {missing[:3]}"


def _readme_section(title):
    text = (ROOT / "README.md").read_text()
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def test_readme_speed_figures_are_the_benchmark_summary():
    summary = (ROOT / "results" / "benchmark_summary.md").read_text()
    table = [line for line in _readme_section("Speed and accuracy").splitlines()
             if line.startswith("| ") and not line.startswith("| what")]
    assert len(table) >= 5
    for line in table:
        measured = line.split("|")[2]
        # every figure with 3 or more digits (timings, rates, errors) is the summary's
        for figure in re.findall(r"\d[\d,.]*\d(?:e[+-]?\d+)?x?", measured):
            if sum(ch.isdigit() for ch in figure) >= 3:
                assert figure in summary, (figure, line)


def test_readme_findings_are_what_the_recorded_maps_show():
    import kinkmap
    found = _readme_section("What the engine found")
    ds = kinkmap.open_map(ROOT / "results" / "sigma1_D.nc")
    assert ds.sizes == {"sigma1": 300, "D": 300} and "300 x 300" in found
    status = ds.ebm_status_ebm.attrs["flag_meanings"].split()
    valid = (ds.ebm_status_ebm == status.index("valid")).values
    err = np.abs(ds.omega_rel_error_ebm.values[valid])
    ebm, exact = ds.kink_ebm.values, ds.kink_exact.values
    claims = {
        f"valid on {valid.mean():.1%}": "valid on 50.5%",
        f"{err.min():.1%} to {err.max():.0%}": "2.4% to 155%",
        f"median {np.median(err):.1%}": "median 2.9%",
        f"wrong on {(ebm != exact).mean():.1%}": "wrong on 17.8%",
        f"{(ebm & ~exact).mean():.1%} false kinks": "17.4% false kinks",
        f"{(exact & ~ebm).mean():.1%} missed": "0.4% missed",
    }
    text = re.sub(r"\s+", " ", found).replace(" %", "%")
    for computed, quoted in claims.items():
        assert computed == quoted, f"the recorded map gives {computed!r}, not {quoted!r}"
        assert quoted in text, f"the README no longer says {quoted!r}"

    # the direction of the concentration effect, from the two salt scenes' maps
    for name, rises in (("seawater_eta_D", True), ("surfactant_eta_D", False)):
        scene = kinkmap.open_map(ROOT / "results" / f"{name}.nc")
        kink = scene.kink_exact.transpose("eta", "D").values.astype(np.int8)
        assert np.all(np.diff(kink, axis=0) >= 0) if rises else \
            np.all(np.diff(kink, axis=0) <= 0), name
        assert kink.any() and not kink.all(), name
        assert f"results/phase_{name}.png" in found
    assert "*below* a critical concentration" in text and "*above* one" in text

    # realistic DNA against the boundary at c = 0.01
    from scipy.optimize import brentq
    ps = kinkmap.PhysicalScene(radius="1 nm", persistence_length="50 nm", temperature=298.15)
    D = np.linspace(0.01, 0.99, 99)
    top = float(kinkmap.boundary(D, c=0.01).sigma1_critical.max())
    water = ps.sigma1("72 mN/m")
    c_star = [brentq(lambda c: float(kinkmap.boundary(d, c=c).sigma1_critical)
                     - ps.sigma1("71.97 mN/m"), -10, 0.01, xtol=1e-4) for d in (0.1, 0.9)]
    claims = {
        f"sigma1 = {ps.sigma1(1.0):.3g} sigma[N/m]": "sigma1 = 4.86 sigma[N/m]",
        f"sigma1 = {water:.2f}, {water / top:.1f} times": "sigma1 = 0.35, 7.3 times",
        f"below about {ps.tension(top) * 1e3:.0f} mN/m": "below about 10 mN/m",
        f"c between {c_star[0]:.1f} and {c_star[1]:.1f}": "c between -1.1 and -3.1",
    }
    for computed, quoted in claims.items():
        assert computed == quoted, f"the engine gives {computed!r}, not {quoted!r}"
        assert quoted in text, f"the README no longer says {quoted!r}"


def _anchors(path):
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    for line in path.read_text().splitlines():
        heading = re.match(r"^#+\s+(.*)$", line)
        if heading:
            text = re.sub(r"[^\w\- ]", "", heading.group(1).strip().lower())
            out.add(text.replace(" ", "-"))
    return out


@pytest.mark.parametrize("path", DOCS, ids=_name)
def test_links_lead_somewhere(path):
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"^[a-z]+://", target):
            continue
        file, _, anchor = target.partition("#")
        dest = (path.parent / file).resolve() if file else path
        assert dest.exists(), f"{_name(path)}: {target}"
        if anchor:
            assert anchor in _anchors(dest), f"{_name(path)}: {target}"
