"""parallel_dyn.workspace against its mutmut mutants (pyproject.toml [tool.mutmut]).

The workspace tools checked on robots whose reachable set is known by hand: a planar disk of radius R
(area pi R^2) with dexterity 1 / (1 + r^2) (its Jacobian diag(1, 1 + r^2, 1)), reachable for |yaw| <=
0.5; a ball (volume 4/3 pi R^3, slices pi (R^2 - z^2), largest cube side 2 rho / sqrt 3, largest vertical
cylinder 4 pi rho^3 / (3 sqrt 3)). `largest_box` is checked against a brute-force search over every box,
`largest_cylinder` and `opening_deg` on hand-built cases, the messages word for word."""
from types import SimpleNamespace

import numpy as np
import pytest

from parallel_dyn import workspace as W
from parallel_dyn.errors import InputError, ParallelDynError
from parallel_dyn.robot import Robot


class Fake(Robot):
    """A Robot with only what the workspace tools read: name, task names, workspace box, closed forms."""

    def __init__(self, name, task_names, box, check=None, ij=None):
        self.name, self.task_names, self.workspace_box = name, tuple(task_names), box
        self._cf = {"workspace_check": check, "inverse_jacobian": ij}
        self.closed_form = lambda k: self._cf[k]
        self.created = 0

    def __repr__(self):  # as a registered name would read in a message
        return repr(self.name)

    def create_data(self):
        self.created += 1
        return "rd"


def disk(R=1.0, name="disk", center=(0.0, 0.0, 0.0), hw=0.1):
    def check(X):
        return (X[:, 0] ** 2 + X[:, 1] ** 2 <= R * R) & (np.abs(X[:, 2]) <= 0.5)

    def ij(X):
        r2 = X[:, 0] ** 2 + X[:, 1] ** 2
        J = np.zeros((len(X), 3, 3))
        J[:, 0, 0], J[:, 1, 1], J[:, 2, 2] = 1.0, 1.0 + r2, 1.0
        return J
    return Fake(name, ("x", "y", "yaw"), (list(center), [hw] * 3), check, ij)


def ball(R=1.0, name="ball"):
    def check(X):
        return np.sum(X ** 2, axis=1) <= R * R

    def ij(X):
        r2 = np.sum(X ** 2, axis=1)
        J = np.zeros((len(X), 3, 3))
        J[:, 0, 0], J[:, 1, 1], J[:, 2, 2] = 1.0, 1.0 + r2, 1.0
        return J
    return Fake(name, ("x", "y", "z"), ([0, 0, 0], [0.1, 0.1, 0.1]), check, ij)


@pytest.fixture(autouse=True)
def no_opening(monkeypatch):
    calls = []
    monkeypatch.setattr(W, "opening_deg", lambda robot, c: calls.append((robot, np.array(c))) or 123.0)
    return calls


# --- Reachability ---------------------------------------------------------------------------------------

def test_a_robot_without_a_workspace_box_is_refused_with_its_name():
    with pytest.raises(InputError) as e:
        W.Reachability(Fake("nobox", ("x",), None))
    assert str(e.value) == ("robot 'nobox' has no `workspace` box in its robot.yaml: the workspace search needs a "
                            "centre and a scale")


def test_reachability_reads_the_box_and_closed_forms_and_the_dexterity_is_one_over_cond():
    rob = disk()
    r = W.Reachability(rob)
    assert r.robot is rob and r.name == "disk" and r.closed_form and rob.created == 1 and r.rd == "rd"
    assert r.center.dtype == float and r.half_width.tolist() == [0.1, 0.1, 0.1]
    ok, dex = r([[0.5, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.6], [1.0, 0.0, 0.0]])
    assert ok.tolist() == [True, False, False, True] and ok.dtype == bool
    np.testing.assert_allclose(dex, [1 / 1.25, 0.0, 0.0, 0.5], rtol=1e-14)
    ok, dex = r([2.0, 0.0, 0.0])  # one pose, none reachable
    assert ok.tolist() == [False] and dex.tolist() == [0.0]


def test_inverse_condition_is_zero_where_singular():
    J = np.array([np.diag([2.0, 4.0]), np.diag([0.0, 3.0]), np.zeros((2, 2)), [[1.0, 1.0], [1.0, 1.0]],
                  np.diag([0.5, 0.25])])
    np.testing.assert_allclose(W._inverse_condition(J), [0.5, 0.0, 0.0, 0.0, 0.5], atol=1e-15)


def test_integer_boxes_poses_and_checks_are_read_as_floats_and_booleans(monkeypatch):
    seen = []

    def check(X):
        seen.append(X.dtype)
        return (np.abs(X[:, 0]) <= 1).astype(int)  # 0 / 1, not booleans
    rob = Fake("int", ("x",), ([0], [1]), check, lambda X: np.tile([[2.0]], (len(X), 1, 1)))
    r = W.Reachability(rob)
    assert r.center.dtype == float and r.half_width.dtype == float
    ok, dex = r([[0], [5], [1]])
    assert seen == [np.dtype(float)] and ok.dtype == bool and ok.tolist() == [True, False, True]
    assert dex.tolist() == [1.0, 0.0, 1.0]
    monkeypatch.setattr(W.registry, "load", lambda name: rob if name == "int" else None)
    assert W.robot_of("int") is rob and W.robot_of(rob) is rob


