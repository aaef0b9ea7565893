"""Tests that kill the mutants `mutmut run` found surviving in the core modules (issue 11; the set and
the command are in pyproject.toml [tool.mutmut]). Each states a behaviour, checked against a hand value
or an exact message, that a plausible one-token bug changes."""
import re

import numpy as np
import pytest

from parallel_dyn import InputError, metrics as M

# --- metrics: time-weighted forms away from t = 0, integer samples, exact messages ----------------------------
T5 = np.array([5.0, 5.5, 7.0, 8.0])  # non-uniform, starting at 5 s: t_N - t_1 = 3 s, not t_N + t_1


def test_time_weighted_metrics_off_zero():
    e = np.array([1.0, 1.0, 3.0, 3.0])  # trapezoids: integral e^2 = 0.5 * 1 + 1.5 * 5 + 1 * 9 = 17
    assert M.rms(e, t=T5) == pytest.approx(np.sqrt(17 / 3), rel=1e-14)
    two = np.column_stack([e, -2 * e])
    np.testing.assert_allclose(M.rms(two, t=T5), [np.sqrt(17 / 3), 2 * np.sqrt(17 / 3)], rtol=1e-14)
    assert M.rmsj(two, unit="rad", t=T5) == pytest.approx(np.sqrt(5 * 17 / 3), rel=1e-14)
    x = np.column_stack([e * 1e-3, e * 1e-3, e * 1e-3, e])  # mm-sized translations, s in rad
    assert M.rmsc(x, s_unit="rad", t=T5) == pytest.approx(np.sqrt(4 * 17 / 3), rel=1e-14)
    assert M.rmsc_translation(x, t=T5) == pytest.approx(np.sqrt(3 * 17 / 3), rel=1e-14)
    ce = M.control_effort(T5, e)
    assert ce.integral_sq.shape == ce.rms.shape == (1,)  # one actuator: per-actuator arrays of one
    assert ce.duration == 3.0 and ce.total == pytest.approx(17.0) and ce.rms_total == pytest.approx(np.sqrt(17 / 3))
    assert M.iae(T5, -e).sum == pytest.approx(0.5 * 1 + 1.5 * 2 + 1 * 3)


def test_two_samples_integrate_and_one_column_is_a_column():
    assert M.iae([0.0, 2.0], [1.0, 3.0]).sum == 4.0  # the fewest samples that integrate
    assert M.control_effort([1.0, 2.0], [[2.0], [2.0]]).rms.tolist() == [2.0]
    np.testing.assert_array_equal(M.max_abs([[0.5], [-1.5]]), [1.5])
    assert isinstance(M.max_abs([0.5, -1.5]), float)
    assert M.rmsc_translation(np.zeros((2, 3))) == 0.0  # exactly three columns are enough


def test_integer_samples_are_read_as_floats():
    """Encoder counts arrive as small integers; their squares must not wrap around."""
    counts = np.array([100, -100, 100], dtype=np.int8)
    assert M.rms(counts) == 100.0
    assert M.max_abs(counts) == 100.0
    assert M.control_effort(np.array([0, 1, 2], dtype=np.int8), counts).total == pytest.approx(20000.0)


