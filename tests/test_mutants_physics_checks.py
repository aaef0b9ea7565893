"""Fast tests of parallel_dyn.physics_checks (mutation testing: pyproject.toml [tool.mutmut]).

Each states a documented rule of `check_urdf` / `inertia_problem` / `mass_outliers`, with the exact
message (file, link or joint, element, value) or a hand-computed boundary case on either side of a
tolerance."""
import warnings

import numpy as np
import pytest
from lxml import etree

from parallel_dyn import DescriptionError
from parallel_dyn import physics_checks as P

LINK_A = '<link name="a"/>'
AB = LINK_A + '<link name="b"/>'  # two links for a joint between them


def urdf(body):
    return f'<robot name="r">{body}</robot>'


def link(inner, name="a"):
    return f'<link name="{name}">{inner}</link>'


def inertial(mass="1", inertia='ixx="1" iyy="1" izz="1"', origin=""):
    mass_el = "" if mass is None else (f'<mass value="{mass}"/>' if mass != "noval" else "<mass/>")
    inertia_el = "" if inertia is None else f"<inertia {inertia}/>"
    return f"<inertial>{origin}{mass_el}{inertia_el}</inertial>"


def joint(jtype="revolute", inner="", name="j"):
    return (f'<joint name="{name}" type="{jtype}"><parent link="a"/><child link="b"/>{inner}</joint>')


def refused(text, source="m.urdf"):
    with pytest.raises(DescriptionError) as e:
        P.check_urdf(text, source)
    return str(e.value)


def accepted(text, source="m.urdf"):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert P.check_urdf(text, source) is None


# --- the messages name the file, the element and the bad text ----------------------------------------------

