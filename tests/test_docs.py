"""The documentation as a user meets it in a fresh clone: the README short, every relative link
resolving (files and the headings they point at), evidence inside the repository, and the
case-format page what the case schema declares."""
import re
from pathlib import Path

import pytest

from tsph.case.format import render

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)|!\[[^\]]*\]\(([^)\s]+)\)")
HASH = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]|\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def _prose(page: Path) -> str:
    """The page without its code blocks (they hold commands, not links or headings)."""
    return re.sub(r"```.*?```", "", page.read_text(), flags=re.S)


def _anchors(page: Path) -> set[str]:
    return {_slug(m) for m in re.findall(r"^#+\s+(.*)$", _prose(page), flags=re.M)}


def _links(page: Path):
    for m in LINK.finditer(_prose(page)):
        yield m.group(1) or m.group(2)


def test_the_readme_is_short():
    assert (ROOT / "README.md").stat().st_size <= 10 * 1024


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    broken = []
    for target in _links(page):
        if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if ROOT not in dest.parents and dest != ROOT:
            broken.append(target + " (outside the repository)")
        elif not dest.exists() or (anchor and dest.suffix == ".md" and anchor not in _anchors(dest)):
            broken.append(target)
    assert not broken, broken


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_evidence_lives_in_the_repository(page):
    """No commit hashes and no untracked run folders as evidence (renders/ is a run's output
    folder: commands may name it, links may not), nothing outside the repository."""
    text = page.read_text()
    assert not HASH.findall(text), HASH.findall(text)
    assert not [t for t in _links(page) if t.startswith("renders/") or "/renders/" in t]
    assert "../shared" not in text and "PAPER.md" not in text


def test_the_case_format_page_is_current():
    page = ROOT / "docs" / "case-format.md"
    assert page.read_text() == render(), "docs/case-format.md is stale: python -m tsph.case.format > docs/case-format.md"


def test_every_committed_study_plan_loads():
    """The study plans under docs/ (tsph study) name cases and fields that exist, so each one
    still re-makes its results."""
    from tsph.studies.plan import read_plan

    plans = [p for p in (ROOT / "docs").rglob("*.toml") if "[[sweep]]" in p.read_text()]
    assert len(plans) >= 4
    for path in plans:
        assert read_plan(path).sweeps, path
