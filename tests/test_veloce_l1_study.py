"""The veloce-l1 reproduction: a short run exercises the whole pipeline and the book's qualitative claim."""
import json

import numpy as np

from parallel_dyn.cli import main
from parallel_dyn.cases.veloce.feedforward import book_feedforward
from parallel_dyn.nominal import ClosedChainModel, feedforward
from parallel_dyn import kinematics as K, load, load_params, trajectories, trajectory
from parallel_dyn.cases.veloce import analytic, l1_study
from parallel_dyn.simulation import load_log


def test_book_feedforward_equals_pinocchio_simplified_model():
    r = load("veloce")
    tr = trajectory("veloce", "pick-and-place")
    ref = trajectories.sample_actuated(r, r.create_data(), tr, np.linspace(0.1, 1.5, 15))
    np.testing.assert_allclose(book_feedforward(ref), feedforward(ClosedChainModel(load("veloce_simplified")), ref),
                               rtol=1e-8, atol=1e-9)


def test_short_reproduction_runs_and_extended_l1_wins(tmp_path, capsys):
    """With the rotor inertia in plant and model, extended L1 is ahead whether the errors come from the
    true state or, as in the book, from the encoders and forward kinematics."""
    assert main(["reproduce", "veloce-l1", "--duration", "0.4", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"l1", "extended_l1", "improvement_pct", "improvement_pct_as_measured", "rotor_inertia"}
    assert out["rotor_inertia"] == load_params("veloce")["rotor_inertia"] > 0
    for l1, ext, imp in ((out["l1"], out["extended_l1"], out["improvement_pct"]),
                         (out["l1"]["as_measured"], out["extended_l1"]["as_measured"], out["improvement_pct_as_measured"])):
        assert ext["rmsj_deg"] < l1["rmsj_deg"] and ext["rmsc_mm"] < l1["rmsc_mm"]
        assert imp["rmsj"] > 20 and imp["rmsc"] > 20
    # the readings differ from the true angles by at most half a count per joint; RMSJ is a norm over the
    # 4 joints and the samples, so the two RMSJ differ by at most sqrt(4) half counts
    half_count_deg = 0.5 * 360 / load_params("veloce")["encoder_counts_per_rev"]
    for name in ("l1", "extended_l1"):
        assert abs(out[name]["as_measured"]["rmsj_deg"] - out[name]["rmsj_deg"]) <= 2 * half_count_deg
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


def test_encoder_fk_pose_equals_the_true_pose_to_the_quantisation_bound(tmp_path):
    """x from the FK of the encoder angles differs from the plant's true pose by no more than the
    encoders' rounding (half a count per motor) carried through the Jacobian: |dx_i| <= sum_j |J_ij| d/2."""
    l1_study.run(tmp_path, l1_study.PlantSetup(duration=0.05))
    log = load_log(tmp_path / "extended_l1.npz")
    r = load("veloce")
    rd = r.create_data()
    d = 2 * np.pi / load_params("veloce")["encoder_counts_per_rev"]
    assert np.abs(log["qa_meas"] - log["qa"]).max() <= d / 2 * (1 + 1e-9)
    err = np.abs(log["x_encoders"] - log["x"])
    assert err.max() > 0  # the encoders do quantise
    for k in range(0, len(log.t), 25):
        bound = np.abs(K.actuated_jacobian(r, rd, log["q"][k])) @ np.full(4, d / 2)
        assert np.all(err[k] <= bound * (1 + 1e-3) + 1e-12), (k, err[k], bound)


def test_rotor_inertia_keeps_the_actuated_inertia_where_the_l1_law_is_stable():
    """controllers/l1.py: with Table 3's gains the law is stable on a decoupled plant M = m I for m below
    ~0.27 kg m^2. Veloce's actuated inertia with its rotors stays well inside, over the workspace box."""
    from conftest import random_poses
    from parallel_dyn import dynamics as D
    r = load("veloce")
    rd = r.create_data()
    eig = []
    for x in random_poses("veloce", 40, seed=8):
        _, q = K.inverse_kinematics(r, rd, x)
        eig.append(np.linalg.eigvalsh(D.actuated_model(r, rd, q, np.zeros(r.nv)).M))
    eig = np.array(eig)
    assert eig.max() < 0.27 / 2
    # the rotors add to every motor's diagonal, in the plant as in the book's model
    M0 = analytic.arm_inertia({**analytic.DEFAULT, "rotor_inertia": 0.0})
    np.testing.assert_allclose(analytic.arm_inertia() - M0, analytic.DEFAULT["rotor_inertia"] * np.eye(4), rtol=1e-12)
