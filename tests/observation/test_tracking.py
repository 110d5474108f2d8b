"""The moved part followed through its frames: the motion decides between the
poses a symmetric part fits equally well."""

import re

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from apo_kb import build_shape
from apo_kb.geometry.poses import matrix_about_axis, matrix_from_rotvec
from apo_kb.observation.registration import surface_model
from apo_kb.observation.pose_choice import decide_pose, differ_in_turn, motion_choice, turn_guess
from apo_kb.observation.tracking import Track, ended_turn, track_pose
from apo_kb.world.scene import Grasp

#: The castle of 001: a base with four towers, the same turned 90 degrees about z.
CASTLE = {"union": [{"box": {"size": [60, 60, 30]}}] + [
    {"box": {"size": [15, 15, 20]}, "pose": {"position": [x, y, 25]}}
    for x in (-22.5, 22.5) for y in (-22.5, 22.5)]}
EYES = np.array([[300.0, -200.0, 600.0], [-250.0, 300.0, 500.0]])


@pytest.fixture(scope="module")
def castle():
    b = build_shape(CASTLE)
    return surface_model(b.vertices, b.triangles)


def _hand(rng, n=300):
    """A parallel gripper's surfaces on the castle (part frame): its palm 10 mm
    over the towers, its fingers 2 mm outside the base's sides. Points (3n, 3)
    and normals (3n, 3)."""
    palm = np.c_[rng.uniform(-20, 20, n), rng.uniform(-45, 45, n), np.full(n, 45.0)]
    left = np.c_[np.full(n, -32.0), rng.uniform(-10, 10, n), rng.uniform(-10, 40, n)]
    right = left * [-1, 1, 1]
    normals = np.repeat([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], n, axis=0)
    return np.vstack([palm, left, right]), normals


class FakeView:
    """A frame as two depth cameras see the part at ``pose``, the hand that
    carries it (rigid with it) and depth noise;
    agreement and the part's points as :class:`FrameView` gives them."""

    def __init__(self, model, pose, rng, noise):
        self.model, self.pose = model, pose
        p = model.points @ pose[:3, :3].T + pose[:3, 3]
        n = model.normals @ pose[:3, :3].T
        faces = [np.einsum("ij,ij->i", n, eye - p) > 0.2 * np.linalg.norm(eye - p, axis=1) for eye in EYES]
        seen = faces[0] | faces[1]
        x, y, z = model.points.T      # what the palm and the fingers hide
        seen &= ~((np.abs(x) < 20) & (np.abs(y) < 45) & (z > 30)) & ~((np.abs(x) > 29) & (np.abs(y) < 10))
        hand, hand_normals = _hand(rng)
        hand, hand_normals = hand @ pose[:3, :3].T + pose[:3, 3], hand_normals @ pose[:3, :3].T
        self.points = np.vstack([p[seen], hand]) + rng.normal(0, noise, (int(seen.sum()) + len(hand), 3))
        self.normals = np.vstack([n[seen], hand_normals])
        self.eyes = np.vstack([np.where(faces[0][seen, None], EYES[0], EYES[1]),
                               np.broadcast_to(EYES[0], hand.shape)])
        self.truth = cKDTree(p)

    def points_near(self, centre, radius):
        near = np.linalg.norm(self.points - centre, axis=1) < radius
        return self.points[near], self.normals[near], self.eyes[near]

    def agreement(self, points, normals, pose, tol):
        p = points @ pose[:3, :3].T + pose[:3, 3]
        n = normals @ pose[:3, :3].T
        facing = np.einsum("ij,ij->i", n, EYES[0] - p) > 0
        d, _ = self.truth.query(p[facing])
        on = int(np.count_nonzero(d < tol))
        return on, on / max(int(facing.sum()), 1), on / max(int(facing.sum()), 1)

    def inside_others(self, points, pose, depth):
        return 0.0


def _carry(turn_deg, shift, frames=24):
    """Poses of a part picked up at rest, lifted, turned by ``turn_deg`` about z
    while carried at up to 30 mm a frame, and put down ``shift`` (3,) away."""
    out = [np.eye(4)]
    up = np.array([0.0, 0.0, 100.0])
    for k in range(1, frames + 1):
        t = k / frames
        pose = np.eye(4)
        pose[:3, :3] = matrix_about_axis([0, 0, 1], turn_deg * min(1.0, max(0.0, (t - 0.2) / 0.5)))
        lift = min(1.0, t / 0.15) if t < 0.85 else (1.0 - t) / 0.15
        pose[:3, 3] = up * lift + np.asarray(shift) * min(1.0, max(0.0, (t - 0.15) / 0.7))
        out.append(pose)
    return out


def _symmetric(end):
    return [end @ np.block([[matrix_about_axis([0, 0, 1], a), np.zeros((3, 1))], [np.zeros((1, 3)), 1]])
            for a in (0.0, 90.0, 180.0, 270.0)]


