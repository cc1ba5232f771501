"""The documentation site builds with ``mkdocs build --strict``: every page, link, anchor, image
and API reference (``::: module`` and ``[name][jaxpic.x.y]``) resolves, and the notebooks render
with their committed outputs (mkdocs-jupyter does not execute them). The README stays a short
front page that links only to files inside the repository."""

import json
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).parent.parent


def test_mkdocs_build_strict(tmp_path):
    site = tmp_path / "site"
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
                          "-d", str(site)], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert run.returncode == 0, f"mkdocs build --strict failed:\n{run.stdout}\n{run.stderr}"
    # API pages generated from the docstrings, and the notebooks as pages with their figures
    assert "jaxpic.schemes.adiabatic.Adiabatic" in (site / "api/schemes/index.html").read_text()
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        figures = json.loads(nb.read_text()).get("cells", [])
        figures = sum("image/png" in out.get("data", {}) for cell in figures for out in cell.get("outputs", []))
        page = (site / "notebooks" / nb.stem / "index.html").read_text()
        assert figures > 0, f"{nb.name} is committed without the figures of an executed run"
        assert page.count("data:image/png;base64") >= figures, f"{nb.name} renders without its figures"


def test_readme_is_short_and_links_inside_the_repository():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    for target in re.findall(r"\]\(([^)\s#]+)", text):
        if "://" in target:
            continue
        path = (ROOT / target).resolve()
        assert path.is_relative_to(ROOT.resolve()) and path.exists(), f"README links {target!r}"