BAD = [
    (link(inertial(mass="-1")), "m.urdf: <link name='a'>: negative mass -1 kg"),
    (link(inertial(mass="-0.25")), "m.urdf: <link name='a'>: negative mass -0.25 kg"),
    (link(inertial(mass=None)), "m.urdf: <link name='a'>/<inertial>: no <mass> (omit <inertial> for a massless link)"),
    (link(inertial(mass="noval")), "m.urdf: <link name='a'>/<inertial>/<mass> value: missing"),
    (link(inertial(mass="nan")), "m.urdf: <link name='a'>/<inertial>/<mass> value: expected finite number(s), got 'nan'"),
    (link(inertial(mass="1 2")), "m.urdf: <link name='a'>/<inertial>/<mass> value: expected 1 number(s), got '1 2'"),
    (link(inertial(mass="one")), "m.urdf: <link name='a'>/<inertial>/<mass> value: expected 1 number(s), got 'one'"),
    (link(inertial(inertia='ixx="1" ixy="x" iyy="1" izz="1"')),
     "m.urdf: <link name='a'>/<inertia> ixy: expected 1 number(s), got 'x'"),
    (link(inertial(inertia='ixx="1" iyy="1" izz="inf"')),
     "m.urdf: <link name='a'>/<inertia> izz: expected finite number(s), got 'inf'"),
    (link(inertial(origin='<origin xyz="0 0"/>')),
     "m.urdf: <link name='a'>/<inertial>/<origin> xyz: expected 3 number(s), got '0 0'"),
    (link(inertial(origin='<origin rpy="0 nan 0"/>')),
     "m.urdf: <link name='a'>/<inertial>/<origin> rpy: expected finite number(s), got '0 nan 0'"),
    (link('<visual><origin xyz="nan 0 0"/></visual>'),
     "m.urdf: <link name='a'>/<visual>/<origin> xyz: expected finite number(s), got 'nan 0 0'"),
    (link('<collision><origin rpy="0 0 a"/></collision>'),
     "m.urdf: <link name='a'>/<collision>/<origin> rpy: expected 3 number(s), got '0 0 a'"),
    (link(inertial(inertia='ixx="1" iyy="1" izz="3"')),
     "m.urdf: <link name='a'>: inertia breaks the triangle inequality: principal moment 3 > 1 + 1 kg m^2 "
     "(no rigid body has it)"),
    (link(inertial(mass="0")), "m.urdf: <link name='a'>: mass 0 with a non-zero inertia "
     "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] kg m^2 (a massless body has no inertia)"),
    # joints (the second link exists so that the joint is a normal one)
    (AB + joint(inner='<axis xyz="0 0 0"/>'),
     "m.urdf: <joint name='j'>: joint axis is zero ('0 0 0'); give a direction"),
    (AB + joint("prismatic", '<axis xyz="0 0 0"/>'),
     "m.urdf: <joint name='j'>: joint axis is zero ('0 0 0'); give a direction"),
    (AB + joint("continuous", '<axis xyz="0 1e-13 0"/>'),
     "m.urdf: <joint name='j'>: joint axis is zero ('0 1e-13 0'); give a direction"),
    (AB + joint(inner='<axis xyz="0 1"/>'),
     "m.urdf: <joint name='j'>/<axis> xyz: expected 3 number(s), got '0 1'"),
    (AB + joint("fixed", '<origin xyz="0 inf 0"/>'),
     "m.urdf: <joint name='j'>/<origin> xyz: expected finite number(s), got '0 inf 0'"),
    (AB + joint(inner='<origin rpy="0 0"/>'),
     "m.urdf: <joint name='j'>/<origin> rpy: expected 3 number(s), got '0 0'"),
    (AB + joint(inner='<limit lower="a" upper="1"/>'),
     "m.urdf: <joint name='j'>/<limit> lower: expected 1 number(s), got 'a'"),
    (AB + joint(inner='<limit lower="0" upper="nan"/>'),
     "m.urdf: <joint name='j'>/<limit> upper: expected finite number(s), got 'nan'"),
    (AB + joint(inner='<limit effort="-1" velocity="1"/>'),
     "m.urdf: <joint name='j'>/<limit>: effort must be >= 0, got -1"),
    (AB + joint(inner='<limit effort="1" velocity="-2.5"/>'),
     "m.urdf: <joint name='j'>/<limit>: velocity must be >= 0, got -2.5"),
    (AB + joint(inner='<limit effort="x"/>'),
     "m.urdf: <joint name='j'>/<limit> effort: expected 1 number(s), got 'x'"),
    (AB + joint(inner='<limit velocity="1 2"/>'),
     "m.urdf: <joint name='j'>/<limit> velocity: expected 1 number(s), got '1 2'"),
    (AB + joint(inner='<limit lower="1" upper="-0.5"/>'),
     "m.urdf: <joint name='j'>/<limit>: lower 1 > upper -0.5 (inverted limits)"),
    (AB + joint("prismatic", '<limit lower="0.2" upper="0.1"/>'),
     "m.urdf: <joint name='j'>/<limit>: lower 0.2 > upper 0.1 (inverted limits)"),
]


@pytest.mark.parametrize("body,words", BAD)
def test_invalid_numbers_are_refused_with_file_element_and_text(body, words):
    assert refused(urdf(body)) == words


def test_the_first_bad_link_is_named_among_good_ones():
    good = link(inertial(), "good")
    assert refused(urdf(good + link(inertial(mass="-2"), "bad"))) == "m.urdf: <link name='bad'>: negative mass -2 kg"
    # a second link's inertial is checked too, whatever came first
    assert refused(urdf(good + link(inertial() + inertial(mass="-3"), "two"))) == \
        "m.urdf: <link name='two'>: negative mass -3 kg"


def test_the_default_source_and_malformed_xml():
    with pytest.raises(DescriptionError) as e:
        P.check_urdf(urdf(link(inertial(mass="-1"))))
    assert str(e.value) == "<string>: <link name='a'>: negative mass -1 kg"
    msg = refused("<robot><link></robot>")
    assert msg.startswith("m.urdf: not well-formed XML: ") and len(msg) > len("m.urdf: not well-formed XML: ")
    with pytest.raises(DescriptionError) as e:
        P.check_urdf(b"<robot")
    assert str(e.value).startswith("<string>: not well-formed XML: ")


