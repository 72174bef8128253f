"""The documentation's code runs: every ```python block of docs/tutorials/*.md and README.md.

The blocks of one page run in order in one fresh namespace (a page is one script, split by its
prose); a block that raises, or an ``assert`` inside it that fails, fails the page's test.
Output is captured by pytest; the examples' own asserts check their numbers against closed
forms and references.
"""

from __future__ import annotations

import linecache
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = [*sorted((ROOT / "docs" / "tutorials").glob("*.md")), ROOT / "README.md"]
BLOCK = re.compile(r"^```python[^\n]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[str]:
    """The bodies of the page's fenced ```python blocks, in order."""
    return [m.group(1) for m in BLOCK.finditer(text)]


def test_the_block_pattern_finds_fenced_python_only() -> None:
    text = "x\n```python\na = 1\n```\n```sh\nmake\n```\n```python\nb = 2\n\nc = 3\n```\n"
    assert python_blocks(text) == ["a = 1\n", "b = 2\n\nc = 3\n"]


def test_every_tutorial_has_code() -> None:
    names = {p.stem for p in PAGES if p.parent.name == "tutorials"}
    assert names >= {"algebra", "urdf_chain", "control", "tasks", "ik", "study", "report"}
    for page in PAGES:
        assert python_blocks(page.read_text(encoding="utf-8")), f"{page.name} has no python"


@pytest.mark.parametrize("page", PAGES, ids=[p.relative_to(ROOT).as_posix() for p in PAGES])
def test_page_examples_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # files the examples write land in a temporary folder
    namespace: dict[str, object] = {"__name__": f"docs_example_{page.stem}"}
    for index, block in enumerate(python_blocks(page.read_text(encoding="utf-8"))):
        name = f"{page.relative_to(ROOT)} [python block {index + 1}]"
        linecache.cache[name] = (len(block), None, block.splitlines(True), name)  # tracebacks
        code = compile(block, name, "exec")
        exec(code, namespace)
