"""mkdocs hook: publish the teaching notebooks with the site, so that the tutorials link to them.

Each ``notebooks/*.ipynb`` of the repository becomes the site file ``notebooks/<name>.ipynb``;
a tutorial page links to it as ``../notebooks/<name>.ipynb`` and ``mkdocs build --strict``
checks that the link resolves.
"""

from pathlib import Path

from mkdocs.structure.files import File

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def on_files(files, config):
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        files.append(File.generated(config, f"notebooks/{path.name}", abs_src_path=str(path)))
    return files