def test_a_file_with_an_xml_declaration_is_read():
    """URDF files usually begin with <?xml ... encoding="UTF-8"?>; lxml refuses that in a str, not in bytes."""
    head = '<?xml version="1.0" encoding="UTF-8"?>\n'
    assert refused(head + urdf(link(inertial(mass="-1")))) == "m.urdf: <link name='a'>: negative mass -1 kg"
    accepted(head + urdf(link(inertial())))


def test_bytes_and_an_lxml_root_are_read_like_text():
    bad = urdf(link(inertial(mass="-1")))
    assert refused(bad.encode()) == "m.urdf: <link name='a'>: negative mass -1 kg"
    assert refused(etree.fromstring(bad)) == "m.urdf: <link name='a'>: negative mass -1 kg"
    accepted(etree.fromstring(urdf(link(inertial()))))


GOOD = [
    link(inertial(mass="0", inertia=None)),  # a massless link
    link(inertial(mass="0", inertia='ixx="0" iyy="0" izz="0"')),
    link(inertial(mass="2", inertia=None)),  # a point mass: zero inertia
    link(inertial(mass="2", inertia='ixx="1" iyy="1"')),  # missing keys are 0: (1, 1, 0) is a flat plate
    link(inertial(inertia='ixx="1" iyy="1" izz="2"')),  # the triangle inequality holds with equality
    link(inertial(origin='<origin xyz="0.1 0 0"/>')),  # rpy missing: 0 0 0
    link(inertial(origin='<origin rpy="0.1 0 0"/>')),
    link('<visual><origin/></visual><collision><origin xyz="1 2 3" rpy="0 0 1"/></collision>'),
    link('<visual/>'),
    AB + joint("fixed", '<axis xyz="0 0 0"/><limit lower="1" upper="0" effort="-1"/>'),
    AB + joint("floating", '<axis xyz="0 0 0"/>'),
    AB + joint(),  # no axis: URDF's default 1 0 0
    AB + joint(inner='<axis xyz="0 0 0.5"/>'),  # not a unit vector: fine
    AB + joint(inner='<axis xyz="0 1e-9 0"/>'),
    AB + joint(inner='<axis xyz="1e-12 0 0"/>'),  # tiny but not zero (< 1e-12 is)
    AB + joint("prismatic", '<axis/>'),  # no xyz: 1 0 0
    AB + joint(inner='<limit lower="-1" upper="1" effort="0" velocity="0"/>'),
    AB + joint(inner='<limit lower="0.5" upper="0.5"/>'),  # equal bounds
    AB + joint(inner='<limit lower="2"/>'),  # one bound only
    AB + joint(inner='<limit upper="-2"/>'),
    AB + joint("continuous", '<limit lower="1" upper="-1"/>'),  # continuous: ignored
]


@pytest.mark.parametrize("body", GOOD)
def test_valid_numbers_load_without_error_or_warning(body):
    accepted(urdf(body))


# --- inertia_problem: each rule, on both sides of its tolerance ---------------------------------------------

def test_inertia_shape_and_finiteness():
    assert P.inertia_problem(np.eye(2), 1.0) == "inertia must be a finite 3x3 matrix, got [[1.0, 0.0], [0.0, 1.0]]"
    I = np.eye(3)
    I[1, 1] = np.nan
    assert P.inertia_problem(I, 1.0) == ("inertia must be a finite 3x3 matrix, got "
                                         "[[1.0, 0.0, 0.0], [0.0, nan, 0.0], [0.0, 0.0, 1.0]]")
    I[1, 1] = -np.inf
    assert P.inertia_problem(I, 0.0).startswith("inertia must be a finite 3x3 matrix")
    assert P.inertia_problem(np.eye(3).tolist(), 1.0) is None  # nested lists are read as a matrix
    # integers are read as floats [kg m^2], and named so
    assert P.inertia_problem([[1, 1, 0], [0, 1, 0], [0, 0, 1]], 1) == (
        "inertia is not symmetric: [[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]")
    assert P.inertia_problem([[0, 0, 0], [0, 0, 0], [0, 0, 1]], 0) == (
        "mass 0 with a non-zero inertia [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]] kg m^2 "
        "(a massless body has no inertia)")


