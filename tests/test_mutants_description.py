"""Fast tests of parallel_dyn.description (mutation testing: pyproject.toml [tool.mutmut]).

A small synthetic robot (a chain base - a - b - c - d of revolute, revolute, prismatic and revolute joints)
with one extension element at a time: every refusal is checked by its exact message (file, element,
offending value) and every accepted element by the data parse() returns for it, as the format
(docs/description-format.md) specifies."""
import pytest
from lxml import etree

from parallel_dyn.description import (Anchor, ClosureSpec, MAX_TREE_DEPTH, PhaseSpec, check_tree_depth, parse,
                                      tree_depth)
from parallel_dyn.errors import DescriptionError

SRC = "dir/toy.urdf"
LINKS = ("base", "a", "b", "c", "d")
TREE = ('<link name="base"/>'
        '<link name="a"><inertial><mass value="2.5"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>'
        '<link name="b"/>'
        '<link name="c"><inertial><mass value="0.5"/></inertial></link>'
        '<link name="d"/>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>'
        '<limit lower="-1.5" upper="2" effort="1" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>'
        '<limit upper="0.5" effort="1" velocity="1"/></joint>'
        '<joint name="j3" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>'
        '<limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>'
        '<joint name="j4" type="revolute"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/></joint>')
TASK = '<task link="d" coordinates="x y"/>'


def robot(extra="", task=TASK, tree=TREE, head='<robot name="toy">'):
    return f"{head}{tree}{extra}{task}</robot>"


def refused(text, source=SRC):
    with pytest.raises(DescriptionError) as e:
        parse(text, source)
    return str(e.value)


def tr(joint="j1", name="t1", inner=""):
    return f'<transmission name="{name}"><joint name="{joint}"/>{inner}</transmission>'


def closure(name="loop", ctype="spherical", l1='link="d"', l2='link="world"', attrs=""):
    return f'<loop_closure name="{name}" type="{ctype}"{attrs}><link1 {l1}/><link2 {l2}/></loop_closure>'


# --- the plain robot -----------------------------------------------------------------------------------------------

def test_the_plain_robot():
    d = parse(robot(tr()), SRC)
    assert d.name == "toy" and d.source == SRC
    assert d.links == LINKS and d.joints == ("j1", "j2", "j3", "j4")
    assert d.actuated_joints == ("j1",) and d.reductions == (1.0,)
    assert d.closures == () and d.every_closure() == () and d.all_closures == ()
    # revolute and prismatic joints, a missing bound None; j4 has no <limit>
    assert d.position_limits == (("j1", -1.5, 2.0), ("j2", None, 0.5), ("j3", 0.0, 0.3), ("j4", None, None))
    assert d.link_masses == (("base", 0.0), ("a", 2.5), ("b", 0.0), ("c", 0.5), ("d", 0.0))
    t, = d.tasks
    assert d.task is t and (t.link, t.coordinates, t.joint_coordinates, t.name) == ("d", ("x", "y"), (), "")
    assert t.names == ("x", "y")
    assert d.home.joints == () and d.armature == () and d.mimic == () and d.phases == ()
    assert d.frames == () and d.spherical_joints == () and d.runtime_pose_closures == ()
    assert parse(robot(), SRC).actuated_joints == ()  # no transmission: nothing actuated


def test_name_from_the_file_and_bytes():
    assert parse(robot(head="<robot>").encode(), "models/some_arm.urdf").name == "some_arm"
    assert parse(robot(head='<robot name="">'), "x/y/arm2.urdf").name == "arm2"
    assert parse('<?xml version="1.0" encoding="UTF-8"?>' + robot(), SRC).name == "toy"
    assert parse(robot(head="<robot>")).source == "<string>"


def test_a_link_mass_that_does_not_parse_reads_as_zero():
    tree = TREE.replace('<mass value="0.5"/>', '<mass value="half"/>')
    assert parse(robot(tree=tree), SRC).link_masses[3] == ("c", 0.0)
    tree = TREE.replace('<mass value="0.5"/>', "<mass/>")
    assert parse(robot(tree=tree), SRC).link_masses[3] == ("c", 0.0)
    tree = TREE.replace('lower="0" upper="0.3"', 'lower="zero" upper="x"')
    assert parse(robot(tree=tree), SRC).position_limits[2] == ("j3", 0.0, 0.0)  # physics_checks names it


# --- refusals: exact messages -------------------------------------------------------------------------------------

