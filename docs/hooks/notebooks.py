"""mkdocs hook: publish the teaching notebooks with the site, rendered as pages.

Each ``notebooks/<name>.ipynb`` of the repository becomes

* the page ``notebooks/<name>.md``: its Markdown cells as they are, its code cells as Python
  blocks, and the outputs stored in the notebook (text, HTML tables, PNG figures) below each cell;
* the figures ``notebooks/<name>/cell<k>_<j>.png``, and the ``.ipynb`` itself, for download.

A tutorial page links to the rendered page as ``../notebooks/<name>.md``, and
``mkdocs build --strict`` checks that the link resolves. tests/test_notebooks.py runs the
notebooks, so the outputs shown are the ones the committed code gives.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from mkdocs.structure.files import File

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def _text(value) -> str:
    return "".join(value) if isinstance(value, list) else str(value)


def _fence(text: str, lang: str = "") -> str:
    ticks = "````" if "```" in text else "```"
    return f"{ticks}{lang}\n{text.rstrip()}\n{ticks}"


def render(nb: dict, stem: str) -> tuple[str, dict[str, bytes]]:
    """The Markdown page of a notebook and its figures (relative name -> PNG bytes)."""
    parts = [f"[Download the notebook]({stem}.ipynb) (run it with Jupyter; it reads only bundled data).", ""]
    images: dict[str, bytes] = {}
    for k, cell in enumerate(nb.get("cells", [])):
        source = _text(cell.get("source", ""))
        if cell.get("cell_type") == "markdown":
            parts.append(source)
        elif cell.get("cell_type") == "code" and source.strip():
            parts.append(_fence(source, "python"))
            for j, out in enumerate(cell.get("outputs", [])):
                parts.append(_output(out, stem, k, j, images))
        parts.append("")
    return "\n".join(p for p in parts if p is not None) + "\n", images


def _output(out: dict, stem: str, k: int, j: int, images: dict) -> str | None:
    kind = out.get("output_type")
    if kind == "stream":
        return _fence(_text(out.get("text", "")), "text")
    if kind == "error":
        return _fence("\n".join(out.get("traceback", [])), "text")
    data = out.get("data", {})
    if "image/png" in data:
        name = f"{stem}/cell{k}_{j}.png"
        images[name] = base64.b64decode(_text(data["image/png"]))
        return f"![output of cell {k + 1}]({name})"
    if "text/html" in data:
        return '<div class="notebook-output" markdown="0">\n' + _text(data["text/html"]).strip() + "\n</div>"
    if "text/plain" in data:
        return _fence(html.unescape(_text(data["text/plain"])), "text")
    return None


def on_files(files, config):
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        stem = path.stem
        page, images = render(json.loads(path.read_text(encoding="utf-8")), stem)
        files.append(File.generated(config, f"notebooks/{stem}.md", content=page))
        files.append(File.generated(config, f"notebooks/{path.name}", abs_src_path=str(path)))
        for name, data in images.items():
            files.append(File.generated(config, f"notebooks/{name}", content=data))
    return files
