"""``report.html`` of the study: written beside ``report.md`` with each arm's 3-D view under its heading, and,
like ``report.md``, replaced only while it is mjws's own and unedited."""

from __future__ import annotations

import pytest

from mjws.cli import main
from mjws.study import runner as study
from mjws.viewer.html import html_is_ours

SPEC = ('name = "arm"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'
        + '[[joint]]\ntype = "revolute"\na = 0.3\nd = 0.1\nalpha = 0.5\nlimits = [-2, 2]\n' * 2)  # fmt: skip
SMALL = {"samples": 20_000, "check_samples": 100, "render_size": 64, "animation": False, "dexterity": False}


@pytest.mark.slow  # ~20 s: a small study, then one refused
def test_the_study_writes_report_html_and_keeps_a_foreign_one(tmp_path, write_spec, capsys) -> None:
    spec = write_spec(SPEC, "arm.toml")
    out = tmp_path / "out"
    study.run_study([spec], out_dir=out, **SMALL)
    page = (out / "report.html").read_text(encoding="utf-8")
    assert html_is_ours(out / "report.html")
    assert page.index("<h2>arm</h2>") < page.index("3-D view: arm") < page.index('id="mjws-scene-0-json"')
    (out / "report.html").write_text(page.replace("mjws workspace study", "my notes"), encoding="utf-8")
    capsys.readouterr()  # the first run's warnings (a 2-joint arm has no solid envelope)
    argv = ["study", str(spec), "--out", str(out), "--samples", "20000"]
    assert main(argv) == 2  # an edited page is the user's: refused before any work
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "report.html: was not written by mjws (or was edited since)" in err
    assert "my notes" in (out / "report.html").read_text(encoding="utf-8")
