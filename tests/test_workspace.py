"""parallel_dyn.workspace on a robot without closed forms (the general-solver path)."""
import json

import numpy as np

from parallel_dyn import workspace as W
from parallel_dyn.cli import main


def test_general_solver_path_on_the_fourbar(capsys):
    """The four-bar's task is its rocker angle: the reachable set is an interval, whose length the grid
    measures to within a cell and whose ends are where the general IK stops closing."""
    assert main(["workspace", "fourbar", "--resolution", "9", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["volume_m3"] is None and out["method"] == "general IK solver"
    lo, hi = out["box"][out["measure"]["axes"][0]]
    cell = (hi - lo) / 9
    assert 0 < out["measure"]["value"] <= hi - lo
    reach = W.Reachability("fourbar")
    ends = out["slices"][0]["extent"][out["measure"]["axes"][0]]
    ok, _ = reach(np.array([[ends[0]], [ends[1]], [ends[0] - 1.5 * cell], [ends[1] + 1.5 * cell]]))
    assert ok.tolist() == [True, True, False, False]
