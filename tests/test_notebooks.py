"""Every notebook in notebooks/ runs from a clean kernel without error (nbclient).

Each notebook is copied into a temporary directory and executed there (working directory = that
directory), so nothing is written into the repository; the committed notebooks carry no outputs
(checked here too, so that the repo stays small and diffs stay clean). Timeout 120 s per notebook.
"""

import os
import shutil
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
TIMEOUT_S = 120
EXPECTED = ("01_kinematics_and_urdf", "02_model_validation", "03_extended_models_and_c", "04_paper_experiments",
            "05_friction_identification", "06_discrepancy_workflow", "07_ambiguity")


def test_all_notebooks_present():
    names = [nb.stem for nb in NOTEBOOKS]
    missing = [n for n in EXPECTED if n not in names]
    assert not missing, f"notebooks missing from {NOTEBOOK_DIR}: {missing}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[nb.stem for nb in NOTEBOOKS])
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert not dirty, f"{path.name}: cells {dirty} hold outputs; commit notebooks without outputs"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[nb.stem for nb in NOTEBOOKS])
def test_notebook_executes(path, tmp_path):
    before = sorted(os.listdir(NOTEBOOK_DIR))
    work = tmp_path / path.name
    shutil.copy(path, work)
    nb = nbformat.read(work, as_version=4)
    env_backup = os.environ.get("MPLBACKEND")
    os.environ.pop("MPLBACKEND", None)  # the kernel's inline backend, not the test session's Agg
    try:
        client = nbclient.NotebookClient(nb, timeout=TIMEOUT_S, kernel_name="python3",
                                         resources={"metadata": {"path": str(tmp_path)}})
        try:
            client.execute()
        except nbclient.exceptions.CellExecutionError as exc:
            pytest.fail(f"{path.name}: a cell raised:\n{exc}")
        except nbclient.exceptions.CellTimeoutError as exc:
            pytest.fail(f"{path.name}: a cell ran longer than {TIMEOUT_S} s:\n{exc}")
    finally:
        if env_backup is not None:
            os.environ["MPLBACKEND"] = env_backup
    assert sorted(os.listdir(NOTEBOOK_DIR)) == before, f"{path.name}: executing it wrote into {NOTEBOOK_DIR}"
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors, f"{path.name}: error outputs {[e.ename for e in errors]}"
    n_images = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert n_images >= 1, f"{path.name}: no plot was shown"
