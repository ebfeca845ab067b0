"""Copy each tutorial's key figure out of its executed notebook into docs/img/.

The notebooks are committed with their outputs, so the figures in the docs are exactly the ones
the notebooks drew. Run after re-executing a notebook:

    python docs/make_tutorial_figures.py
"""

import base64
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]

# notebook -> (a string in the source of the cell that draws the figure, output file)
FIGURES = {
    "01_ar_models_and_order_selection.ipynb": ("plot.plot_criteria(", "tutorial_01_aic.png"),
    "02_state_space_and_kalman.ipynb": ("Predicting through a 0.5 s occlusion", "tutorial_02_gap.png"),
    "03_occlusion_prediction_walking.ipynb": ("RMSE of the hidden arm", "tutorial_03_benchmark.png"),
}


def figure(notebook: Path, marker: str) -> bytes:
    nb = nbformat.read(notebook, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code" and marker in cell.source:
            for out in cell.get("outputs", []):
                if "image/png" in out.get("data", {}):
                    return base64.b64decode(out["data"]["image/png"])
    raise SystemExit(f"{notebook.name}: no figure in a cell containing {marker!r}; execute the notebook first")


def main() -> None:
    for name, (marker, target) in FIGURES.items():
        png = figure(ROOT / "notebooks" / name, marker)
        (ROOT / "docs" / "img" / target).write_bytes(png)
        print(f"docs/img/{target} <- notebooks/{name}")


if __name__ == "__main__":
    main()
