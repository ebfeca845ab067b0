"""The docs hook renders every teaching notebook as a page, and the tutorials link to those pages."""

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("mkdocs")


def _hook():
    spec = importlib.util.spec_from_file_location("notebooks_hook", ROOT / "docs" / "hooks" / "notebooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.stem)
def test_each_notebook_renders_with_its_cells_and_outputs(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    page, images = _hook().render(nb, path.stem)
    codes = [c for c in nb["cells"] if c["cell_type"] == "code" and "".join(c["source"]).strip()]
    assert page.count("```python") == len(codes)
    pngs = sum("image/png" in o.get("data", {}) for c in codes for o in c.get("outputs", []))
    assert len(images) == pngs and all(data.startswith(b"\x89PNG") for data in images.values())
    for name in images:
        assert f"]({name})" in page
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            assert "".join(cell["source"]).strip().splitlines()[0] in page
    assert f"]({path.stem}.ipynb)" in page  # the source stays downloadable


def test_tutorials_link_to_the_rendered_pages_and_index_counts_them():
    tutorials = sorted((ROOT / "docs" / "tutorials").glob("*.md"))
    notebooks = {p.stem for p in (ROOT / "notebooks").glob("*.ipynb")}
    linked = set()
    for page in tutorials:
        linked |= set(re.findall(r"\(\.\./notebooks/([^)]+)\.md\)", page.read_text()))
    assert linked == notebooks
    index = (ROOT / "docs" / "index.md").read_text()
    words = {3: "three", 4: "four", 5: "five", 6: "six"}
    assert f"{words[len(tutorials)]} tutorials" in index
    assert all(f"(tutorials/{p.name})" in index for p in tutorials)
