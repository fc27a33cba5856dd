"""`modal-tbi check`: the JSON contract, the self-contained HTML report, exit codes (issue 9).

The report is parsed here with the standard library's HTML parser: it must be well formed
(every opened element closed), reference nothing outside itself (no http(s) source or link,
no script), embed its figures as PNG data URIs that decode to PNG files, and hold the checks
table with every check of the JSON.  A real browser renders it in a slow test (Chromium,
headless), which also screenshots it."""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
from html.parser import HTMLParser

import pytest

from modal_tbi.cli import main

ARGS = ("check", "erri-d214-10m", "--line-speed", "160", "--speed-step", "8")
ARGS += ("--load-models", "HSLM-A")


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


class _Page(HTMLParser):
    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.images, self.external, self.tables, self.text = [], [], [], 0, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("src", "href"):
            if key in a and not a[key].startswith("data:"):
                self.external.append(a[key])
        if tag == "script":
            self.external.append("<script>")
        if tag == "img":
            self.images.append(a.get("src", ""))
        self.tables += tag == "table"
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1:]}>"
        self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    path = tmp_path_factory.mktemp("check") / "r.html"
    rc = main([*ARGS, "--report", str(path), "--out", str(path.with_suffix(".json"))])
    assert rc == 0
    return path


def test_report_is_self_contained_and_complete(report):
    page = _Page()
    page.feed(report.read_text(encoding="utf-8"))
    page.close()
    assert page.stack == [] and page.external == []
    assert len(page.images) == 2
    for src in page.images:
        head, data = src.split(",", 1)
        assert head == "data:image/png;base64"
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads(report.with_suffix(".json").read_text())
    text = " ".join(page.text)
    for c in doc["checks"]:
        assert c["check"] in text
    for line in doc["decision"]:
        assert line in text
    assert doc["command"] in text and doc["version"] in text
    assert page.tables >= 5  # inputs, summary, checks, cases, modes


def test_json_on_stdout_and_existing_files(capsys, report):
    rc, out, _ = run(capsys, *ARGS, "--json")
    doc = json.loads(out)
    assert rc == 0 and doc["command"] == "modal-tbi " + " ".join(
        [*ARGS[:-2], "--load-models", "HSLM-A", "--json"]
    )
    assert doc["passed"] is False  # the light ERRI beam: 3.5 m/s^2 is exceeded
    rc, _, err = run(capsys, *ARGS, "--report", str(report))
    assert rc == 2 and "--report" in err and "--force" in err


@pytest.mark.parametrize(
    "extra, flag",
    [
        (("--mass-factors", "0,1"), "--mass-factors"),
        (("--report", "r.pdf"), "--report"),
        (("--tbi", "XX"), "tbi"),
        (("--track", "x"), "unrecognized"),
    ],
)
def test_bad_flags_exit_2_with_one_line(capsys, extra, flag):
    rc, _, err = run(capsys, *ARGS, *extra)
    assert rc == 2 and flag in err and len(err.strip().splitlines()) == 1


def test_bad_line_speed(capsys):
    rc, _, err = run(capsys, "check", "erri-d214-10m", "--line-speed", "-5")
    assert rc == 2 and "--line-speed" in err


@pytest.mark.slow
def test_report_renders_in_headless_chromium(report, tmp_path):
    """Chromium (Debian package) prints the page to a PDF and a screenshot without error."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("Chromium not installed (apt-get install chromium)")
    shot = tmp_path / "shot.png"
    p = subprocess.run(
        [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            f"--screenshot={shot}",
            "--window-size=1200,3000",
            report.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert shot.stat().st_size > 10_000