# no shrinking: an example is a whole carry of 24 frames, and shrinking one took minutes
@settings(max_examples=16, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(turn=st.sampled_from([90.0, -90.0, 0.0, 180.0]), seed=st.integers(0, 2**16),
       noise=st.sampled_from([0.0, 0.5]), tilt=st.floats(-1.0, 1.0), order=st.permutations(range(4)))
def test_the_motion_tells_the_turn_the_part_made(castle, turn, seed, noise, tilt, order):
    """Followed from its pose before, the part ends nearest the candidate it
    was turned to, whatever the order of the candidates, the world's frame (the
    whole scene turned about a tilted axis) and the depth noise."""
    rng = np.random.default_rng(seed)
    world = np.eye(4)
    world[:3, :3] = matrix_from_rotvec([0.3 * tilt, -0.2 * tilt, tilt])
    world[:3, 3] = rng.uniform(-200, 200, 3)
    poses = [world @ p for p in _carry(turn, rng.uniform(-150, 150, 3) * [1, 1, 0])]
    track = track_pose(castle, poses[0], (FakeView(castle, p, rng, noise) for p in poses[1:]), 1.5, poses[-1])
    assert track.seen >= 0.9 * track.frames
    unturned = poses[-1].copy()
    unturned[:3, :3] = world[:3, :3]
    candidates = [_symmetric(unturned)[k] for k in order]   # the end pose turned by 0, 90, 180, 270
    k, why = motion_choice(track, candidates)
    made = {0.0: 0, 90.0: 1, 180.0: 2, -90.0: 3}[turn]
    assert why == "motion" and order[k] == made


def test_a_duplicated_candidate_is_no_choice_between_turns(castle):
    end = np.eye(4)
    assert not differ_in_turn([end, end.copy()])
    moved = end.copy()
    moved[:3, 3] = [5.0, 0.0, 0.0]
    assert not differ_in_turn([end, moved]) and differ_in_turn(_symmetric(end)[:2])


def _track(**kw):
    base = dict(poses=(np.eye(4),), frames=20, seen=20, largest_step_deg=10.0, end_gap=5.0, radius=40.0)
    return Track(**(base | kw))


@pytest.mark.parametrize("track, message", [
    (None, "no frames to follow"),
    (_track(seen=8), r"the part was found in 8 of 20 frames"),
    (_track(largest_step_deg=40.0), r"it turned 40 degrees between two frames, the poses are 90 apart"),
    (_track(end_gap=180.0), r"the part was followed only to 180 mm of where it ended"),
    (_track(end_turn_deg=34.0), r"the followed pose ends 34 degrees from any pose fitted after the step"),
    (_track(poses=(_symmetric(np.eye(4))[0] @ np.block([[matrix_about_axis([0, 0, 1], 45.0), np.zeros((3, 1))],
                                                        [np.zeros((1, 3)), 1]]),)),
     r"the followed pose is 45 degrees from the nearest candidate"),
])
def test_where_the_frames_cannot_tell_the_motion_says_why(track, message):
    k, why = motion_choice(track, _symmetric(np.eye(4)))
    assert k is None
    with pytest.raises(AssertionError, match=message):
        raise AssertionError(why)


def _fit(pose):
    from types import SimpleNamespace
    return SimpleNamespace(object2world=pose)


def test_the_motion_goes_before_the_hand_and_the_least_turn_says_why():
    tied = [_fit(p) for p in _symmetric(np.eye(4))]
    side = Grasp(position=np.array([0.0, 30.0, 0.0]), approach=np.array([0.0, 0.0, 1.0]), name="side")
    turned = _track(poses=(tied[1].object2world,))
    fit, why = decide_pose(tied, np.eye(3), [side], np.array([0.0, 30.0, 60.0]), turned)
    assert fit is tied[1] and why == "motion"
    fit, why = decide_pose(tied, np.eye(3), [side], None, _track(seen=3))
    assert fit is tied[0] and why == "least turn (the part was found in 3 of 20 frames)"


def test_a_track_ending_away_from_every_fitted_pose_is_not_followed():
    """Where the followed orientation ends far from each pose equal to the fit
    after the step (a fit that slid onto the hand), the track cannot decide."""
    ends = _symmetric(np.eye(4))
    tilted = np.eye(4)
    tilted[:3, :3] = matrix_from_rotvec([0.0, np.radians(34.0), 0.0])
    assert ended_turn(_track(poses=(ends[1],)), ends).followed
    off = ended_turn(_track(poses=(tilted,)), ends)
    assert not off.followed and off.end_turn_deg == pytest.approx(34.0)


def _about_z(deg):
    t = np.eye(4)
    t[:3, :3] = matrix_about_axis([0.0, 0.0, 1.0], deg)
    return t


@settings(max_examples=25, derandomize=True)
@given(frame=st.tuples(*[st.floats(-np.pi, np.pi)] * 3), order=st.permutations(range(4)))
def test_a_least_turn_between_equal_turns_is_said_to_be_a_guess(frame, order):
    """The bar, end-for-end symmetric, turned a quarter about the vertical: +90
    and -90 turn it as little, so the least turn is a coin's toss and the step
    says so; the castle not turned is no guess beside its 90-degree poses, nor
    is a pose the motion chose. From any orientation before, in any order of
    the poses."""
    world = np.eye(4)
    world[:3, :3] = matrix_from_rotvec(frame)
    r_prev = world[:3, :3]
    bar = [_fit(_about_z(d) @ world) for d in (90.0, -90.0)]
    why = turn_guess(bar, bar[0], r_prev, "least turn (the part was found in 3 of 20 frames)")
    assert re.fullmatch(r"which way the part turned is a guess: it turned 90 degrees about \(.+\) or 90 degrees "
                        r"about \(.+\) in the world, and the frames could not tell \(the part was found in 3 of 20 "
                        r"frames\); the program makes the first", why), why
    castle = [_fit(_about_z(d) @ world) for d in (0.0, 90.0, 180.0, 270.0)]
    castle = [castle[i] for i in order]
    least = next(f for f in castle if np.allclose(f.object2world, world))
    assert turn_guess(castle, least, r_prev, "least turn (no frames to follow)") is None
    assert turn_guess(bar, bar[0], r_prev, "motion") is None
    # the same pose twice is no second way to turn
    assert turn_guess([bar[0], _fit(bar[0].object2world.copy())], bar[0], r_prev, "least turn") is None