def test_without_an_inverse_jacobian_or_a_check_each_pose_is_solved_from_the_last_solution(monkeypatch):
    calls = []

    def ik(robot, rd, x, q_guess=None, max_iter=None, diagnose=True):
        assert isinstance(robot, Fake)
        calls.append((rd, x.tolist(), None if q_guess is None else q_guess.tolist(), max_iter, diagnose))
        if x[0] > 1:
            raise ParallelDynError("no")
        return None, 2 * x

    monkeypatch.setattr(W.K, "inverse_kinematics", ik)
    def jac(robot, rd, q):
        assert isinstance(robot, Fake) and rd == "rd"
        return np.diag([1.0, 1.0 + q[0]])
    monkeypatch.setattr(W.K, "actuated_jacobian", jac)
    r = W.Reachability(Fake("num", ("a", "b"), ([0, 0], [1, 1])))
    assert not r.closed_form
    ok, dex = r([[0.5, 0.0], [3.0, 0.0], [1.0, 0.0]])
    assert ok.tolist() == [True, False, True] and ok.dtype == bool
    np.testing.assert_allclose(dex, [1 / 2.0, 0.0, 1 / 3.0], rtol=1e-14)
    assert calls == [("rd", [0.5, 0.0], None, 25, False), ("rd", [3.0, 0.0], [1.0, 0.0], 25, False),
                     ("rd", [1.0, 0.0], [1.0, 0.0], 25, False)]
    # a check without an inverse Jacobian: the solver only for the poses the check accepts
    calls.clear()
    rob = Fake("chk", ("a", "b"), ([0, 0], [1, 1]), check=lambda X: X[:, 1] < 1)
    ok, dex = W.Reachability(rob)([[0.5, 0.0], [0.5, 2.0], [3.0, 0.0]])
    assert ok.tolist() == [True, False, False] and [c[1] for c in calls] == [[0.5, 0.0], [3.0, 0.0]]
    np.testing.assert_allclose(dex, [0.5, 0.0, 0.0])


# --- grids ---------------------------------------------------------------------------------------------

def test_a_grid_holds_the_cell_centres_and_the_fixed_values():
    g = W._grid(np.array([1.0, 2.0, 3.0]), [0, 2], np.array([0.0, -1.0]), np.array([1.0, 1.0]), 4, {1: 7.0})
    np.testing.assert_allclose(g.values[0], [0.125, 0.375, 0.625, 0.875])
    np.testing.assert_allclose(g.values[1], [-0.75, -0.25, 0.25, 0.75])
    assert g.axes == [0, 2] and g.shape == (4, 4) and g.poses.shape == (16, 3)
    assert g.cell == pytest.approx(0.25 * 0.5, rel=1e-14)
    np.testing.assert_allclose(g.poses[1], [0.125, 7.0, -0.25])
    np.testing.assert_allclose(g.poses[4], [0.375, 7.0, -0.75])
    g = W._grid([1, 2], [0], np.array([0.0]), np.array([2.0]), 3)
    np.testing.assert_allclose(g.poses, [[1 / 3, 2], [1, 2], [5 / 3, 2]])
    assert W.Grid([0], [np.array([5.0])], np.zeros((1, 1))).cell == 1.0
    assert W.Grid([0], [np.array([5.0])], np.zeros((1, 1))).reachable is None


def test_the_faces_touched_are_the_axes_with_a_reachable_first_or_last_layer():
    def g(m):
        m = np.asarray(m, bool)
        return W.Grid([0, 1], [np.arange(s) for s in m.shape], np.zeros((m.size, 2)), m.ravel())
    assert W._touches_faces(g([[0, 0, 0], [0, 1, 0], [0, 0, 0]])) == []
    assert W._touches_faces(g([[0, 1, 0], [0, 0, 0], [0, 0, 0]])) == [0]
    assert W._touches_faces(g([[0, 0, 0], [0, 0, 0], [0, 1, 0]])) == [0]
    assert W._touches_faces(g([[0, 0, 0], [1, 0, 0], [0, 0, 0]])) == [1]
    assert W._touches_faces(g([[0, 0, 0], [0, 0, 1], [0, 0, 0]])) == [1]
    assert W._touches_faces(g([[1, 0, 0], [0, 0, 0], [0, 0, 0]])) == [0, 1]


def _centres(lo, hi, n):
    c = (hi - lo) / n
    return np.linspace(lo + c / 2, hi - c / 2, n)


def test_the_volume_grid_grows_until_no_face_is_reached_then_shrinks_onto_the_disk():
    r = W.Reachability(disk(1.0))
    n = 41
    g, lo, hi = W.volume_grid(r, n)
    # 3 x 0.1 doubled twice: 1.2 > 1 (0.6 was reached); the coarse grid's centres nearest the rim
    xs = _centres(-1.2, 1.2, n)
    cell = 2.4 / n
    edge = xs[np.abs(xs) <= 1].max()
    np.testing.assert_allclose(lo, [-edge - cell] * 2, rtol=1e-12)
    np.testing.assert_allclose(hi, [edge + cell] * 2, rtol=1e-12)
    assert g.axes == [0, 1] and g.shape == (n, n)
    np.testing.assert_allclose(g.values[0], _centres(lo[0], hi[0], n), rtol=1e-12)
    assert g.reachable.sum() * g.cell == pytest.approx(np.pi, rel=0.02)
    assert np.all(g.poses[:, 2] == 0.0)
    assert W.volume_grid(r)[0].shape == (41, 41)  # the closed-form default


def test_the_growth_stops_after_five_doublings():
    r = W.Reachability(disk(100.0))
    g, lo, hi = W.volume_grid(r, 5)
    np.testing.assert_allclose(hi, [0.3 * 32] * 2, rtol=1e-12)  # every face still reached, 3 x 0.1 x 2^5
    np.testing.assert_allclose(lo, [-0.3 * 32] * 2, rtol=1e-12)
    assert g.reachable.all()


def test_nothing_reachable_keeps_the_first_box():
    r = W.Reachability(disk(1.0, center=(5.0, 5.0, 0.0)))
    g, lo, hi = W.volume_grid(r, 5)
    np.testing.assert_allclose(lo, [4.7, 4.7]) and np.testing.assert_allclose(hi, [5.3, 5.3])
    assert not g.reachable.any()