def test_symmetry_within_the_relative_tolerance():
    I = np.eye(3)
    I[0, 1] = 0.1
    assert P.inertia_problem(I, 1.0) == "inertia is not symmetric: [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"
    I[0, 1] = 0.5e-9  # printed decimals: within 1e-9 x the largest entry
    assert P.inertia_problem(I, 1.0) is None
    I[0, 1] = 1e-9  # exactly the tolerance: still rounding
    assert P.inertia_problem(I, 1.0) is None
    I[0, 1] = 2e-9
    assert P.inertia_problem(I, 1.0).startswith("inertia is not symmetric")
    # the tolerance is relative: a small body's asymmetry of 1 % is refused
    tiny = 1e-12 * np.eye(3)
    tiny[2, 0] = 1e-14
    assert P.inertia_problem(tiny, 1e-3).startswith("inertia is not symmetric")
    big = 1e6 * np.eye(3)
    big[1, 2] = 1e-4  # 1e-10 relative: rounding
    big[2, 1] = 0.0
    assert P.inertia_problem(big, 1.0) is None


def test_a_massless_body_has_no_inertia():
    assert P.inertia_problem(np.zeros((3, 3)), 0.0) is None
    assert P.inertia_problem(1e-20 * np.eye(3), 0.0) == (
        "mass 0 with a non-zero inertia [[1e-20, 0.0, 0.0], [0.0, 1e-20, 0.0], [0.0, 0.0, 1e-20]] kg m^2 "
        "(a massless body has no inertia)")
    # zero mass with an indefinite or triangle-breaking inertia is named as a massless body's inertia
    assert P.inertia_problem(np.diag([-1.0, 1.0, 1.0]), 0.0).startswith("mass 0 with a non-zero inertia")
    assert P.inertia_problem(np.diag([1.0, 1.0, 5.0]), 0.0).startswith("mass 0 with a non-zero inertia")
    assert P.inertia_problem(np.zeros((3, 3)), 1.0) is None  # a point mass


