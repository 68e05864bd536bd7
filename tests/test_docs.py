"""The documentation: every ``python`` block of the user guide runs, and the docs stand alone."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = sorted((ROOT / "docs" / "guide").glob("*.md"))
#: Files outside the repository that its docs, code and comments must not point to: the
#: developers' design notes, by name or by their folder, and this machine's work tree.
OUTSIDE = re.compile(r"DESIGN\.md|MATH\.md|STYLE\.md|(?<![\w/.])shared/|/work/")


def python_blocks(text: str) -> list[str]:
    """The ``python`` fenced blocks of a Markdown page, in order."""
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_guide_has_pages_with_examples():
    names = {page.stem for page in GUIDE}
    assert {"frames", "interpolation", "sweeps", "tolerances", "errors", "cookbook"} <= names
    assert all(python_blocks(page.read_text()) for page in GUIDE if page.stem != "index")


@pytest.mark.parametrize("page", [p for p in GUIDE if p.stem != "index"], ids=lambda p: p.stem)
def test_guide_page_examples_run(page, tmp_path):
    # One fresh interpreter per page, the page's blocks in order in one namespace, run in an
    # empty directory (the examples write their files there).
    code = "\n".join(python_blocks(page.read_text()))
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, f"{page.name}:\n{run.stderr[-4000:]}"


def test_guide_images_exist():
    # A path starting with "/" is relative to the docs' source directory (as Sphinx reads it).
    for page in GUIDE:
        for image in re.findall(r"!\[[^]]*\]\(([^)]+)\)", page.read_text()):
            base = ROOT / "docs" if image.startswith("/") else page.parent
            assert (base / image.lstrip("/")).resolve().is_file(), f"{page.name}: {image}"


def tracked_text_files() -> list[Path]:
    listed = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    if listed.returncode != 0:  # not a git checkout (e.g. an sdist): every text file there
        files = [p for p in ROOT.rglob("*") if p.is_file() and ".venv" not in p.parts]
    else:
        files = [ROOT / line for line in listed.stdout.splitlines()]
    return [p for p in files if p.suffix in {".py", ".md", ".rst", ".toml", ".txt", ""}]


def test_the_repository_points_nowhere_outside_itself():
    offenders = []
    for path in tracked_text_files():
        if path == Path(__file__).resolve() or not path.is_file():
            continue
        text = path.read_text(errors="replace")
        offenders += [f"{path.relative_to(ROOT)}: {m.group()}" for m in OUTSIDE.finditer(text)]
    assert not offenders, offenders


def test_markdown_links_stay_inside_the_repository():
    for path in [*ROOT.glob("*.md"), *ROOT.glob("docs/**/*.md"), *ROOT.glob("gallery/*.md")]:
        if "_build" in path.parts or "api" in path.relative_to(ROOT).parts[:2]:
            continue
        for target in re.findall(r"\]\(([^)#]+)", path.read_text()):
            if re.match(r"[a-z]+:", target):
                continue  # an address (none point outside by file path)
            docs_root = path.is_relative_to(ROOT / "docs") and target.startswith("/")
            base = ROOT / "docs" if docs_root else path.parent
            resolved = (base / target.lstrip("/")).resolve()
            assert resolved.is_relative_to(ROOT), f"{path.name}: {target}"
            assert resolved.exists(), f"{path.name}: {target} does not exist"