def test_the_orientation_grid_is_searched_within_pi_and_half_pi_in_pitch():
    r = W.Reachability(disk(1.0))
    g = W.orientation_grid(r, 41)
    n = 20  # max(7, 41 // 2)
    assert g.axes == [2] and g.shape == (n,)
    ys = _centres(-0.8, 0.8, n)  # 2 x 0.1 doubled twice
    edge, cell = ys[np.abs(ys) <= 0.5].max(), 1.6 / n
    np.testing.assert_allclose([g.values[0][0], g.values[0][-1]], _centres(-edge - cell, edge + cell, n)[[0, -1]])
    assert W.orientation_grid(r, 9).shape == (7,)
    # everything reachable: the search stops at the limits, the whole circle of yaw and half of pitch
    free = Fake("free", ("x", "roll", "pitch"), ([0, 0, 0], [0.1] * 3), lambda X: np.ones(len(X), bool),
                lambda X: np.tile(np.eye(3), (len(X), 1, 1)))
    g = W.orientation_grid(W.Reachability(free), 15)
    assert g.axes == [1, 2] and g.shape == (7, 7) and g.reachable.all()
    assert g.reachable.sum() * g.cell == pytest.approx(2 * np.pi * np.pi, rel=1e-12)
    np.testing.assert_allclose([g.values[1][0], g.values[1][-1]], [-np.pi / 2 + np.pi / 14, np.pi / 2 - np.pi / 14])
    with pytest.raises(InputError) as e:
        W.orientation_grid(W.Reachability(ball()))
    assert str(e.value) == "robot 'ball' has no roll, pitch or yaw task coordinate"


def test_resolution_checks_and_words():
    assert W.check_resolution(None, 17) == 17
    assert W.check_resolution(3, 1) == 3 and W.check_resolution(100.0, 1) == 100
    assert type(W.check_resolution(5.0, 1)) is int
    assert W.MAX_WORKSPACE_RESOLUTION == 100
    msgs = {True: "workspace: resolution must be a whole number of grid points per axis, got True",
            3.5: "workspace: resolution must be a whole number of grid points per axis, got 3.5",
            2: "workspace: resolution must be at least 3 grid points per axis, got 2",
            101: "workspace: resolution 101 is more than the limit of 100 grid points per axis "
                 "(workspace.MAX_WORKSPACE_RESOLUTION: 101^3 poses per grid)"}
    for v, m in msgs.items():
        with pytest.raises(InputError) as e:
            W.check_resolution(v, 7)
        assert str(e.value) == m
    r = W.Reachability(Fake("num", ("a",), ([0], [1])))
    assert W._resolution(r, None) == 7 and W._resolution(W.Reachability(disk()), None) == 41


def test_axes_of_a_task():
    assert W._axes(W.Reachability(disk())) == (["x", "y", "yaw"], [0, 1], [2], True)
    r = W.Reachability(Fake("p", ("pitch", "q"), ([0, 0], [1, 1])))
    assert W._axes(r) == (["pitch", "q"], [0], [0], False)
    r = W.Reachability(Fake("p", ("z", "roll", "y", "yaw", "x", "pitch"), ([0] * 6, [1] * 6)))
    assert W._axes(r) == (["z", "roll", "y", "yaw", "x", "pitch"], [4, 2, 0], [1, 5, 3], True)


# --- orientation sets ----------------------------------------------------------------------------------

def test_orientation_sets():
    rob = Fake("o", ("x", "roll", "y", "tool"), ([0, 0.1, 0, -0.2], [1] * 4))
    assert W.orientation_axes(rob) == [1, 3]
    np.testing.assert_allclose(W.orientation_set(rob), [[0.1, -0.2]])
    O = W.orientation_set(rob, " corners :0.1, 0.3")
    expected = {(0.1, -0.2)} | {(0.1 + a * 0.1, -0.2 + b * 0.3) for a in (-1, 1) for b in (-1, 1)}
    assert O.shape == (5, 2) and {tuple(np.round(o, 12)) for o in O} == {tuple(np.round(e, 12)) for e in expected}
    assert W.orientation_set(rob, "corners:0,0").tolist() == [[0.1, -0.2]]
    np.testing.assert_allclose(W.orientation_set(rob, [[1, 2], [3, 4]]), [[1, 2], [3, 4]])
    np.testing.assert_allclose(W.orientation_set(rob, [1, 2]), [[1, 2]])
    assert W.orientation_set(rob, [[1, 2]]).dtype == float
    assert W.orientation_set(Fake("i", ("x", "yaw"), ([0, 1], [1, 1]))).dtype == float
    nobox = Fake("n", ("x", "yaw"), None)
    np.testing.assert_allclose(W.orientation_set(nobox), [[0.0]])
    words = {"edges:0.1,0.3": "orientation set 'edges:0.1,0.3': give 'corners:a,b,...' or a list of orientations",
             "corners:0.1:0.3": "orientation set 'corners:0.1:0.3': the half widths must be numbers",
             "corners:a,0.3": "orientation set 'corners:a,0.3': the half widths must be numbers",
             "corners:0.1": "orientation set 'corners:0.1': give 2 finite half widths >= 0 (['roll', 'tool'])",
             "corners:0.1,inf": "orientation set 'corners:0.1,inf': give 2 finite half widths >= 0 (['roll', 'tool'])",
             "corners:0.1,-0.1": "orientation set 'corners:0.1,-0.1': give 2 finite half widths >= 0 (['roll', 'tool'])"}
    for s, m in words.items():
        with pytest.raises(InputError) as e:
            W.orientation_set(rob, s)
        assert str(e.value) == m
    for spec, shape in (([[1, 2, 3]], "(1, 3)"), ([[1, np.nan]], "(1, 2)")):
        with pytest.raises(InputError) as e:
            W.orientation_set(rob, spec)
        assert str(e.value) == ("orientation set: expected finite rows of 2 values (['roll', 'tool']), "
                                f"got shape {shape}")


# --- largest box and cylinder ----------------------------------------------------------------------------

