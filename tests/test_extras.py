"""Optional dependencies: a command whose extra is not installed says which one brings it."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from blocksim import cli

SKELETON = str(Path(__file__).resolve().parents[1] / "diagrams" / "skeleton.yaml")


@pytest.fixture
def without(monkeypatch):
    def hide(*names):
        real = importlib.util.find_spec
        monkeypatch.setattr(importlib.util, "find_spec",
                            lambda name, *a, **k: None if name in names else real(name, *a, **k))
    return hide


def test_a_sweep_without_the_study_extra_is_one_line_naming_it(without, tmp_path, capsys):
    without("pyarrow")
    code = cli.main(["sweep", SKELETON, "--grid", "f=1,2", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.strip().splitlines() == [
        "error: a study (its runs.parquet table) needs pyarrow, which this installation "
        "lacks: pip install 'blocksim[study]'"]
    assert not (tmp_path / "s").exists()


def test_a_dask_backend_without_the_cluster_extra_names_it(without, tmp_path, capsys):
    without("distributed")
    code = cli.main(["sweep", SKELETON, "--grid", "f=1,2", "--dask-local", "1",
                     "--out", str(tmp_path / "s")])
    assert code == 2
    assert "pip install 'blocksim[cluster]'" in capsys.readouterr().err


def test_plot_sweep_without_pandas_names_the_extra(without, tmp_path, capsys):
    without("pandas")
    assert cli.main(["plot-sweep", str(tmp_path)]) == 2
    assert "pip install 'blocksim[study]'" in capsys.readouterr().err