BAD = [
    ("<robot", "dir/toy.urdf: not well-formed XML: "),
    ('<model name="m">' + TREE + TASK + "</model>", "dir/toy.urdf: root element is <model>, expected <robot>"),
    (robot(task=""), "dir/toy.urdf: no <task> element (the task frame and its coordinates)"),
    # transmissions
    (robot(tr("j1") + tr("j1", "t1")), "dir/toy.urdf: <transmission name='t1'>: duplicate transmission name"),
    (robot(tr("j1") + tr("j1", "t2")), "dir/toy.urdf: <transmission name='t2'>: joint 'j1' is actuated twice"),
    (robot('<transmission name="t"><joint name="j1"/><joint name="j2"/></transmission>'),
     "dir/toy.urdf: <transmission name='t'>: expected exactly one <joint>, found 2"),
    (robot('<transmission name="t"></transmission>'), "dir/toy.urdf: <transmission name='t'>: expected exactly one <joint>, found 0"),
    (robot(tr("ghost")), "dir/toy.urdf: <transmission name='t1'>: unknown joint 'ghost'"),
    (robot(tr("j1", inner="<actuator><mechanicalReduction>0</mechanicalReduction></actuator>")),
     "dir/toy.urdf: <transmission name='t1'>/<mechanicalReduction>: must be non-zero"),
    (robot(tr("j1", inner="<actuator><mechanicalReduction>x</mechanicalReduction></actuator>")),
     "dir/toy.urdf: <transmission name='t1'>/<mechanicalReduction>: expected 1 numbers, got 'x'"),
    (robot(tr("j1", inner="<actuator><mechanicalReduction>nan</mechanicalReduction></actuator>")),
     "dir/toy.urdf: <transmission name='t1'>/<mechanicalReduction>: expected 1 finite numbers, got 'nan'"),
    (robot(tr("j1", inner="<actuator><mechanicalReduction>1 2</mechanicalReduction></actuator>")),
     "dir/toy.urdf: <transmission name='t1'>/<mechanicalReduction>: expected 1 finite numbers, got '1 2'"),
    # closures
    (robot(closure(ctype="ball")),
     "dir/toy.urdf: <loop_closure name='loop'>: type 'ball' is not one of ('spherical', 'weld', 'revolute')"),
    (robot(closure() + closure()), "dir/toy.urdf: <loop_closure name='loop'>: duplicate closure name"),
    (robot('<loop_closure type="weld"><link1 link="d"/><link2 link="world"/></loop_closure>'),
     "dir/toy.urdf: <loop_closure> without a 'name' attribute"),
    (robot(closure(l1='link="world"', l2='link="d"')),
     "dir/toy.urdf: <loop_closure name='loop'>: link1 must be a robot link; put 'world' in link2"),
    (robot(closure(l1='link="ghost"')), "dir/toy.urdf: <loop_closure name='loop'>/<link1>: unknown link 'ghost'"),
    (robot(closure(l2='frame="ghost"')),
     "dir/toy.urdf: <loop_closure name='loop'>/<link2>: unknown frame 'ghost' (not a link, a joint or a <frame>)"),
    (robot(closure(l2='link="d" frame="d"')), "dir/toy.urdf: <loop_closure name='loop'>/<link2>: give 'link' or 'frame', not both"),
    (robot(closure(l2='xyz="0 0 0"')), "dir/toy.urdf: <loop_closure name='loop'>/<link2>: missing attribute 'link' (or 'frame')"),
    (robot('<loop_closure name="loop" type="weld"><link1 link="d"/></loop_closure>'),
     "dir/toy.urdf: <loop_closure name='loop'>: missing <link2> child"),
    (robot(closure(l1='link="d" xyz="1 2"')), "dir/toy.urdf: <loop_closure name='loop'>/<link1> xyz: expected 3 finite numbers, got '1 2'"),
    (robot(closure(l1='link="d" xyz="1 2 inf"')),
     "dir/toy.urdf: <loop_closure name='loop'>/<link1> xyz: expected 3 finite numbers, got '1 2 inf'"),
    (robot(closure(l1='link="d" rpy="1 b 3"')), "dir/toy.urdf: <loop_closure name='loop'>/<link1> rpy: expected 3 numbers, got '1 b 3'"),
    (robot(closure(attrs=' axis_length="-0.1"')), "dir/toy.urdf: <loop_closure name='loop'>: axis_length must be > 0, got -0.1"),
    (robot(closure(attrs=' axis_length="0"')), "dir/toy.urdf: <loop_closure name='loop'>: axis_length must be > 0, got 0.0"),
    (robot(closure(attrs=' axis_length="nan"')),
     "dir/toy.urdf: <loop_closure name='loop'> axis_length: expected 1 finite numbers, got 'nan'"),
    (robot(closure(attrs=' pose="fixed"')), "dir/toy.urdf: <loop_closure name='loop'>: pose='fixed'; the only value is 'runtime'"),
    (robot(closure(l2='link="b"', attrs=' pose="runtime"')),
     "dir/toy.urdf: <loop_closure name='loop'>: pose='runtime' needs link2 'world' (the pose is a world pose)"),
    # frames
    (robot('<frame link="d"/>'), "dir/toy.urdf: <frame name=None>: a frame needs a name that no link, joint or other frame has"),
    (robot('<frame name="b" link="d"/>'), "dir/toy.urdf: <frame name='b'>: a frame needs a name that no link, joint or other frame has"),
    (robot('<frame name="j2" link="d"/>'), "dir/toy.urdf: <frame name='j2'>: a frame needs a name that no link, joint or other frame has"),
    (robot('<frame name="f" link="d"/><frame name="f" link="d"/>'),
     "dir/toy.urdf: <frame name='f'>: a frame needs a name that no link, joint or other frame has"),
    (robot('<frame name="f" link="ghost"/>'), "dir/toy.urdf: <frame name='f'>: unknown link 'ghost'"),
    (robot('<frame name="f" frame="g"/><frame name="g" link="d"/>'),
     "dir/toy.urdf: <frame name='f'>: unknown frame 'g' (not a link, a joint or a <frame>)"),  # in order
    (robot('<frame name="f" link="d" rpy="0 0"/>'), "dir/toy.urdf: <frame name='f'> rpy: expected 3 finite numbers, got '0 0'"),
    # tasks
    (robot(task='<task link="ghost" coordinates="x"/>'), "dir/toy.urdf: <task>: unknown link/frame 'ghost'"),
    (robot(task='<task name="t" coordinates="x"/>'), "dir/toy.urdf: <task name='t'>: unknown link/frame None"),
    (robot(task='<task link="d" frame="d" coordinates="x"/>'), "dir/toy.urdf: <task>: unknown link/frame 'd'"),
    (robot('<frame name="tip" link="d"/>', task='<task link="tip" coordinates="x"/>'),
     "dir/toy.urdf: <task>: unknown link/frame 'tip'"),  # link= names a link; a <frame> needs frame=
    (robot(task='<task link="d" coordinates="x spin"/>'),
     "dir/toy.urdf: <task>: coordinate 'spin' is not one of ('x', 'y', 'z', 'roll', 'pitch', 'yaw')"),
    (robot(task='<task link="d" coordinates="x x"/>'),
     "dir/toy.urdf: <task>: duplicate coordinate names ('x', 'x') (give each <task> a 'name' to prefix its coordinates)"),
    (robot(task='<task link="d" coordinates="x"/><task link="c" coordinates="x"/>'),
     "dir/toy.urdf: <task>: duplicate coordinate names ('x', 'x') (give each <task> a 'name' to prefix its coordinates)"),
    (robot(task='<task link="d" coordinates="x"><joint_coordinate joint="ghost" name="g"/></task>'),
     "dir/toy.urdf: <task>/<joint_coordinate name='g'>: unknown joint 'ghost'"),
    (robot(task='<task name="arm" link="d" coordinates="x"><joint_coordinate joint="j2" scale="two"/></task>'),
     "dir/toy.urdf: <joint_coordinate name=None> scale: expected 1 numbers, got 'two'"),
    (robot(task='<task link="d" coordinates="x"><joint_coordinate joint="j2" name="s" scale="inf"/></task>'),
     "dir/toy.urdf: <joint_coordinate name='s'> scale: expected 1 finite numbers, got 'inf'"),
    # home
    (robot("<home/><home/>"), "dir/toy.urdf: more than one <home> element"),
    (robot('<home><joint name="ghost" value="0"/></home>'), "dir/toy.urdf: <home>/<joint name='ghost'>: unknown joint"),
    (robot('<home><joint name="j1" value="0 1"/></home>'),
     "dir/toy.urdf: <home>/<joint name='j1'> value: expected 1 finite numbers, got '0 1'"),
    # armature
    (robot('<armature joint="ghost" value="1"/>'), "dir/toy.urdf: <armature joint='ghost'>: not a revolute, prismatic or spherical joint"),
    (robot('<armature value="1"/>'), "dir/toy.urdf: <armature joint=None>: not a revolute, prismatic or spherical joint"),
    (robot('<armature joint="j1" value="-0.5"/>'), "dir/toy.urdf: <armature joint='j1'>: value must be >= 0, got -0.5"),
    (robot('<armature joint="j1" value="x"/>'), "dir/toy.urdf: <armature joint='j1'> value: expected 1 numbers, got 'x'"),
    # phases
    (robot(closure("c1") + '<phase name="p" closures="c1 c9"/>'),
     "dir/toy.urdf: <phase name='p'>: unknown closure(s) ['c9']; closures are ['c1']"),
    (robot(closure("c1") + '<phase name="p" closures="c1 c1"/>'), "dir/toy.urdf: <phase name='p'>: a closure is listed twice"),
    (robot(closure("c1") + '<phase name="p" closures="c1"/><phase name="p" closures=""/>'),
     "dir/toy.urdf: <phase name='p'>: duplicate phase name"),
    (robot(closure("c1") + '<phase closures="c1"/>'), "dir/toy.urdf: <phase> without a 'name' attribute"),
    (robot(closure("c1") + '<phase name="p" closures="c1" default="true"/><phase name="q" closures="" default="true"/>'),
     "dir/toy.urdf: more than one <phase default=\"true\">: ['p', 'q']"),
]