def _brute(g):
    best = 0
    for lo in np.ndindex(*g.shape):
        for hi in np.ndindex(*g.shape):
            if all(h >= l for l, h in zip(lo, hi)):
                sl = tuple(slice(l, h + 1) for l, h in zip(lo, hi))
                if g[sl].all():
                    best = max(best, g[sl].size)
    return best


@pytest.mark.parametrize("shape", [(9,), (5, 6), (4, 3, 5), (1, 4, 1), (6, 1)])
def test_largest_box_is_the_brute_force_best(shape):
    rng = np.random.default_rng(sum(shape))
    for p in (0.6, 0.8, 0.95):
        g = rng.random(shape) < p
        cells, ranges = W.largest_box(g)
        assert cells == _brute(g)
        if cells:
            assert len(ranges) == len(shape)
            sl = tuple(slice(a, b) for a, b in ranges)
            assert g[sl].all() and g[sl].size == cells
    g = np.ones(shape, bool)
    assert W.largest_box(g) == (g.size, tuple((0, s) for s in shape))
    assert W.largest_box(np.zeros(shape, bool)) == (0, None)


def test_zeros_and_ones_count_as_booleans():
    g = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 0]])
    assert W.largest_box(g) == (4, ((0, 2), (0, 2)))
    vol, c = W.largest_cylinder(np.ones((3, 3, 1), int), [np.arange(3.0)] * 2 + [[0.0]], (1.0, 1.0))
    assert c["radius"] == 1.5


def test_largest_box_refuses_four_axes():
    with pytest.raises(InputError) as e:
        W.largest_box(np.ones((2, 2, 2, 2), bool))
    assert str(e.value) == "largest_box: 1 to 3 axes, got 4"


def test_largest_cylinder_hand_cases():
    xs, ys, zs = np.arange(5.0), np.arange(5.0), np.arange(4.0) * 0.5
    g = np.ones((5, 5, 4), bool)
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.0, 2.0))  # bounded by the grid's edge 2.5
    assert vol == pytest.approx(np.pi * 2.5 ** 2 * 2.0) and c == {"radius": 2.5, "z": [-0.25, 1.75], "axis": [2.0, 2.0]}
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (1.5, 2.0))  # off-centre: 2 to the x = -0.5 face
    assert c["radius"] == 2.0 and vol == pytest.approx(np.pi * 4 * 2.0)
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.0, 1.0))  # the y = -0.5 face
    assert c["radius"] == 1.5
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.5, 2.0))  # the x = 4.5 face
    assert c["radius"] == 2.0
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.0, 3.0))  # the y = 4.5 face
    assert c["radius"] == 1.5
    g[3, 2, 0] = False  # a bad cell at distance 1 in the bottom layer: radius 1 over 4 layers or 2.5 over 3
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.0, 2.0))
    assert vol == pytest.approx(np.pi * 2.5 ** 2 * 1.5) and c["radius"] == 2.5 and c["z"] == [0.25, 1.75]
    g[2, 2, 3] = False  # on the axis at the top: the three middle... none of radius > 0 through it
    vol, c = W.largest_cylinder(g, [xs, ys, zs], (2.0, 2.0))
    assert vol == pytest.approx(np.pi * 2.5 ** 2 * 1.0) and c["z"] == [0.25, 1.25]
    assert W.largest_cylinder(np.zeros((5, 5, 4), bool), [xs, ys, zs], (2.0, 2.0)) == (0.0, None)
    # outside the grid: no cylinder (radius clipped at 0)
    assert W.largest_cylinder(np.ones((5, 5, 4), bool), [xs, ys, zs], (9.0, 2.0)) == (0.0, None)
    vol, c = W.largest_cylinder(np.ones((5, 5, 1), bool), [xs, ys, [0.3]], (2.0, 2.0))  # one layer: dz 1
    assert vol == pytest.approx(np.pi * 2.5 ** 2) and c["z"] == [-0.2, 0.8]
    g = np.ones((5, 3, 1), bool)  # not square: x has 5 cells, y 3
    g[4, 1, 0] = False
    vol, c = W.largest_cylinder(g, [xs, np.arange(3.0), [0.0]], (1.0, 1.0))
    assert c["radius"] == 1.5  # the y faces; the bad cell is 3 away
    g[1, 2, 0] = False
    assert W.largest_cylinder(g, [xs, np.arange(3.0), [0.0]], (1.0, 1.0))[1]["radius"] == 1.0
    vol, c = W.largest_cylinder(np.ones((1, 1, 2), bool), [[0.0], [0.0], [0.0, 2.0]], (0.0, 0.0))
    assert c["radius"] == 0.5 and vol == pytest.approx(np.pi * 0.25 * 4.0)


# --- regular workspace -----------------------------------------------------------------------------------

def test_regular_workspace_words():
    for k in (0.5, np.inf, np.nan):
        with pytest.raises(InputError) as e:
            W.regular_workspace(disk(), k)
        assert str(e.value) == f"regular workspace: kappa must be a condition number >= 1, got {k}"
    with pytest.raises(InputError) as e:
        W.regular_workspace(disk(), 2.0, shape="sphere")
    assert str(e.value) == "regular workspace: shape must be 'box' or 'cylinder', got 'sphere'"
    with pytest.raises(InputError) as e:
        W.regular_workspace(disk(), 2.0, shape="cylinder", resolution=5)
    assert str(e.value) == "regular workspace: a cylinder needs x, y and z task axes; 'disk' has ['x', 'y']"