BAD = [
    (lambda: M.rms(np.zeros((3, 0))), "rms: e: expected samples as an (N,) or (N, n) array with N >= 1, got shape (3, 0)"),
    (lambda: M.rms([]), "rms: e: expected samples as an (N,) or (N, n) array with N >= 1, got shape (0,)"),
    (lambda: M.max_abs([[1.0, np.nan], [np.inf, 0.0], [0.0, 0.0]]), "max_abs: e: non-finite value(s) in sample(s) [0, 1]"),
    (lambda: M.rms(np.r_[np.zeros(3), np.full(12, np.nan)]),
     "rms: e: non-finite value(s) in sample(s) [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]"),
    (lambda: M.rms([1.0, 2.0], t=[0.0, 1.0, 2.0]), "rms: t: expected a vector of 2 instants (one per sample), got shape (3,)"),
    (lambda: M.iae([0.0], [1.0]), "iae: t: need at least 2 samples to integrate over time, got 1"),
    (lambda: M.iae([0.0, np.nan, 1.0, np.inf], np.zeros(4)), "iae: t: non-finite instant(s) at index [1, 3]"),
    (lambda: M.iae([0.0, 1.0, 3.0, 2.0, 2.0], np.zeros(5)),
     "iae: t: instants must be strictly increasing (first offence at index 3)"),
    (lambda: M.iae([0.0, 0.5, 1.4, 2.0], np.zeros((4, 0))), "iae: e: expected samples as an (N,) or (N, n) array"),
    (lambda: M.control_effort([0.0, 1.0], np.zeros(3)), "control_effort: t: expected a vector of 3 instants"),
    (lambda: M.control_effort([0.0, 1.0], [np.nan, 0.0]), "control_effort: tau: non-finite value(s) in sample(s) [0]"),
    (lambda: M.rmsj(np.zeros(3), unit="grad"), "rmsj: unknown unit 'grad'; use one of rad, deg"),
    (lambda: M.rmsj([np.nan], unit="rad"), "rmsj: e_q: non-finite value(s) in sample(s) [0]"),
    (lambda: M.rmsj(np.zeros(2), t=[0.0, 0.0]), "rms: t: instants must be strictly increasing (first offence at index 1)"),
    (lambda: M.rmsc(np.zeros((3, 3))), "rmsc: e_x: expected an (N, 4) array, got shape (3, 3)"),
    (lambda: M.rmsc(np.zeros((2, 4)), s_unit="mm"), "rmsc s_unit: unknown unit 'mm'; use one of rad, deg"),
    (lambda: M.rmsc(np.zeros((2, 4)), length_unit="km"), "rmsc length_unit: unknown unit 'km'; use one of m, mm"),
    (lambda: M.rmsc(np.zeros((2, 4)), t=[0.0, -1.0]), "rms: t: instants must be strictly increasing"),
    (lambda: M.rmsc_translation(np.zeros((3, 2))), "rmsc_translation: e_x: expected at least 3 columns, got shape (3, 2)"),
    (lambda: M.rmsc_translation(np.zeros((2, 3)), length_unit=None), "rmsc_translation length_unit: unknown unit None"),
    (lambda: M.rmsc_translation(np.zeros((2, 3)), t=[1.0]), "rms: t: expected a vector of 2 instants"),
    (lambda: M.iae([0.0, 1.0], [0.0, np.inf]), "iae: e: non-finite value(s) in sample(s) [1]"),
    (lambda: M.max_abs(np.zeros((0, 2))), "max_abs: e: expected samples as an (N,) or (N, n) array with N >= 1"),
    (lambda: M.control_effort([2.0, 1.0], [0.0, 1.0]), "control_effort: t: instants must be strictly increasing"),
]


@pytest.mark.parametrize("call,words", BAD, ids=[f"metric-{k}" for k in range(len(BAD))])
def test_metric_input_errors_name_the_metric_and_the_argument(call, words):
    with pytest.raises(InputError) as e:
        call()
    assert str(e.value).startswith(words), str(e.value)


# --- description: exact messages of every refusal, and the defaults ---------------------------------------
from parallel_dyn import registry  # noqa: E402
from parallel_dyn.description import MAX_TREE_DEPTH, check_tree_depth, parse  # noqa: E402
from parallel_dyn.errors import DescriptionError  # noqa: E402

FOURBAR = (registry.urdf_dir() / "fourbar.urdf").read_text()
SRC = "dir/bar.urdf"


def _edit(pattern, repl, text=FOURBAR):
    new = re.sub(pattern, repl, text, count=1, flags=re.S)
    assert new != text, pattern
    return new