@pytest.mark.parametrize("text,words", BAD, ids=[f"bad-{k}" for k in range(len(BAD))])
def test_refusals_name_the_file_the_element_and_the_value(text, words):
    msg = refused(text)
    if words.endswith("not well-formed XML: "):
        assert msg.startswith(words) and len(msg) > len(words)
    else:
        assert msg == words


def test_the_default_source_is_named():
    with pytest.raises(DescriptionError) as e:
        parse(robot(task=""))
    assert str(e.value) == "<string>: no <task> element (the task frame and its coordinates)"


# --- what is read -------------------------------------------------------------------------------------------------

def test_transmissions_and_reductions():
    d = parse(robot(tr("j3", "t3", "<actuator><mechanicalReduction>-25</mechanicalReduction></actuator>")
                    + '<transmission name="t1"><joint name="j1"><mechanicalReduction>3.5</mechanicalReduction></joint>'
                      '</transmission>'), SRC)
    assert d.actuated_joints == ("j3", "j1") and d.reductions == (-25.0, 3.5)  # in transmission order
    # unnamed transmissions are fine (no duplicate-name check on None); the actuator's reduction comes first
    two = ('<transmission><joint name="j1"/><actuator><mechanicalReduction>2</mechanicalReduction></actuator></transmission>'
           '<transmission><joint name="j2"><mechanicalReduction>4</mechanicalReduction></joint></transmission>')
    assert parse(robot(two), SRC).reductions == (2.0, 4.0)
    t = ('<transmission name="t"><joint name="j1"><mechanicalReduction>9</mechanicalReduction></joint>'
         '<actuator><mechanicalReduction>7</mechanicalReduction></actuator></transmission>')
    assert parse(robot(t), SRC).reductions == (7.0,)
    assert parse(robot(tr("j1", inner="<actuator/>")), SRC).reductions == (1.0,)


