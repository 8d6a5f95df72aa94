"""RobotModel's frame table (F59) and construction: reserved names, URDF links that clash with
them or with the link_i aliases, frames fixed to the base with and without an offset,
extra_frames checks, custom base/tool frame names, from_yaml / from_urdf arguments, and
which compiled path answers (the chain kernel up to its MAX_JOINTS, else Pinocchio)."""
import numpy as np
import pytest
import yaml
from odd_chains import (
    ODD_URDF_JOINTS,
    _axis_motion,
    _rpy,
    _trans,
    named_pose,
    odd_dh,
    odd_dh_tree,
    odd_urdf_xml,
    sample_q,
)

from arm_kinematics import RobotModel
from arm_kinematics.model import UnknownFrameError
from arm_kinematics.pinocchio_model import PublicKinematics
from arm_kinematics.robot_description import RobotDataWarning, RobotDescriptionError, description_from_dict

TOL = 1e-12
A = _trans(0.1, 0.0, 0.0)                          # link "station", fixed to the root
B = _trans(0.0, 0.0, 0.05) @ _rpy(0.0, 0.0, 0.4)   # link "tool", fixed to b (the tip)
C = _trans(0.0, 0.3, 0.0) @ _rpy(0.2, 0.0, 0.0)    # link "link_2", fixed to the root
CLASHING = """<robot name="clash"><link name="world"/><link name="station"/><link name="a"/>
<link name="b"/><link name="tool"/><link name="link_2"/>
<joint name="s" type="fixed"><parent link="world"/><child link="station"/><origin xyz="0.1 0 0"/></joint>
<joint name="j1" type="revolute"><parent link="world"/><child link="a"/><origin xyz="0 0 0.2"/>
<axis xyz="0 0 1"/>
<limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
<limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
<joint name="t" type="fixed"><parent link="b"/><child link="tool"/><origin xyz="0 0 0.05" rpy="0 0 0.4"/>
</joint>
<joint name="m" type="fixed"><parent link="world"/><child link="link_2"/><origin xyz="0 0.3 0" rpy="0.2 0 0"/>
</joint></robot>"""


def test_urdf_links_named_like_reserved_frames_or_aliases():
    model = RobotModel.from_urdf(CLASHING, "world", "tool")
    q = np.array([0.7, -0.4])
    b = _trans(0, 0, 0.2) @ _axis_motion("revolute", (0, 0, 1), q[0]) @ _trans(0.3, 0, 0) \
        @ _axis_motion("revolute", (0, 1, 0), q[1])
    expected = {"base": np.eye(4), "world": np.eye(4), "link_0": np.eye(4), "link_1": b @ np.linalg.inv(
        _trans(0.3, 0, 0) @ _axis_motion("revolute", (0, 1, 0), q[1])), "b": b, "wrist": b, "tool": b @ B,
        "urdf:tool": b @ B, "urdf:station": A, "link_2": C, "station": np.eye(4)}
    for frame, T in expected.items():
        assert np.abs(model.fk_dh_product(q, frame) - T).max() < TOL, frame
        assert np.abs(model.fk(q, frame) - T).max() < TOL, frame
    assert "urdf:base" not in model.frame_names and {"urdf:tool", "urdf:station"} <= set(model.frame_names)
    assert "tool" in model.frame_names and model.frame_names[-1] == "station"
    assert model.frame_link("link_2")[0] == 0 and np.abs(model.frame_link("link_2")[1] - C).max() < TOL
    bases = {f for f in model.frame_names if model.is_base_frame(f)}
    assert bases == {"base", "world", "link_0"}
    assert not model.is_base_frame("nowhere") and not model.is_base_frame("station")