def test_regular_box_of_the_disk_is_the_square_inscribed_where_cond_is_at_most_kappa():
    out = W.regular_workspace(disk(), 1.25, resolution=41)  # 1 + r^2 <= 1.25: r <= 0.5, square side 0.5 sqrt 2
    assert out["shape"] == "box" and out["kappa"] == 1.25 and out["axes"] == ["x", "y"] and out["unit"] == "m^2"
    assert out["orientations"] == [[0.0]] and out["orientation_axes"] == ["yaw"]
    assert out["value"] == pytest.approx(0.5, rel=0.15)
    (x0, x1), (y0, y1) = out["box"]["x"], out["box"]["y"]
    assert out["value"] == pytest.approx((x1 - x0) * (y1 - y0), rel=1e-12)
    assert x0 < 0 < x1 and y0 < 0 < y1 and max(x0 ** 2, x1 ** 2) + max(y0 ** 2, y1 ** 2) <= (0.5 + 0.06) ** 2
    assert out["good_fraction"] == pytest.approx(0.25, rel=0.1)  # pi 0.5^2 of pi 1^2
    whole = W.regular_workspace(disk(), 10.0, resolution=41)  # the whole disk is good
    assert whole["good_fraction"] == 1.0 and whole["value"] == pytest.approx(2.0, rel=0.15)
    none = W.regular_workspace(disk(), 2.0, orientations="corners:0.6", resolution=7)  # |yaw| 0.6 > 0.5
    assert none["value"] == 0.0 and none["box"] is None and none["good_fraction"] == 0.0
    assert none["orientations"] == [[-0.6], [0.0], [0.6]]
    # every orientation must be good, the first as the last
    assert W.regular_workspace(disk(), 2.0, orientations=[[0.6], [0.0]], resolution=5)["value"] == 0.0
    # 5 points: hw 0.3 doubled 3 times (at 1.2 the centre +-0.96 is reached) to 2.4, cells of 0.96, reachable
    # 0 and +-0.96 on the axes; refined onto +-1.92: cells of 0.768, reachable the centre and the 4 points
    # +-0.768 on the axes (2 x 0.768^2 > 1): a cross, whose largest box is 3 x 1 cells
    five = W.regular_workspace(disk(), 10.0, resolution=5)
    assert five["value"] == pytest.approx(3 * 0.768 ** 2, rel=1e-12)
    widths = sorted(v[1] - v[0] for v in five["box"].values())
    assert widths == [pytest.approx(0.768), pytest.approx(3 * 0.768)]
    one = W.regular_workspace(disk(), 1.0, resolution=5)  # cond 1 at the centre cell alone (r = 0 exactly)
    assert one["value"] == pytest.approx(0.768 ** 2, rel=1e-12) and one["good_fraction"] == pytest.approx(1 / 5)
    # a disk of 2 cm: one reachable point on the refined grid (cells of 4.8 cm), good
    tiny = W.regular_workspace(disk(0.02), 10.0, resolution=5)
    assert tiny["good_fraction"] == 1.0 and tiny["value"] == pytest.approx(0.048 ** 2, rel=1e-12)
    half = W.regular_workspace(disk(), 2.0, orientations=[[0.4]], resolution=21)
    assert half["value"] == pytest.approx(2.0, rel=0.2) and half["orientations"] == [[0.4]]


def test_regular_box_and_cylinder_of_the_ball():
    rho2 = 0.5  # cond 1 + r^2 <= 1.5
    r = W.Reachability(ball())
    out = W.regular_workspace(None, 1.5, resolution=31, reach=r)
    assert out["unit"] == "m^3" and out["axes"] == ["x", "y", "z"] and out["orientations"] == [[]]
    assert out["value"] == pytest.approx((2 * np.sqrt(rho2 / 3)) ** 3, rel=0.25)
    b = out["box"]
    assert out["value"] == pytest.approx(np.prod([b[a][1] - b[a][0] for a in "xyz"]), rel=1e-12)
    cyl = W.regular_workspace(None, 1.5, shape="cylinder", resolution=31, reach=r)
    assert cyl["shape"] == "cylinder" and "box" not in cyl
    assert cyl["value"] == pytest.approx(4 * np.pi * rho2 ** 1.5 / (3 * np.sqrt(3)), rel=0.25)
    c = cyl["cylinder"]
    assert c["axis"] == [0.0, 0.0] and c["radius"] == pytest.approx(np.sqrt(2 * rho2 / 3), rel=0.2)
    assert cyl["value"] == pytest.approx(np.pi * c["radius"] ** 2 * (c["z"][1] - c["z"][0]), rel=1e-12)


# --- analyse, compare ------------------------------------------------------------------------------------

def test_analyse_the_disk(no_opening):
    rob = disk(1.0, center=(0.0, 0.0, 0.1))
    out = W.analyse(rob, 21)
    assert out["robot"] == "disk" and out["method"] == "closed-form check" and out["resolution"] == 21
    assert out["volume_m3"] is None
    m = out["measure"]
    assert m["unit"] == "m^2" and m["axes"] == ["x", "y"] and m["value"] == pytest.approx(np.pi, rel=0.05)
    assert list(out["box"]) == ["x", "y"] and out["box"]["x"][0] == pytest.approx(-1.0, abs=0.25)
    (s,) = out["slices"]
    assert s["level"] == {} and s["axes"] == ["x", "y"] and s["area"] == pytest.approx(np.pi, rel=0.03)
    g = out["_grids"]["slices"][0]
    assert g.shape == (41, 41) and out["_grids"]["volume"].shape == (21, 21)
    assert np.all(g.poses[:, 2] == 0.1)
    lo, hi = s["extent"]["x"]
    assert -1 <= lo < -0.95 and 0.95 < hi <= 1 and s["extent"]["y"][0] == pytest.approx(lo)
    assert s["dexterity_min"] == pytest.approx(0.5, rel=0.03) and s["dexterity_min"] >= 0.5
    # the mean of 1 / (1 + r^2) over the unit disk: ln 2
    assert s["dexterity_mean"] == pytest.approx(np.log(2), rel=0.02)
    o = out["orientation"]
    assert o["at"] == {"x": 0.0, "y": 0.0} and set(o) == {"at", "measure", "ranges_deg", "dexterity_mean"}
    assert o["measure"] == pytest.approx(1.0, abs=0.15)  # |yaw| <= 0.5, searched from 0.1
    lo, hi = o["ranges_deg"]["yaw"]  # within a cell (about 7 deg) inside -0.5 and 0.5 rad
    assert np.degrees(-0.5) <= lo < np.degrees(-0.5) + 8 and np.degrees(0.5) - 8 < hi <= np.degrees(0.5)
    assert o["dexterity_mean"] == 1.0
    assert out["opening_deg"] == 123.0 and no_opening[0][0] is rob and no_opening[0][1].tolist() == [0, 0, 0.1]
    assert set(W.public(out)) == set(out) - {"_grids"}
    assert W.boundary_points(out).shape == (0, 3)


