"""The veloce-l1 reproduction: a short run exercises the whole pipeline and the book's qualitative claim."""
import json

import numpy as np

from parallel_dyn.cli import main
from parallel_dyn.cases.veloce.feedforward import book_feedforward
from parallel_dyn.nominal import ClosedChainModel, feedforward
from parallel_dyn import load, trajectories


def test_book_feedforward_equals_pinocchio_simplified_model():
    r = load("veloce")
    tr = trajectories.get("veloce", "pick-and-place")
    ref = trajectories.sample_actuated(r, r.create_data(), tr, np.linspace(0.1, 1.5, 15))
    np.testing.assert_allclose(book_feedforward(ref), feedforward(ClosedChainModel(load("veloce_simplified")), ref),
                               rtol=1e-8, atol=1e-9)


def test_short_reproduction_runs_and_extended_l1_wins(tmp_path, capsys):
    assert main(["reproduce", "veloce-l1", "--duration", "0.4", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"l1", "extended_l1", "improvement_pct"}
    assert out["extended_l1"]["rmsj_deg"] < out["l1"]["rmsj_deg"]
    assert out["improvement_pct"]["rmsj"] > 20
    for f in ("l1.npz", "extended_l1.npz", "summary.json", "fig12_cartesian_errors.png", "fig13_theta_hat.png",
              "fig14_sigma_hat.png", "fig15_torques.png", "fig16_gamma_ad.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    z = np.load(tmp_path / "l1.npz")
    # the adaptive estimates stayed inside their projection bounds (Table 3)
    assert np.linalg.norm(z["ctrl_theta_hat"], axis=1).max() <= 50 + 1e-9
    assert np.linalg.norm(z["ctrl_sigma_hat"], axis=1).max() <= 30 + 1e-9


def test_unknown_experiment(capsys):
    assert main(["reproduce", "nope"]) == 2
    assert "unknown experiment 'nope'" in capsys.readouterr().err