def test_extra_frames_are_checked_and_an_identity_offset_is_the_link_frame_itself():
    description = odd_dh("modified").description
    for k in (-1, 9):
        with pytest.raises(ValueError) as error:
            RobotModel(description, extra_frames={"cam": (k, np.eye(4))})
        assert str(error.value) == f"extra_frames['cam']: link index must be 0..8, got {k}"
    offset = _trans(0.0, 0.1, 0.0)
    model = RobotModel(description, extra_frames={"mount": (0, np.eye(4)), "cam": (8, offset),
                                                  "wrist": (3, np.eye(4)), "station": (0, offset)})
    assert model.is_base_frame("mount") and not model.is_base_frame("cam")
    assert not model.is_base_frame("urdf:station") and model.frame_link("urdf:wrist")[0] == 3
    k, T = model.frame_link("mount")
    assert k == 0 and np.array_equal(T, np.eye(4))
    k, T = model.frame_link("cam")
    assert k == 8 and np.array_equal(T, offset)
    T[0, 3] = 5.0                                       # a copy: the model's offset is unchanged
    assert np.array_equal(model.frame_link("cam")[1], offset)
    q = sample_q(model, np.random.default_rng(1), 1)[0]
    assert np.abs(model.fk_dh_product(q, "cam") - named_pose(model, q, "wrist") @ offset).max() < TOL
    assert np.abs(model.fk_dh_product(q, "urdf:wrist") - named_pose(model, q, "link_3")).max() < TOL
    assert np.abs(model.fk_dh_product(q, "wrist") - named_pose(model, q, "wrist")).max() < TOL


def test_frame_names_of_a_table_with_its_own_base_and_tool_names():
    tree = odd_dh_tree("standard")
    tree.update(base_frame="world", tool_frame="flange")
    model = RobotModel(description_from_dict(tree))
    assert model.frame_names == ["base", "wrist", "tool"] + [f"link_{i}" for i in range(9)] + \
        ["world", "flange", "station"]
    q = sample_q(model, np.random.default_rng(2), 1)[0]
    assert np.array_equal(model.fk_dh_product(q, "world"), np.eye(4)) and model.is_base_frame("world")
    assert np.abs(model.fk_dh_product(q, "flange") - named_pose(model, q, "tool")).max() < TOL
    k, T = model.frame_link("flange")
    assert k == 8 and np.array_equal(T, model.N_T_T)
    with pytest.raises(UnknownFrameError) as error:
        model.fk_dh_product(q, "tool0")
    assert str(error.value) == "unknown frame 'tool0'; known frames: " + ", ".join(model.frame_names)
    assert isinstance(error.value, KeyError) and isinstance(error.value, ValueError)
    with pytest.raises(UnknownFrameError) as error:
        model.frame_link("station")
    assert str(error.value) == "frame 'station' is not attached to a link (it is ^B_S T = model.B_S_T)"


def test_from_yaml_loads_doubtful_data_unless_strict(tmp_path):
    tree = odd_dh_tree("modified")
    tree["joints"][0]["inertial"] = {"mass": 0.0, "com": [0, 0, 0], "inertia": [0.1, 0.1, 0.1, 0, 0, 0]}
    path = tmp_path / "odd.yaml"
    path.write_text(yaml.safe_dump(tree))
    with pytest.warns(RobotDataWarning, match="mass"):
        model = RobotModel.from_yaml(path)
    assert model.name == "odd_modified" and model.n == 8
    with pytest.raises(RobotDescriptionError, match=r"joints\[0\]\.inertial\.mass: is 0.*\(strict\)"):
        RobotModel.from_yaml(path, strict=True)


def test_from_urdf_takes_the_chain_between_the_given_links():
    model = RobotModel.from_urdf(odd_urdf_xml(), "l1", "l3")
    assert model.joint_names == ["u2", "u3"] and model.dh_convention == "urdf"
    q = np.array([0.2, -0.9])
    T = np.eye(4)
    for (_, kind, xyz, rpy, axis), q_i in zip(ODD_URDF_JOINTS[1:3], q, strict=True):
        T = T @ _trans(*xyz) @ _rpy(*rpy) @ _axis_motion(kind, axis, q_i)
    assert np.abs(model.fk_dh_product(q, "l3") - T).max() < TOL
    assert np.abs(model.fk(q, "tool") - T).max() < TOL and model.is_base_frame("l1")


def chain_of(n):
    joints = [{"name": f"j{i}", "type": "revolute", "alpha": 0.1, "a": 0.05, "d": 0.0, "theta": 0.0,
               "limits": {"lower": -1.0, "upper": 1.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0,
                          "effort": 1.0}} for i in range(n)]
    return RobotModel(description_from_dict({"name": f"chain_{n}", "dh_convention": "modified",
                                             "joints": joints}))


def test_the_compiled_chain_answers_up_to_its_joint_limit():
    import arm_kinematics._native.chain as chain
    longest, too_long = chain_of(chain.MAX_JOINTS), chain_of(chain.MAX_JOINTS + 1)
    assert isinstance(longest.native, chain.Chain) and longest.fast is longest.native
    assert too_long.native is None and isinstance(too_long.fast, PublicKinematics)
    assert too_long.fast is too_long.fast
    for model in (longest, too_long):
        q = np.full(model.n, 0.03)
        assert np.abs(model.fk(q) - model.fk_dh_product(q)).max() < 1e-12
        assert np.abs(model.fk_batch(q[None])[0] - model.fk_dh_product(q)).max() < 1e-12
        assert model.fk == model.fast.fk and model.jacobian == model.fast.jacobian


