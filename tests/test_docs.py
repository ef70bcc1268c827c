"""The docs: code excerpts match the shipped sources, images and scenes they name exist, and
each tutorial page ends with how to reproduce its figures."""

import re
from pathlib import Path

import pytest

from clshade import excerpts
from clshade.apps import docs
from clshade.apps.figures import FIGURES

ROOT = Path(__file__).resolve().parent.parent
PAGES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
TUTORIALS = ["pipeline.md", "phong.md", "shadows.md", "motion-blur.md", "assets.md"]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_excerpts_match_their_sources(page):
    _, stale = excerpts.refresh(page.read_text())
    assert not stale, f"stale excerpts (python -m clshade.excerpts {page.name}): {stale}"


def test_the_pipeline_page_opens_with_the_plan_run():
    text = (ROOT / "docs" / "pipeline.md").read_text()
    _, stale = docs.refresh(text)
    assert "<!-- plan: scenes/motion.toml -->" in text
    assert not stale, f"stale plan blocks (python -m clshade.apps.docs docs/pipeline.md): {stale}"
    assert "```mermaid" in text and "shadow[0]" in text and "blur" in text


def test_a_changed_source_is_caught():
    body = excerpts.excerpt("kernels/vertex.cl", "vertex-transform")
    page = f"<!-- excerpt: kernels/vertex.cl vertex-transform -->\n```c\n{body}```\n"
    assert excerpts.refresh(page)[1] == []
    edited = page.replace("mat4_mul(x.modelview, p)", "mat4_mul(x.normal, p)")
    new, stale = excerpts.refresh(edited)
    assert stale == ["kernels/vertex.cl vertex-transform"] and new == page
    with pytest.raises(excerpts.ExcerptError):
        excerpts.excerpt("kernels/vertex.cl", "no-such-excerpt")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_images_and_scenes_named_exist(page):
    text = page.read_text()
    for img in re.findall(r"\]\((?:docs/)?(images/[\w.-]+\.png)\)", text):
        assert (ROOT / "docs" / img).is_file(), img
    for scene in re.findall(r"scenes/([\w-]+\.toml)", text):
        assert (ROOT / "scenes" / scene).is_file(), scene


@pytest.mark.parametrize("name", TUTORIALS)
def test_tutorial_pages_end_with_how_to_reproduce(name):
    text = (ROOT / "docs" / name).read_text().strip()
    last = text.split("\n\n")[-1]
    assert last.startswith("Reproduce:"), last[:80]
    for fig in re.findall(r"--only ([\w\s-]+?)(?:`|\()", last):
        for n in fig.split():
            assert n in FIGURES, n


def test_every_figure_is_shown_in_the_docs():
    shown = " ".join((ROOT / "docs" / p).read_text() for p in TUTORIALS + ["benchmarks.md"])
    for name in FIGURES:
        if name == "accuracy-vs-time":
            continue  # drawn from results: benchmarks.md shows the same curves
        assert f"images/{name}.png" in shown, name
