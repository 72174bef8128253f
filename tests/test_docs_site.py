"""The documentation site: built here (strict) into a temporary folder, independent of
`make docs`; every public name of the documented modules has its entry on its API page, and
headless Chromium opens the home page and an API page from file:// without an error.
"""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from browser_probe import CHROMIUM, CHROMIUM_ARGS

ROOT = Path(__file__).parents[1]
# module -> its API page (mkdocs.yml's nav)
API_PAGES = {
    "cgactl": "api/cgactl.html",
    "cgactl.entities": "api/entities.html",
    "cgactl.control": "api/control.html",
    "cgactl.control.tasks": "api/tasks.html",
    "cgactl.ik": "api/ik.html",
}
LOCAL = ("file:", "data:", "blob:")


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The site built from this checkout with ``mkdocs build --strict``."""
    try:
        import mkdocs  # noqa: F401
    except ImportError as error:
        pytest.fail(f"mkdocs is missing ({error}): pip install -e '.[docs]'")
    out = tmp_path_factory.mktemp("site")
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        check=False,
    )
    assert build.returncode == 0, build.stderr[-4000:]
    return out


def test_every_public_name_has_its_entry(site: Path) -> None:
    for module_name, page in API_PAGES.items():
        module = importlib.import_module(module_name)
        text = (site / page).read_text(encoding="utf-8")
        anchors = set(re.findall(r'id="([^"]+)"', text))
        missing = [n for n in module.__all__ if f"{module_name}.{n}" not in anchors]
        assert missing == [], f"{page} lacks {missing}"
        # the docstrings' Sphinx roles became links or code, none is left raw
        assert re.findall(r":(?:class|func|mod|meth|attr):", text) == [], page


def test_the_sphinx_roles_link_to_their_entries(site: Path) -> None:
    text = (site / API_PAGES["cgactl.control"]).read_text(encoding="utf-8")
    # cgactl.control's docstring names :class:`DampedPinv` (resolved in its scope)
    assert 'href="#cgactl.control.DampedPinv"><code>DampedPinv</code></a>' in text


@pytest.mark.browser
def test_home_and_api_page_render_in_chromium(site: Path) -> None:
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} not found: install Debian's chromium package")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as error:
        pytest.fail(f"python playwright is missing ({error}); pip install playwright")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
        )
        try:
            page = browser.new_page()
            errors: list[str] = []
            requests: list[str] = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))

            page.goto((site / "index.html").as_uri(), wait_until="load")
            assert page.title() == "cgactl"
            assert page.locator("h1").first.inner_text().rstrip("¶") == "cgactl"
            assert page.locator("nav").get_by_text("API reference").count() > 0

            page.goto((site / API_PAGES["cgactl.ik"]).as_uri(), wait_until="load")
            assert page.title().startswith("cgactl.ik")
            heading = page.locator('[id="cgactl.ik.CgaIK"]')
            assert heading.is_visible()
            assert "CgaIK" in heading.inner_text()
            assert page.locator('[id="cgactl.ik.CgaIK.solve"]').count() == 1
            page.wait_for_timeout(300)  # late scripts (search) report too
        finally:
            browser.close()
    assert errors == []
    assert requests and [u for u in requests if not u.startswith(LOCAL)] == []