@pytest.mark.parametrize("compiled", [True, False])
def test_first_calls_with_default_arguments(compiled):
    """fk(q) is the tool in {B}, jacobian(q) the tool's in {B}, on a model's very first call."""
    q = sample_q(odd_dh("modified"), np.random.default_rng(3), 1)[0]
    Q = q[None].repeat(2, axis=0)
    makers = [lambda m: m.fk(q), lambda m: m.jacobian(q), lambda m: m.link_frames(q),
              lambda m: m.fk_batch(Q)[1], lambda m: m.jacobian_batch(Q)[1],
              lambda m: m.link_frames_batch(Q)[1]]
    for make in makers:
        model = odd_dh("modified")
        if not compiled:
            model._native = False
        expected = make(model)
        reference = [model.fk_dh_product(q, "tool", "base"), model.jacobian_from_axes(q, "base", "tool"),
                     model.link_frames_dh_product(q)][makers.index(make) % 3]
        assert np.abs(expected - reference).max() < TOL


@pytest.mark.parametrize("compiled", [True, False])
def test_first_calls_pass_every_argument(compiled):
    """A model's first fk / jacobian call builds the compiled path and passes q, frame, reference
    (tip) on; so does every batch call."""
    def fresh():
        model = odd_dh("standard")
        if not compiled:
            model._native = False
        return model

    q = sample_q(fresh(), np.random.default_rng(4), 1)[0]
    Q = np.array([q, -q])
    relative = np.linalg.inv(named_pose(fresh(), q, "link_2")) @ named_pose(fresh(), q, "link_5")
    assert np.abs(fresh().fk(q, "link_5", "link_2") - relative).max() < TOL
    assert np.abs(fresh().fk(q, frame="link_5", reference="link_2") - relative).max() < TOL
    J = fresh().jacobian_from_axes(q, "link_1", "link_4")
    assert np.abs(fresh().jacobian(q, "link_1", "link_4") - J).max() < TOL
    assert np.abs(fresh().jacobian(q, frame="link_1", tip="link_4") - J).max() < TOL
    assert np.abs(fresh().fk_batch(Q, "link_3")[0] - named_pose(fresh(), q, "link_3")).max() < TOL
    assert np.abs(fresh().fk_batch(Q, "station")[1] - named_pose(fresh(), -q, "station")).max() < TOL
    assert np.abs(fresh().jacobian_batch(Q, "link_1", "link_4")[0] - J).max() < TOL


def test_the_compiled_chain_refuses_with_the_model_s_messages():
    """q, Q and frame names the chain kernel cannot take go to check_configuration, check_batch
    and frame_link, which convert or raise the model's own messages."""
    model = odd_dh("modified")
    assert model.native is not None
    names = ", ".join(model.joint_names)
    q = [0.1] * 8
    assert np.array_equal(model.fk(q), model.fk(np.array(q)))
    assert np.array_equal(model.fk(["0.1"] * 8), model.fk(q))          # converted as check_configuration does
    for call in (model.fk, model.jacobian, model.link_frames):
        with pytest.raises(ValueError) as error:
            call(np.zeros(7))
        assert str(error.value) == f"q must have 8 entries ({names}), got shape (7,)"
    with pytest.raises(ValueError) as error:
        model.fk_batch(np.zeros((2, 7)))
    assert str(error.value) == "Q must have shape (N, 8), got (2, 7)"
    assert np.array_equal(model.fk_batch([q, q]), model.fk_batch(np.array([q, q])))
    for call in (lambda: model.fk(q, "nowhere"), lambda: model.fk_batch([q], "nowhere"),
                 lambda: model.jacobian(q, "base", "nowhere")):
        with pytest.raises(UnknownFrameError) as error:
            call()
        assert str(error.value) == "unknown frame 'nowhere'; known frames: " + ", ".join(model.frame_names)
    with pytest.raises(UnknownFrameError) as error:
        model.jacobian(q, "base", "station")
    assert str(error.value) == "frame 'station' is not attached to a link (it is ^B_S T = model.B_S_T)"