def test_analyse_the_ball_at_levels():
    out = W.analyse(ball(), 15, levels=3)
    assert out["volume_m3"] == pytest.approx(4 / 3 * np.pi, rel=0.06) and out["measure"]["unit"] == "m^3"
    assert "orientation" not in out and out["opening_deg"] == 123.0
    zr = [s["level"]["z"] for s in out["slices"]]
    vol = out["_grids"]["volume"]
    zc = vol.poses[vol.reachable, 2]
    np.testing.assert_allclose(zr, [zc.min(), 0.0, zc.max()], atol=1e-12)
    for s in out["slices"]:
        z = s["level"]["z"]
        assert s["area"] == pytest.approx(np.pi * (1 - z * z), rel=0.12, abs=0.02)
    out = W.analyse(ball(), 9, z_levels=[0.5], slice_box=([-2, -2], [2, 2]))
    (s,) = out["slices"]
    assert s["level"] == {"z": 0.5} and s["area"] == pytest.approx(np.pi * 0.75, rel=0.1)
    g = out["_grids"]["slices"][0]
    np.testing.assert_allclose(g.values[0][[0, -1]], [-2 + 2 / 17, 2 - 2 / 17])
    B = W.boundary_points(out)
    assert B.shape[1] == 3 and len(B) < vol.reachable.sum()


def test_analyse_a_line_and_an_empty_slice():
    line = Fake("line", ("x", "roll"), ([0, 0], [0.1, 0.1]), lambda X: np.abs(X[:, 0]) <= 1,
                lambda X: np.tile(np.diag([1.0, 2.0]), (len(X), 1, 1)))
    out = W.analyse(line, 11)
    (s,) = out["slices"]
    assert s["axes"] == ["x"] and "area" not in s and s["length"] == pytest.approx(2.0, rel=0.05)
    assert out["measure"]["unit"] == "m^1" and "opening_deg" not in out
    assert out["orientation"]["measure"] == pytest.approx(2 * np.pi) and s["dexterity_mean"] == 0.5
    assert out["orientation"]["ranges_deg"]["roll"][1] == pytest.approx(180 - 180 / 7)
    out = W.analyse(disk(), 9, z_levels=[None], slice_box=([5, 5], [6, 6]))
    (s,) = out["slices"]
    assert s["area"] == 0.0 and s["extent"] == {"x": None, "y": None}
    assert s["dexterity_mean"] == 0.0 and s["dexterity_min"] == 0.0
    blocked = Fake("b", ("x", "y", "yaw"), ([0, 0, 0], [0.1] * 3), lambda X: np.abs(X[:, 2]) > 9,
                   lambda X: np.tile(np.eye(3), (len(X), 1, 1)))
    out = W.analyse(blocked, 9)
    assert out["orientation"]["ranges_deg"] == {"yaw": None} and out["orientation"]["dexterity_mean"] == 0.0
    assert out["slices"][0]["extent"] == {"x": None, "y": None}
    task = Fake("t", ("pitch",), ([0], [0.1]), lambda X: np.abs(X[:, 0]) < 9, lambda X: np.ones((len(X), 1, 1)))
    out = W.analyse(task, 9)
    assert out["measure"]["unit"] == "task units" and out["orientation"]["at"] == {}
    assert out["method"] == "closed-form check"


def test_analyse_two_and_three_rotations():
    def check(X):  # pitch in [-0.5, 0.1]; roll in [-1, 1] below pitch -0.2, in [-0.2, 0.2] above
        roll, pitch = X[:, 1], X[:, 2]
        return (pitch >= -0.5) & (pitch <= 0.1) & (np.abs(roll) <= np.where(pitch < -0.2, 1.0, 0.2))
    rob = Fake("rp", ("x", "roll", "pitch"), ([0, 0.0, -0.3], [0.1, 0.1, 0.1]), check,
               lambda X: np.tile(np.eye(3), (len(X), 1, 1)))
    out = W.analyse(rob, 21)
    og = out["_grids"]["orientation"]
    assert isinstance(og, W.Grid) and og.axes == [1, 2] and og.shape == (10, 10)
    rr, pr = out["orientation"]["ranges_deg"]["roll"], out["orientation"]["ranges_deg"]["pitch"]
    assert -np.degrees(1.0) <= rr[0] < -np.degrees(1.0) + 15 and np.degrees(1.0) - 15 < rr[1] <= np.degrees(1.0)
    assert -np.degrees(0.5) <= pr[0] < -np.degrees(0.5) + 8 and np.degrees(0.1) - 8 < pr[1] <= np.degrees(0.1)
    assert "volume_rad3" not in out["orientation"] and out["orientation"]["at"] == {"x": 0.0}
    # the refined grid per axis: pitch onto its own range, not the roll's
    assert og.values[1][0] > -0.8 and og.values[1][-1] < 0.35 and og.values[0][0] < -0.9
    free = Fake("rpy", ("x", "roll", "pitch", "yaw"), ([0] * 4, [0.1] * 4), lambda X: np.ones(len(X), bool),
                lambda X: np.tile(np.eye(4), (len(X), 1, 1)))
    o = W.analyse(free, 7)["orientation"]
    assert set(o) == {"at", "volume_rad3", "ranges_deg", "dexterity_mean"}
    assert o["volume_rad3"] == pytest.approx(2 * np.pi * np.pi * 2 * np.pi, rel=1e-12)