@pytest.mark.parametrize("jtype", ["continuous", "fixed"])
def test_an_actuated_joint_must_be_revolute_or_prismatic(jtype):
    tree = TREE.replace('<joint name="j4" type="revolute">', f'<joint name="j4" type="{jtype}">')
    assert refused(robot(tr("j4"), tree=tree)) == (
        f"dir/toy.urdf: <transmission name='t1'>: joint 'j4' is '{jtype}'; an actuated joint must be a revolute "
        f"(with limits) or prismatic joint")
    assert parse(robot(tr("j3")), SRC).actuated_joints == ("j3",)  # prismatic


def test_closures_and_anchors():
    text = robot(closure("c1", "weld", 'link="d" xyz="1 2 3" rpy="0.1 0.2 0.3"', 'link="world"')
                 + closure("c2", "revolute", 'frame="j2"', 'frame="tip" xyz="0 0 1"', ' axis_length="0.05"')
                 + '<frame name="tip" link="c" xyz="0.5 0 0"/>')
    d = parse(text, SRC)
    c1, c2 = d.closures
    assert c1 == ClosureSpec("c1", "weld", Anchor("d", (1.0, 2.0, 3.0), (0.1, 0.2, 0.3)), Anchor("world", (0.0,) * 3, (0.0,) * 3), 0.1)
    assert c2 == ClosureSpec("c2", "revolute", Anchor("j2", (0.0,) * 3, (0.0,) * 3), Anchor("tip", (0.0, 0.0, 1.0), (0.0,) * 3), 0.05)
    f, = d.frames
    assert (f.name, f.anchor) == ("tip", Anchor("c", (0.5, 0.0, 0.0), (0.0, 0.0, 0.0)))
    assert d.every_closure() == (c1, c2) and d.all_closures == ()
    # link1 may be a frame on a link (not 'world'); a frame may sit on a frame, a joint, a link or the world
    d = parse(robot('<frame name="f1" link="world" xyz="1 0 0"/><frame name="f2" frame="f1"/><frame name="f3" frame="j3"/>'
                    + closure("c", "spherical", 'frame="f3"', 'frame="f2"')), SRC)
    assert [fr.anchor.link for fr in d.frames] == ["world", "f1", "j3"] and d.closures[0].link1.link == "f3"
    # a spherical joint's name is a frame name too
    sph = '<spherical_joint name="ball" joints="j1 j2 j4"/>'
    tree = TREE.replace('<parent link="c"/><child link="d"/>', '<parent link="b"/><child link="d"/>')
    d = parse(robot(sph + '<frame name="f" frame="ball"/>', tree=tree), SRC)
    assert d.frames[0].anchor.link == "ball"


