"""plots.finish_figure: the one way a figure function ends (layout, saved under exactly the name given, closed)."""
import pytest

from parallel_dyn.errors import InputError
from parallel_dyn.plots import finish_figure, pyplot


def _figure():
    fig, ax = pyplot().subplots(figsize=(2, 2), dpi=50)
    ax.plot([0, 1], [0, 1])
    return fig


def test_finish_figure_saves_exactly_there_and_closes(tmp_path):
    plt = pyplot()
    fig = _figure()
    path = tmp_path / "new" / "deeper" / "plot"  # no suffix: PNG, and no .png appended
    assert finish_figure(fig, path) == path
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in path.parent.iterdir()) == ["plot"]
    assert fig.number not in plt.get_fignums()
    svg = finish_figure(_figure(), tmp_path / "f.svg")
    assert svg.read_text().lstrip().startswith("<?xml")


def test_finish_figure_refuses_a_folder_and_still_closes(tmp_path):
    plt = pyplot()
    fig = _figure()
    with pytest.raises(InputError, match="is a folder"):
        finish_figure(fig, tmp_path)
    assert fig.number not in plt.get_fignums()
    assert list(tmp_path.iterdir()) == []