def test_a_limit_reached_stops_the_growth_of_that_axis():
    calls = []
    rob = Fake("y", ("x", "yaw"), ([0, 0], [0.1, np.pi / 4]), lambda X: calls.append(1) or np.ones(len(X), bool),
               lambda X: np.tile(np.eye(2), (len(X), 1, 1)))
    g = W.orientation_grid(W.Reachability(rob), 7)
    assert len(calls) == 3  # hw pi/2, then pi (the limit: no more growth), then the refined grid
    assert g.reachable.sum() * g.cell == pytest.approx(2 * np.pi)


def test_analyse_with_the_general_solver(monkeypatch):
    def ik(robot, rd, x, q_guess=None, max_iter=None, diagnose=True):
        if abs(x[0]) > 1:
            raise ParallelDynError("no")
        return None, x
    monkeypatch.setattr(W.K, "inverse_kinematics", ik)
    monkeypatch.setattr(W.K, "actuated_jacobian", lambda robot, rd, q: np.eye(1))
    out = W.analyse(Fake("num", ("a",), ([0], [0.4])), 5)
    assert out["method"] == "general IK solver" and out["measure"]["unit"] == "task units"
    assert out["measure"]["value"] == pytest.approx(2.0, rel=0.3)


def test_compare_words_and_ratio():
    with pytest.raises(InputError) as e:
        W.compare(disk(), disk())
    assert str(e.value) == "workspace: --compare 'disk' is the robot itself; compare 'disk' with another robot"
    task = Fake("t", ("pitch",), ([0], [0.1]), lambda X: np.abs(X[:, 0]) < 9, lambda X: np.ones((len(X), 1, 1)))
    with pytest.raises(InputError) as e:
        W.compare(disk(), task)
    assert str(e.value) == ("workspace: cannot compare 'disk' with 't': their workspaces are measured over different "
                            "coordinates, ['x', 'y'] [m^2] and ['pitch'] [task units]")
    big, small = disk(1.0), disk(0.5, name="small")
    out = W.compare(big, small, 15)
    assert big.created == 1 and small.created == 1  # one Reachability each, used by every analyse
    assert out["disk"]["resolution"] == 15
    assert set(out) == {"disk", "small", "volume_ratio"} and out["volume_ratio"] == pytest.approx(4.0, rel=0.1)
    a, b = out["disk"], out["small"]
    assert a["_grids"]["slices"][0].values[0][0] == b["_grids"]["slices"][0].values[0][0]
    assert b["_grids"]["slices"][0].values[0][0] < -0.9  # the union of the boxes: the large disk's
    out = W.compare(ball(1.0), ball(0.5, name="b2"), 11)
    la = [s["level"] for s in out["ball"]["slices"]]
    assert la == [s["level"] for s in out["b2"]["slices"]] and len(la) == 5
    assert out["volume_ratio"] == pytest.approx(8.0, rel=0.3)
    left = W.compare(disk(1.0), disk(0.5, name="left", center=(-5.0, 0.0, 0.0)), 9)
    ga, gb = left["disk"]["_grids"]["slices"][0], left["left"]["_grids"]["slices"][0]
    np.testing.assert_array_equal(ga.values[0], gb.values[0])
    assert ga.values[0][0] < -5.0 and ga.values[0][-1] > 0.8 and ga.values[1][0] > -1.3  # the union of both boxes
    empty = disk(1.0, name="far", center=(50.0, 50.0, 0.0))
    assert W.compare(disk(), empty, 5)["volume_ratio"] is None
    assert W.compare(disk(), disk(0.5, name="s"))["disk"]["resolution"] == 41


def test_compare_default_resolution_without_a_closed_form(monkeypatch):
    seen = []
    monkeypatch.setattr(W, "analyse", lambda name, res, **kw: seen.append(res) or {
        "robot": name.name, "measure": {"axes": ["a"], "value": 1.0}})
    num = Fake("num", ("a",), ([0], [1]))
    W.compare(num, Fake("cf", ("a",), ([0], [1]), lambda X: np.ones(len(X), bool)))
    W.compare(Fake("cf", ("a",), ([0], [1]), lambda X: np.ones(len(X), bool)), num)
    assert seen == [7, 7, 7, 7]


# --- boundary, opening, plot -----------------------------------------------------------------------------

def test_boundary_points_are_the_reachable_points_with_an_unreachable_neighbour():
    v = [np.arange(3.0)] * 3
    P = np.array(np.meshgrid(*v, indexing="ij")).reshape(3, -1).T
    g = W.Grid([0, 1, 2], v, P, np.ones(27, bool))
    B = W.boundary_points({"_grids": {"volume": g}})
    assert len(B) == 26 and [1.0, 1.0, 1.0] not in B.tolist()
    for k in range(6):  # the centre becomes boundary when any one of its 6 neighbours is unreachable
        m = np.ones((3, 3, 3), bool)
        ax, side = divmod(k, 2)
        idx = [1, 1, 1]
        idx[ax] = 2 * side
        m[tuple(idx)] = False
        g = W.Grid([0, 1, 2], v, P, m.ravel())
        B = W.boundary_points({"_grids": {"volume": g}}).tolist()
        assert len(B) == 26 and [1.0, 1.0, 1.0] in B
    big = np.zeros((5, 5, 5), bool)
    big[1:4, 1:4, 1:4] = True
    v5 = [np.arange(5.0)] * 3
    P5 = np.array(np.meshgrid(*v5, indexing="ij")).reshape(3, -1).T
    B = W.boundary_points({"_grids": {"volume": W.Grid([0, 1, 2], v5, P5, big.ravel())}})
    assert len(B) == 26 and [2.0, 2.0, 2.0] not in B.tolist()


class _M:
    def __init__(self, t):
        self.translation = np.asarray(t, float)

    def act(self, p):
        return self.translation + p


def _az(deg, r=1.0, c=(0.5, 0.0)):
    a = np.radians(deg)
    return [c[0] + r * np.cos(a), c[1] + r * np.sin(a), 0.3]