def test_mimic_joints_of_an_open_chain():
    tree = TREE.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/><mimic joint="j1" multiplier="-2" offset="0.5"/>')
    tree = tree.replace('<parent link="c"/><child link="d"/><axis xyz="1 0 0"/>',
                        '<parent link="c"/><child link="d"/><axis xyz="1 0 0"/><mimic joint="j1"/>')
    d = parse(robot(tr("j1"), tree=tree), SRC)
    assert d.mimic == (("j2", "j1", -2.0, 0.5), ("j4", "j1", 1.0, 0.0))  # defaults: multiplier 1, offset 0
    assert refused(robot(tr("j2"), tree=tree)) == (
        "dir/toy.urdf: <transmission> of joint 'j2': it mimics 'j1' (<mimic>) and has no coordinate of its own; "
        "actuate 'j1' instead")
    # in a closed chain a mimic joint must be declared independent
    msg = refused(robot(closure(), tree=tree))
    assert msg.startswith("dir/toy.urdf: joint(s) ['j2', 'j4'] have a <mimic>, which Pinocchio 4.1's constraint "
                          "algorithms do not support in a robot with loop closures: ")
    assert msg.endswith('declare them independent joints with <independent_mimic joints="..."/>')
    assert refused(robot(closure() + '<independent_mimic joints="j2"/>', tree=tree)).startswith(
        "dir/toy.urdf: joint(s) ['j4'] have a <mimic>")
    d = parse(robot(closure() + '<independent_mimic joints="j2 j4"/>' + tr("j2"), tree=tree), SRC)
    assert d.actuated_joints == ("j2",) and len(d.mimic) == 2  # independent: actuated as any joint
    d = parse(robot(closure() + '<independent_mimic joints="j2"/><independent_mimic joints="j4"/>', tree=tree), SRC)
    assert [m[0] for m in d.mimic] == ["j2", "j4"]
    assert refused(robot('<independent_mimic joints="j3 j1"/>', tree=tree)) == (
        "dir/toy.urdf: <independent_mimic>: 'j1' is not a joint with a <mimic>")  # the first in sorted order


MIMIC_BAD = [
    ('<mimic joint="ghost"/>', "dir/toy.urdf: <joint name='j2'> <mimic>: joint='ghost' is not a joint of this robot"),
    ('<mimic/>', "dir/toy.urdf: <joint name='j2'> <mimic>: joint=None is not a joint of this robot"),
    ('<mimic joint="j3"/>', "dir/toy.urdf: <joint name='j2'> <mimic>: a 'revolute' joint cannot mimic the 'prismatic' "
                            "joint 'j3' (both must be revolute, or both prismatic)"),
    ('<mimic joint="j1" multiplier="x"/>', "dir/toy.urdf: <joint name='j2'> <mimic> multiplier: expected 1 numbers, got 'x'"),
    ('<mimic joint="j1" offset="1 2"/>', "dir/toy.urdf: <joint name='j2'> <mimic> offset: expected 1 finite numbers, got '1 2'"),
]