TRANSMISSION = re.search(r"<transmission .*?</transmission>", FOURBAR, re.S)[0]
DESCRIPTION_ERRORS = [
    (_edit(r"<robot ", "<robox "), "not well-formed XML"),
    (_edit(r"<robot [^>]*>(.*)</robot>", r"<model>\1</model>"),
     "dir/bar.urdf: root element is <model>, expected <robot>"),
    (_edit(r"</transmission>", "</transmission>" + TRANSMISSION),
     "dir/bar.urdf: <transmission name='crank_transmission'>: duplicate transmission name"),
    (_edit(r"</transmission>", "</transmission>" + TRANSMISSION.replace('name="crank_transmission"', 'name="t2"')),
     "dir/bar.urdf: <transmission name='t2'>: joint 'crank_joint' is actuated twice"),
    (_edit(r'(<transmission name="crank_transmission">.*?)(<joint name="crank_joint">)', r'\1<joint name="rocker_joint"/>\2'),
     "dir/bar.urdf: <transmission name='crank_transmission'>: expected exactly one <joint>, found 2"),
    (_edit(r'(<joint name="crank_joint" type=")revolute', r"\1continuous"),
     "dir/bar.urdf: <transmission name='crank_transmission'>: joint 'crank_joint' is 'continuous'; an actuated joint "
     "must be a revolute (with limits) or prismatic joint"),
    (_edit(r'<loop_closure name="loop"', "<loop_closure"), "dir/bar.urdf: <loop_closure> without a 'name' attribute"),
    (_edit(r"(<loop_closure .*?</loop_closure>)", r"\1\1"), "dir/bar.urdf: <loop_closure name='loop'>: duplicate closure name"),
    (_edit(r'<link1 link="coupler"', '<link1 link="world"'),
     "dir/bar.urdf: <loop_closure name='loop'>: link1 must be a robot link; put 'world' in link2"),
    (_edit(r'<link2 link="rocker"', "<link2"), "dir/bar.urdf: <loop_closure name='loop'>/<link2>: missing attribute 'link'"),
    (_edit(r'(<link2 link="rocker" rpy=")[^"]*', r"\g<1>0 x 0"),
     "dir/bar.urdf: <loop_closure name='loop'>/<link2> rpy: expected 3 numbers, got '0 x 0'"),
    (_edit(r'<loop_closure name="loop"', '<loop_closure name="loop" axis_length="0"'),
     "dir/bar.urdf: <loop_closure name='loop'>: axis_length must be > 0, got 0.0"),
    (_edit(r'<loop_closure name="loop"', '<loop_closure name="loop" axis_length="a b"'),
     "dir/bar.urdf: <loop_closure name='loop'> axis_length: expected 1 numbers, got 'a b'"),
    (_edit(r'coordinates=""', 'coordinates="x spin"'), "dir/bar.urdf: <task>: coordinate 'spin' is not one of"),
    (_edit(r'coordinates=""', 'coordinates="x x"'), "dir/bar.urdf: <task>: duplicate coordinate names ('x', 'x', 'phi')"),
    (_edit(r'<joint_coordinate joint="rocker_joint" name="phi"', '<joint_coordinate joint="ghost" name="phi"'),
     "dir/bar.urdf: <task>/<joint_coordinate name='phi'>: unknown joint 'ghost'"),
    (_edit(r'(<joint name="rocker_joint" type=")revolute', r"\1continuous"),
     "dir/bar.urdf: <task>/<joint_coordinate joint='rocker_joint'>: a continuous joint has no scalar position; use a "
     "revolute joint with limits"),
    (_edit(r'scale="1"', 'scale="1 2"'), "dir/bar.urdf: <joint_coordinate name='phi'> scale: expected 1 finite numbers"),
    (_edit(r"(<home>.*?</home>)", r"\1\1"), "dir/bar.urdf: more than one <home> element"),
    (_edit(r'<home>\s*<joint name="crank_joint"', '<home><joint name="nojoint"'),
     "dir/bar.urdf: <home>/<joint name='nojoint'>: unknown joint"),
    (_edit(r'<home>\s*<joint name="crank_joint" value="0.3"/>', '<home><joint name="crank_joint" value="x"/>'),
     "dir/bar.urdf: <home>/<joint name='crank_joint'> value: expected 1 numbers, got 'x'"),
    (_edit(r'(<joint name="coupler_joint" type=")revolute', r"\1continuous"),
     "dir/bar.urdf: <home>/<joint name='coupler_joint'>: continuous joints are not supported here"),
]


@pytest.mark.parametrize("text,words", DESCRIPTION_ERRORS, ids=[f"description-{k}" for k in range(len(DESCRIPTION_ERRORS))])
def test_description_errors_name_the_file_and_the_element(text, words):
    with pytest.raises(DescriptionError) as e:
        parse(text, SRC)
    assert str(e.value).startswith(words) or words in str(e.value), str(e.value)