def test_positive_semi_definite_within_the_tolerance():
    assert P.inertia_problem(np.diag([2.0, -1.0, 2.0]), 1.0) == (
        "inertia is not positive semi-definite (principal moments [-1.0, 2.0, 2.0] kg m^2)")
    assert P.inertia_problem(np.diag([1.0, 1.0, -0.5e-9]), 1.0) is None  # rounding of a flat plate
    assert P.inertia_problem(np.diag([1.0, 1.0, -2e-9]), 1.0).startswith("inertia is not positive semi-definite")
    assert P.inertia_problem(np.diag([1.0, 1.0, -1e-9]), 1.0) is None  # exactly the tolerance, 1e-9 x 1
    # the tolerance scales with the largest entry: -1e-9 is rounding next to moments of 4 (tolerance 4e-9)
    assert P.inertia_problem(np.diag([4.0, 4.0, -1e-9]), 1.0) is None
    assert P.inertia_problem(np.diag([0.25, 0.25, -1e-9]), 1.0).startswith("inertia is not positive semi-definite")
    # off-diagonal terms: eigenvalues 1 +- 2 = -1, 3 (and 1)
    I = np.array([[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert P.inertia_problem(I, 1.0).startswith("inertia is not positive semi-definite (principal moments [-1.0")


def test_triangle_inequality_within_the_tolerance():
    assert P.inertia_problem(np.diag([1.0, 3.0, 1.0]), 1.0) == (
        "inertia breaks the triangle inequality: principal moment 3 > 1 + 1 kg m^2 (no rigid body has it)")
    assert P.inertia_problem(np.diag([0.5, 0.25, 1.0]), 1.0) == (
        "inertia breaks the triangle inequality: principal moment 1 > 0.25 + 0.5 kg m^2 (no rigid body has it)")
    assert P.inertia_problem(np.diag([1.0, 1.0, 2.0]), 1.0) is None  # a flat plate: equality
    assert P.inertia_problem(np.diag([1.0, 1.0, 2.0 + 1e-9]), 1.0) is None  # rounding (2e-9 allowed at scale 2)
    assert P.inertia_problem(np.diag([1.0, 1.0, 2.0 + 1e-8]), 1.0).startswith("inertia breaks the triangle")
    assert P.inertia_problem(np.diag([2.0, 3.0, 4.0]), 1.0) is None
    b = 1.0 - 1e-9  # 1 = 0 + b + 1e-9 x 1 exactly in floating point: at the tolerance, accepted
    assert 0.0 + b + 1e-9 == 1.0
    assert P.inertia_problem(np.diag([0.0, b, 1.0]), 1.0) is None
    # a uniform rod, m l^2 / 12 about two axes, zero about its own: fine
    assert P.inertia_problem(np.diag([1 / 12, 1 / 12, 0.0]), 1.0) is None


# --- mass outliers ---------------------------------------------------------------------------------------------

def test_mass_outliers_against_the_median_of_the_other_links():
    assert P.mass_outliers({"a": 1.0, "b": 1.0, "c": 1001.0}) == {"c": 1001.0}
    assert P.mass_outliers({"a": 1.0, "b": 1.0, "c": 1000.0}) == {}  # exactly 1000 x: not more
    # the median, not the mean: others of d are 1, 1, 4 (median 1, mean 2)
    assert P.mass_outliers({"a": 1.0, "b": 1.0, "c": 4.0, "d": 1500.0}) == {"d": 1500.0}
    assert P.mass_outliers({"a": 5.0}) == {}  # no other link to compare with
    assert P.mass_outliers({}) == {}
    assert P.mass_outliers({"a": 2.0, "b": 3000.0, "c": 2500.0}) == {}  # two heavy links: median of others high


def test_dummy_frames_are_not_counted():
    assert P.mass_outliers({"frame": 1e-6, "body": 1.0}) == {}  # 1e-6 kg and lighter: not counted
    assert P.mass_outliers({"frame": 0.0, "body": 1.0}) == {}
    assert P.mass_outliers({"frame": 2e-6, "body": 1.0}) == {"body": 1.0}  # 1 kg > 1000 x 2e-6 kg
    assert P.mass_outliers({"frame": 1e-7, "a": 1.0, "b": 1.0, "c": 1500.0}) == {"c": 1500.0}


def test_outlier_warning_names_file_links_masses_and_median():
    links = (link(inertial(mass="1e-7", inertia=None), "f") + link(inertial(mass="1e-6", inertia=None), "g")
             + link(inertial(mass="1"), "a")
             + link(inertial(mass="2"), "b") + link(inertial(mass="3000"), "heavy") + '<link name="none"/>')
    with pytest.warns(P.PhysicsWarning) as rec:
        P.check_urdf(urdf(links), "w.urdf")
    assert len(rec) == 1
    # median of the counted masses 1, 2, 3000 (the frames of 1e-7 and 1e-6 kg are left out): 2 kg
    assert str(rec[0].message) == ("w.urdf: implausible link mass(es) 'heavy' 3000 kg (more than 1000 x the median "
                                   "link mass 2 kg): they dominate the dynamics; check the description")


def test_two_outliers_are_listed_in_one_warning():
    links = "".join(link(inertial(mass=m), n) for n, m in
                    [("a", "1"), ("b", "1"), ("c", "1"), ("d", "1"), ("x", "5000"), ("y", "1234567")])
    with pytest.warns(P.PhysicsWarning) as rec:
        P.check_urdf(urdf(links), "w.urdf")
    assert len(rec) == 1
    assert str(rec[0].message) == ("w.urdf: implausible link mass(es) 'x' 5000 kg, 'y' 1.235e+06 kg (more than 1000 x "
                                   "the median link mass 1 kg): they dominate the dynamics; check the description")