def test_opening_is_the_widest_gap_between_the_azimuths_of_joints_and_anchors(monkeypatch):
    monkeypatch.undo()  # the real opening_deg
    seen = []
    oMi = [_M(_az(300)), _M(_az(0)), _M(_az(90)), _M(_az(200)), _M(_az(310, r=0.005)), _M(_az(120, r=0.02))]
    data = SimpleNamespace(oMi=oMi, oMf={7: _M(_az(250, r=0.5))})
    rd = SimpleNamespace(data=data)
    model = SimpleNamespace(njoints=6)

    def ik(robot, rd_, x):
        assert robot is rob and rd_ is rd
        seen.append(list(x))
        return None, "q"

    def fk(m, d, q):
        assert m is model and d is data
        seen.append(q)

    def frames(m, d):
        assert m is model and d is data
        seen.append("frames")
    monkeypatch.setattr(W.K, "inverse_kinematics", ik)
    monkeypatch.setattr(W, "pin", SimpleNamespace(forwardKinematics=fk, updateFramePlacements=frames))

    def link(name, xyz):
        return SimpleNamespace(link=name, xyz=xyz)
    closures = [SimpleNamespace(spec=SimpleNamespace(link1=link("world", _az(270)), link2=link("l", _az(250, r=0.5, c=(0, 0)))))]
    rob = SimpleNamespace(create_data=lambda: rd, model=model, task_names=("y", "x"),
                          closures=closures, frame_id=lambda name: {"l": 7}[name])
    # azimuths 0, 90, 120, 200, 250 (the universe at 300, the world anchor at 270, the point at 5 mm ignored)
    assert W.opening_deg(rob, [0.0, 0.5, 0.0]) == pytest.approx(110.0)
    assert seen == [[0.0, 0.5, 0.0], "q", "frames"]
    rob.model.njoints, rob.closures = 3, []  # two points: 0 and 90, gap 270
    assert W.opening_deg(rob, [0.0, 0.5, 0.0]) == pytest.approx(270.0)
    rob.model.njoints = 2  # one point
    assert W.opening_deg(rob, [0.0, 0.5, 0.0]) == 360.0


def test_plot_draws_one_panel_per_slice_and_the_other_robot_as_a_red_contour(monkeypatch, tmp_path):
    figs = []
    monkeypatch.setattr(W, "finish_figure", lambda fig, path: figs.append((fig, path)))
    a = W.analyse(disk(), 7, z_levels=[None, None, None], slice_box=([-1.2, -0.8], [1.2, 0.8]))
    b = W.analyse(disk(0.5, name="small"), 7, z_levels=[None], slice_box=([-0.6, -0.4], [0.6, 0.4]))
    c = W.analyse(disk(0.5, name="small2"), 7, z_levels=[None])
    W.plot([a, b, c], tmp_path / "f.png")
    fig, path = figs[0]
    assert path == tmp_path / "f.png"
    panels = fig.axes
    assert len(panels) == 4  # three slices and the colour bar
    assert fig._suptitle.get_text() == ("constant-orientation workspace slices: disk (colour) vs small, small2 "
                                        "(red boundary)")
    assert fig._suptitle.get_fontsize() == 10 and panels[0].title.get_fontsize() == 9
    assert list(fig.get_size_inches()) == pytest.approx([3.2 * 3, 3.4]) and fig.dpi == 100
    w = [p.get_position().width for p in panels[:3]]
    assert w[2] < 0.95 * w[0] and w[1] == pytest.approx(w[0])  # the colour bar beside the last panel
    ax = panels[0]
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]" and ax.get_title() == "disk"
    (im,) = ax.get_images()
    g = a["_grids"]["slices"][0]
    assert list(im.get_extent()) == [g.values[0][0], g.values[0][-1], g.values[1][0], g.values[1][-1]]
    D = np.asarray(im.get_array())
    np.testing.assert_array_equal(np.isnan(D), ~g.reachable.reshape(g.shape).T)
    assert im.get_clim()[0] == 0 and im.get_cmap().name == "viridis" and im.origin == "lower"
    assert len(ax.collections) == 2 and len(panels[1].collections) == 0  # the others have one slice
    cs = ax.collections[0]
    assert list(cs.levels) == [0.5] and cs.get_linewidth()[0] == 1.2
    np.testing.assert_allclose(cs.get_edgecolor()[0], [1, 0, 0, 1])
    gb = b["_grids"]["slices"][0]
    V = np.vstack([p.vertices for p in cs.get_paths() if len(p.vertices)])
    assert gb.values[0][0] <= V[:, 0].min() and V[:, 0].max() <= gb.values[0][-1] and V[:, 0].max() > 0.45
    assert gb.values[1][0] <= V[:, 1].min() and V[:, 1].max() <= gb.values[1][-1]
    assert panels[3].get_ylabel() == "dexterity 1/cond(J)"
    figs.clear()
    W.plot([a, b], tmp_path / "h.png")  # two robots
    assert figs[0][0]._suptitle.get_text() == ("constant-orientation workspace slices: disk (colour) vs small "
                                               "(red boundary)")
    figs.clear()
    line = Fake("line", ("x",), ([0], [0.1]), lambda X: np.abs(X[:, 0]) <= 1,
                lambda X: np.ones((len(X), 1, 1)))
    out = W.analyse(line, 5)
    out["slices"][0]["level"] = {"z": 0.2, "w": 1.0}
    W.plot([out], tmp_path / "g")
    fig, _ = figs[0]
    assert len(fig.axes) == 1 and fig.axes[0].get_title() == "z = 0.200, w = 1.000" and len(fig.axes[0].lines) == 1
    (ln,) = fig.axes[0].lines
    g = out["_grids"]["slices"][0]
    np.testing.assert_array_equal(ln.get_xdata(), g.values[0])
    np.testing.assert_array_equal(ln.get_ydata(), g.reachable.astype(float))
    assert fig._suptitle.get_text() == "constant-orientation workspace slices: line"