def test_description_defaults_and_what_is_read():
    d = parse(_edit(r'<robot name="fourbar"', "<robot").encode(), "dir/bar.urdf")  # bytes, no name
    assert d.name == "bar" and d.source == "dir/bar.urdf"
    assert parse(FOURBAR, SRC).name == "fourbar"
    jc, = d.task.joint_coordinates
    assert (jc.name, jc.joint, jc.scale) == ("phi", "rocker_joint", 1.0)
    text = _edit(r'<joint_coordinate joint="rocker_joint" name="phi" scale="1"/>', '<joint_coordinate joint="rocker_joint"/>')
    jc, = parse(text, SRC).task.joint_coordinates
    assert (jc.name, jc.scale) == ("rocker_joint", 1.0)  # name: the joint's; scale 1
    text = _edit(r'<link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>', '<link1 link="coupler" rpy="0.1 0.2 0.3"/>')
    text = _edit(r'<link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>', '<link2 link="world" xyz="1 2 3"/>', text)
    c, = parse(text, SRC).closures
    assert (c.link1.rpy, c.link1.xyz) == ((0.1, 0.2, 0.3), (0.0, 0.0, 0.0))
    assert (c.link2.link, c.link2.rpy, c.link2.xyz) == ("world", (0.0, 0.0, 0.0), (1.0, 2.0, 3.0))
    assert c.axis_length == 0.1  # the default
    c, = parse(_edit(r'<loop_closure name="loop"', '<loop_closure name="loop" axis_length="0.25"'), SRC).closures
    assert c.axis_length == 0.25
    no_home = parse(_edit(r"<home>.*?</home>", ""), SRC)
    assert no_home.home.joints == ()
    home = parse(FOURBAR, SRC).home.joints
    assert [(n, v) for n, v in home][0] == ("crank_joint", (0.3,))
    assert parse(FOURBAR, SRC).actuated_joints == ("crank_joint",)


def test_tree_depth_limit_is_inclusive_and_names_the_source():
    def chain(n):
        return "<robot>" + "".join(f'<link name="l{i}"/>' for i in range(n + 1)) + "".join(
            f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>' for i in range(n)) + "</robot>"
    check_tree_depth(chain(MAX_TREE_DEPTH), "ok.urdf")  # exactly the limit: accepted
    check_tree_depth(chain(MAX_TREE_DEPTH).encode(), "ok.urdf")
    with pytest.raises(DescriptionError, match=rf"^deep.urdf: the kinematic tree is {MAX_TREE_DEPTH + 1} joints deep "
                                               rf"\(root to link 'l{MAX_TREE_DEPTH + 1}'\); at most {MAX_TREE_DEPTH}"):
        check_tree_depth(chain(MAX_TREE_DEPTH + 1), "deep.urdf")
    with pytest.raises(DescriptionError, match=r"^bad.urdf: not well-formed XML"):
        check_tree_depth("<robot>", "bad.urdf")


def test_description_lists_the_links_and_joints():
    d = parse(FOURBAR, SRC)
    assert d.links == ("base", "crank", "coupler", "rocker")
    assert d.joints == ("crank_joint", "coupler_joint", "rocker_joint")


def _tree(joints, links):
    from lxml import etree
    return etree.fromstring("<robot>" + "".join(f'<link name="{n}"/>' for n in links) + "".join(
        f'<joint name="{p}_{c}" type="fixed"><parent link="{p}"/><child link="{c}"/></joint>' for p, c in joints)
        + "</robot>")


def test_tree_depth_of_odd_trees():
    from parallel_dyn.description import tree_depth
    assert tree_depth(_tree([], ["only"])) == (0, None)  # one link: no joint
    # a link with two parents is followed once; the deeper branch still counts (d -> e -> f)
    odd = _tree([("r", "d"), ("r", "a"), ("r", "b"), ("a", "c"), ("b", "c"), ("d", "e"), ("e", "f")], "rabcdef")
    assert tree_depth(odd) == (3, "f")
    import signal

    def hang(*_):
        raise TimeoutError("tree_depth did not return within 5 s: it follows the cycle forever")
    signal.signal(signal.SIGALRM, hang)
    signal.setitimer(signal.ITIMER_REAL, 5.0)
    try:
        assert tree_depth(_tree([("r", "a"), ("a", "b"), ("b", "a")], "rab")) == (2, "b")  # a cycle ends
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
    from lxml import etree
    half = etree.fromstring('<robot><link name="a"/><joint name="j" type="fixed"><parent link="a"/></joint></robot>')
    assert tree_depth(half) == (0, None)  # a joint without <child>: left to Pinocchio's parser to refuse
    check_tree_depth(odd, "odd.urdf")  # an lxml element is taken as it is