@pytest.mark.parametrize("el,words", MIMIC_BAD)
def test_bad_mimic(el, words):
    assert refused(robot(tree=TREE.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/>' + el))) == words


def test_mimic_of_a_mimic_and_of_a_fixed_joint():
    tree = TREE.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/><mimic joint="j1"/>')
    tree = tree.replace('<parent link="c"/><child link="d"/><axis xyz="1 0 0"/>',
                        '<parent link="c"/><child link="d"/><axis xyz="1 0 0"/><mimic joint="j2"/>')
    assert refused(robot(tree=tree)) == ("dir/toy.urdf: <joint name='j4'> <mimic>: its joint 'j2' is itself a mimic joint; "
                                         "mimic the primary 'j1' directly")
    fixed = TREE.replace('<joint name="j4" type="revolute"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/>',
                         '<joint name="j4" type="fixed"><parent link="c"/><child link="d"/><mimic joint="j1"/>')
    assert refused(robot(tree=fixed)) == ("dir/toy.urdf: <joint name='j4'> <mimic>: a 'fixed' joint cannot mimic the "
                                          "'revolute' joint 'j1' (both must be revolute, or both prismatic)")
    cont = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="continuous">')
    cont = cont.replace('<parent link="c"/><child link="d"/><axis xyz="1 0 0"/>',
                        '<parent link="c"/><child link="d"/><axis xyz="1 0 0"/><mimic joint="j1"/>')
    assert refused(robot(tree=cont)).startswith("dir/toy.urdf: <joint name='j4'> <mimic>: a 'continuous' joint cannot mimic")
    cont2 = cont.replace('<joint name="j1" type="revolute">', '<joint name="j1" type="continuous">')
    assert parse(robot(tree=cont2), SRC).mimic == (("j4", "j1", 1.0, 0.0),)
    pri = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="prismatic">')
    pri = pri.replace('<parent link="c"/><child link="d"/><axis xyz="1 0 0"/>',
                      '<parent link="c"/><child link="d"/><axis xyz="1 0 0"/><mimic joint="j3" multiplier="0.5"/>')
    assert parse(robot(tree=pri), SRC).mimic == (("j4", "j3", 0.5, 0.0),)


def test_tasks_joint_coordinates_and_names():
    task = ('<task link="d" coordinates="z yaw"><joint_coordinate joint="j2" name="elbow" scale="-2"/>'
            '<joint_coordinate joint="j3"/></task><task name="tip" frame="f" coordinates="x"/>')
    d = parse(robot('<frame name="f" link="c"/>', task=task), SRC)
    t1, t2 = d.tasks
    assert [(j.name, j.joint, j.scale) for j in t1.joint_coordinates] == [("elbow", "j2", -2.0), ("j3", "j3", 1.0)]
    assert t1.names == ("z", "yaw", "elbow", "j3") and t1.name == ""
    assert (t2.link, t2.name, t2.names) == ("f", "tip", ("tip.x",))
    assert d.task is t1
    # a task on a joint's frame, with no pose coordinates
    d = parse(robot(task='<task frame="j3"><joint_coordinate joint="j1"/></task>'), SRC)
    assert (d.task.link, d.task.coordinates, d.task.names) == ("j3", (), ("j1",))
    assert parse(robot(task='<task frame="d" coordinates="roll pitch"/>'), SRC).task.link == "d"  # a link by frame=
    cont = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="continuous">')
    assert refused(robot(task='<task link="d"><joint_coordinate joint="j4"/></task>', tree=cont)) == (
        "dir/toy.urdf: <task>/<joint_coordinate joint='j4'>: a continuous joint has no scalar position; use a "
        "revolute joint with limits")
    assert refused(robot(task='<task name="n" link="d"><joint_coordinate joint="j9"/></task>')) == (
        "dir/toy.urdf: <task name='n'>/<joint_coordinate name=None>: unknown joint 'j9'")
    # two tasks with the same coordinates, told apart by their names
    d = parse(robot(task='<task name="l" link="c" coordinates="x"/><task name="r" link="d" coordinates="x"/>'), SRC)
    assert [n for t in d.tasks for n in t.names] == ["l.x", "r.x"]


def test_home_values():
    tree = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="floating">')
    home = ('<home><joint name="j1" value="0.3"/><joint name="j3" value="-0.1"/>'
            '<joint name="j4" value="1 2 3 0 0 0 1"/></home>')
    d = parse(robot(home, tree=tree), SRC)
    assert d.home.joints == (("j1", (0.3,)), ("j3", (-0.1,)), ("j4", (1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0)))
    assert refused(robot('<home><joint name="j4" value="1 2 3"/></home>', tree=tree)) == (
        "dir/toy.urdf: <home>/<joint name='j4'> value: expected 7 finite numbers, got '1 2 3'")
    cont = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="continuous">')
    assert refused(robot('<home><joint name="j4" value="0"/></home>', tree=cont)) == (
        "dir/toy.urdf: <home>/<joint name='j4'>: continuous joints are not supported here")
    assert parse(robot('<home><joint name="j1"/></home>'), SRC).home.joints == (("j1", (0.0,)),)  # no value: 0
    assert parse(robot("<home/>"), SRC).home.joints == ()


def test_armature():
    cont = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="continuous">')
    d = parse(robot('<armature joint="j1" value="0.01"/><armature joint="j3" value="0"/><armature joint="j4" value="2"/>',
                    tree=cont), SRC)
    assert d.armature == (("j1", 0.01), ("j3", 0.0), ("j4", 2.0))
    fixed = TREE.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="fixed">')
    assert refused(robot('<armature joint="j4" value="1"/>', tree=fixed)) == (
        "dir/toy.urdf: <armature joint='j4'>: not a revolute, prismatic or spherical joint")


def test_spherical_joints():
    tree = TREE.replace('<joint name="j3" type="prismatic">', '<joint name="j3" type="revolute">')
    d = parse(robot('<spherical_joint name="ball" joints="j2 j3 j4"/>', tree=tree), SRC)
    s, = d.spherical_joints
    assert (s.name, s.joints) == ("ball", ("j2", "j3", "j4"))
    # a spherical joint takes a quaternion at home, and armature
    d = parse(robot('<spherical_joint name="ball" joints="j2 j3 j4"/><home><joint name="ball" value="0 0 0 1"/>'
                    '<joint name="j1" value="0.2"/></home><armature joint="ball" value="0.1"/>', tree=tree), SRC)
    assert d.home.joints == (("ball", (0.0, 0.0, 0.0, 1.0)), ("j1", (0.2,))) and d.armature == (("ball", 0.1),)
    assert refused(robot('<spherical_joint name="ball" joints="j2 j3 j4"/><home><joint name="ball" value="1"/></home>',
                         tree=tree)) == (
        "dir/toy.urdf: <home>/<joint name='ball'> value (qx qy qz qw): expected 4 finite numbers, got '1'")
    assert refused(robot('<spherical_joint name="ball" joints="j2 j3 j4"/>' + tr("j3"), tree=tree)) == (
        "dir/toy.urdf: <transmission name='t1'>: joint 'j3' is part of a <spherical_joint>; it cannot be actuated")
    cont = tree.replace('<joint name="j4" type="revolute">', '<joint name="j4" type="continuous">')
    assert parse(robot('<spherical_joint name="ball" joints="j2 j3 j4"/>', tree=cont), SRC).spherical_joints[0].joints[2] == "j4"


SPH_BAD = [
    ('<spherical_joint joints="j1 j2 j3"/>', "dir/toy.urdf: <spherical_joint name=None>: needs a name that no joint has"),
    ('<spherical_joint name="j1" joints="j1 j2 j3"/>', "dir/toy.urdf: <spherical_joint name='j1'>: needs a name that no joint has"),
    ('<spherical_joint name="s" joints="j1 j2 j3"/><spherical_joint name="s" joints="j1 j2 j3"/>',
     "dir/toy.urdf: <spherical_joint name='s'>: needs a name that no joint has"),
    ('<spherical_joint name="s" joints="j1 j2"/>', "dir/toy.urdf: <spherical_joint name='s'>: 'joints' must name 3 revolute "
                                                   "joints, got ('j1', 'j2')"),
    ('<spherical_joint name="s"/>', "dir/toy.urdf: <spherical_joint name='s'>: 'joints' must name 3 revolute joints, got ()"),
    ('<spherical_joint name="s" joints="j1 j2 j3 j4"/>',
     "dir/toy.urdf: <spherical_joint name='s'>: 'joints' must name 3 revolute joints, got ('j1', 'j2', 'j3', 'j4')"),
    ('<spherical_joint name="s" joints="j1 j2 j5"/>', "dir/toy.urdf: <spherical_joint name='s'>: 'j5' is not a revolute joint of the tree"),
    ('<spherical_joint name="s" joints="j2 j1 j3"/>',
     "dir/toy.urdf: <spherical_joint name='s'>: 'j1' does not follow 'j2' (its parent link is 'base', not 'b')"),
    ('<spherical_joint name="s" joints="j1 j2 j4"/>',
     "dir/toy.urdf: <spherical_joint name='s'>: 'j4' does not follow 'j2' (its parent link is 'c', not 'b')"),
    ('<spherical_joint name="s" joints="j1 j2 j3"/><spherical_joint name="t" joints="j3 j4 j1"/>',
     "dir/toy.urdf: <spherical_joint name='t'>: joint 'j3' is in two spherical joints"),
]


@pytest.mark.parametrize("el,words", SPH_BAD)
def test_bad_spherical_joints(el, words):
    tree = TREE.replace('<joint name="j3" type="prismatic">', '<joint name="j3" type="revolute">')
    assert refused(robot(el, tree=tree)) == words


def test_a_spherical_joint_on_a_prismatic_joint_is_refused():
    assert refused(robot('<spherical_joint name="s" joints="j1 j2 j3"/>')) == (
        "dir/toy.urdf: <spherical_joint name='s'>: 'j3' is not a revolute joint of the tree")


def test_runtime_pose_closures():
    d = parse(robot(closure("c1") + closure("c2", attrs=' pose="runtime"') + closure("c3", l2='link="b"')
                    + closure("c4", attrs=' pose="runtime"')), SRC)
    assert d.runtime_pose_closures == ("c2", "c4")


def test_phases_and_the_default_phase():
    cl = closure("c1") + closure("c2", "weld") + closure("c3")
    d = parse(robot(cl + '<phase name="stance" closures="c3 c1"/><phase name="swing" closures=""/>'), SRC)
    assert d.phases == (PhaseSpec("stance", ("c1", "c3")), PhaseSpec("swing", ()))  # closures in description order
    assert [c.name for c in d.closures] == ["c1", "c2", "c3"] and d.all_closures == ()  # no default: all active
    d = parse(robot(cl + '<phase name="a" closures="c1"/><phase name="b" closures="c2 c3" default="true"/>'), SRC)
    assert [c.name for c in d.closures] == ["c2", "c3"]
    assert [c.name for c in d.all_closures] == ["c1", "c2", "c3"]
    assert [c.name for c in d.every_closure()] == ["c1", "c2", "c3"]
    # a default phase with every closure: nothing left out, all_closures stays empty
    d = parse(robot(cl + '<phase name="all" closures="c1 c2 c3" default="true"/>'), SRC)
    assert len(d.closures) == 3 and d.all_closures == () and d.every_closure() == d.closures
    d = parse(robot(cl + '<phase name="a" closures="c1" default="false"/>'), SRC)
    assert len(d.closures) == 3
    d = parse(robot(cl + '<phase name="a" closures="c1" default="true"/><phase name="b" closures="c2"/>'), SRC)
    assert [c.name for c in d.closures] == ["c1"] and d.phases[1] == PhaseSpec("b", ("c2",))


# --- tree depth ---------------------------------------------------------------------------------------------------

def test_tree_depth_of_the_toy_robot_and_a_forest():
    assert tree_depth(etree.fromstring(robot())) == (4, "d")
    forest = etree.fromstring('<robot><link name="p"/><link name="q"/><link name="r"/><link name="s"/>'
                              '<joint name="a" type="fixed"><parent link="p"/><child link="q"/></joint>'
                              '<joint name="b" type="fixed"><parent link="r"/><child link="s"/></joint></robot>')
    depth, leaf = tree_depth(forest)
    assert depth == 1 and leaf in ("q", "s")  # two trees of one joint
    check_tree_depth(robot(), SRC)
    check_tree_depth(robot().encode())
    with pytest.raises(DescriptionError) as e:
        check_tree_depth("<robot")
    assert str(e.value).startswith("<string>: not well-formed XML: ")


def test_tree_depth_message():
    n = MAX_TREE_DEPTH + 2
    chain = etree.fromstring("<robot>" + "".join(f'<link name="l{i}"/>' for i in range(n + 1)) + "".join(
        f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>' for i in range(n)) + "</robot>")
    with pytest.raises(DescriptionError) as e:
        check_tree_depth(chain)
    assert str(e.value) == (f"<string>: the kinematic tree is {n} joints deep (root to link 'l{n}'); at most "
                            f"{MAX_TREE_DEPTH} are accepted (Pinocchio's URDF parser overflows the stack at a few thousand)")


def test_a_joint_without_parent_or_child_is_left_to_pinocchio():
    """The description reads what it needs; a joint missing its <parent> or <child> is refused by Pinocchio's
    parser when the model is built, not with an AttributeError here."""
    half = ('<joint name="j5" type="fixed"><parent link="d"/></joint>'
            '<joint name="j6" type="fixed"><child link="d"/></joint>')
    d = parse(robot(half), SRC)
    assert d.joints == ("j1", "j2", "j3", "j4", "j5", "j6")


def test_an_empty_independent_mimic_declares_nothing():
    assert parse(robot("<independent_mimic/>"), SRC).mimic == ()
    tree = TREE.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/><mimic joint="j1"/>')
    assert refused(robot(closure() + "<independent_mimic/>", tree=tree)).startswith(
        "dir/toy.urdf: joint(s) ['j2'] have a <mimic>")
