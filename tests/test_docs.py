"""The README and docs/ stay true: links resolve, the front page stays short, and every
documented command line is one the CLI accepts."""

import re
import shlex
from pathlib import Path

import pytest

from convexdecomp.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def command_lines(page: Path, *, runnable: bool = False) -> list[str]:
    """`convexdecomp ...` lines inside the page's code blocks, without placeholders; with
    `runnable`, also without those marked ``# needs: ...`` (a cluster to talk to)."""
    lines, inside = [], False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            inside = not inside
            continue
        if runnable and "# needs:" in line:
            continue
        line = line.split(" # ")[0].strip()
        command = re.match(r"convexdecomp (decompose|path|figures|view|batch|robot) ", line)
        if inside and command and not re.search(r"[\[\]]|\.\.\.", line):
            lines.append(line)
    return lines


def test_front_page_is_short_and_links_to_the_docs():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.encode()) <= 12_000
    for page in ("usage.md", "3d.md", "batch.md", "formats.md", "benchmarks.md", "design.md",
                 "limitations.md", "api.md"):
        assert f"docs/{page}" in readme


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_relative_links_resolve(page):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
        if not target.startswith(("http://", "https://")):
            assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_documented_commands_parse():
    parser = build_parser()
    commands = [c for page in PAGES for c in command_lines(page)]
    assert len(commands) >= 8
    for command in commands:
        try:
            parser.parse_args(shlex.split(command)[1:])
        except SystemExit:
            pytest.fail(f"the CLI refuses a documented command: {command}")


def test_documented_commands_run_from_a_fresh_clone(tmp_path, monkeypatch, capsys):
    """Each command, run where a user who cloned the repository stands (its files beside
    them, nothing else), succeeds: exit status 0."""
    from convexdecomp.cli import main

    (tmp_path / "src").symlink_to(ROOT / "src")
    monkeypatch.chdir(tmp_path)
    commands = [c for page in PAGES for c in command_lines(page, runnable=True)]
    assert len(commands) >= 10
    for command in commands:
        argv = shlex.split(command)[1:] + ["--force"]  # every command has --force
        if argv[0] == "view":
            argv.append("--no-open")
        assert main(argv) == 0, (command, capsys.readouterr().err[-500:])
