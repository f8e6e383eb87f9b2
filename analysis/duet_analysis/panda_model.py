"""An independent model of the Franka Panda for replaying trajectories (analysis/replay.py).

Written from docs/panda.md alone, with numpy; it shares no code or constants with the
C++ planner (core/panda.*), so that a replay is a second opinion on the planner's geometry, not a
copy of it. Every function is vectorised over the leading axes (the samples of a trajectory).

Frames (panda.md, "Kinematics"): frame i from frame i−1 is RotX(α)·TransX(a)·RotZ(q_i)·TransZ(d)
(modified DH, Craig); the flange is 0.107 m along z7; the hand frame is the flange rotated by −π/4
about its z; the tool centre point (TCP) is 0.1034 m along the hand's z, with the hand's axes. A
robot's base frame in the world is translate(base)·RotZ(base_yaw).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

# --- panda.md, "Kinematics: modified DH (Craig's convention)": (a, d, alpha) of joints 1..7 ---
DH = np.array([
    [0.0, 0.333, 0.0],
    [0.0, 0.0, -math.pi / 2],
    [0.0, 0.316, math.pi / 2],
    [0.0825, 0.0, math.pi / 2],
    [-0.0825, 0.384, -math.pi / 2],
    [0.0, 0.0, math.pi / 2],
    [0.088, 0.0, math.pi / 2],
])
FLANGE_D = 0.107  # panda.md, row "flange"
HAND_YAW = -math.pi / 4  # panda.md: "the hand frame is the flange frame rotated by −π/4 about its z axis"
TCP_Z = 0.1034  # panda.md: "the tool centre point ... is 0.1034 m along the hand's z"
MAX_OPENING = 0.08  # panda.md: "Fingers open along the hand's y axis, at most 0.08 m between them"

# --- panda.md, "Joint limits (Panda, Franka datasheet)" ---
Q_MAX = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
Q_MIN = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])

# Frame indices of fk(): 0 = base (link0), 1..7 = DH frames (link1..link7), then these.
FLANGE, HAND, TCP = 8, 9, 10
N_FRAMES = 11

# Bodies for self-collision (panda.md's franka_ros model): link0..link7 are bodies 0..7 and the hand
# (with its fingers) is body 8, the body after link 7.
HAND_BODY = 8


@dataclass(frozen=True)
class Piece:
    """One collision capsule of the arm: a segment in one frame swept by a radius."""

    name: str
    frame: int
    body: int
    a: Tuple[float, float, float]  # segment end points, in the frame
    b: Tuple[float, float, float]
    radius: float


def _rot_z(angle: float, v) -> Tuple[float, float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def _capsule(name: str, frame: int, body: int, centre, axis: str, radius: float, length: float,
             turn: float = 0.0) -> Piece:
    """panda.md's rows: a segment of the given length centred at `centre` along a frame axis.
    turn: the frame turned about its z first (link7's rows: "frame turned π/4 about z")."""
    e = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}[axis]
    h = length / 2
    a = tuple(c - h * u for c, u in zip(centre, e))
    b = tuple(c + h * u for c, u in zip(centre, e))
    return Piece(name, frame, body, _rot_z(turn, a), _rot_z(turn, b), radius)


# Finger boxes (panda.md: "about 18 × 15 × 19 mm at the tips ... open (0.08 m apart) as boxes"):
# in the hand frame, centred at (0, ±(0.04 + 0.0075), TCP_Z), 18 mm along x, 15 mm along y (the
# opening axis) and 19 mm along z. Each box is approximated by two capsules of radius 7.5 mm (half
# its y thickness) along the hand's z, at x = ±1.5 mm, over z = TCP_Z ± 2 mm: their union lies inside
# the box, reaches all six faces (exactly its extent along x, y and z) and falls short of it by at
# most 3.1 mm at the four edges parallel to z and 5.5 mm at the corners (0.9 mm within 3.75 mm of
# the middle of each face). FINGER_UNDERESTIMATE_M is that worst case, quoted in analysis/README.md.
FINGER_HALF = (0.009, 0.0075, 0.0095)
FINGER_Y = MAX_OPENING / 2 + FINGER_HALF[1]
_FR = FINGER_HALF[1]
_FX = FINGER_HALF[0] - _FR
_FZ = FINGER_HALF[2] - _FR
FINGER_UNDERESTIMATE_M = math.sqrt(_FR ** 2 * 3) - _FR  # box corner to the capsules' union

PIECES: List[Piece] = [
    # panda.md, "Collision capsules (franka_ros self-collision model)"; raw radii, no margin.
    _capsule("link0", 0, 0, (-0.075, 0.0, 0.06), "x", 0.06, 0.03),
    _capsule("link1", 1, 1, (0.0, 0.0, -0.1915), "z", 0.06, 0.283),
    _capsule("link2", 2, 2, (0.0, 0.0, 0.0), "z", 0.06, 0.12),
    _capsule("link3", 3, 3, (0.0, 0.0, -0.145), "z", 0.06, 0.15),
    _capsule("link4", 4, 4, (0.0, 0.0, 0.0), "z", 0.06, 0.12),
    _capsule("link5", 5, 5, (0.0, 0.0, -0.26), "z", 0.06, 0.10),
    _capsule("link5", 5, 5, (0.0, 0.08, -0.13), "z", 0.025, 0.14),
    _capsule("link6", 6, 6, (0.0, 0.0, -0.03), "z", 0.05, 0.08),
    _capsule("link7", 7, 7, (0.0, 0.0, 0.01), "z", 0.04, 0.14, turn=math.pi / 4),
    _capsule("link7", 7, 7, (0.06, 0.0, 0.082), "x", 0.03, 0.01, turn=math.pi / 4),
    _capsule("hand", HAND, HAND_BODY, (0.0, 0.0, 0.04), "y", 0.04, 0.10),
    _capsule("hand", HAND, HAND_BODY, (0.0, 0.0, 0.10), "y", 0.02, 0.10),
] + [
    Piece("finger", HAND, HAND_BODY, (sx * _FX, sy * FINGER_Y, TCP_Z - _FZ), (sx * _FX, sy * FINGER_Y, TCP_Z + _FZ), _FR)
    for sy in (1.0, -1.0) for sx in (1.0, -1.0)
]

PIECE_FRAME = np.array([p.frame for p in PIECES])
PIECE_BODY = np.array([p.body for p in PIECES])
PIECE_RADIUS = np.array([p.radius for p in PIECES])
PIECE_NAME = [p.name for p in PIECES]
PIECE_A = np.array([p.a for p in PIECES])
PIECE_B = np.array([p.b for p in PIECES])
HAND_PIECES = PIECE_BODY == HAND_BODY

# Self-collision pairs: bodies at least three apart (link0..link7, hand = 8), as the brief and MoveIt's
# Panda SRDF: adjacent and next-but-one bodies touch by construction.
SELF_PAIRS = np.array([(i, j) for i in range(len(PIECES)) for j in range(i + 1, len(PIECES))
                       if abs(PIECES[i].body - PIECES[j].body) >= 3])


def dh_transforms(q: np.ndarray) -> np.ndarray:
    """q (..., 7) → the seven joint transforms (..., 7, 4, 4): RotX(α)·TransX(a)·RotZ(q)·TransZ(d)."""
    a, d, alpha = DH[:, 0], DH[:, 1], DH[:, 2]
    ct, st = np.cos(q), np.sin(q)
    ca, sa = np.cos(alpha), np.sin(alpha)
    t = np.zeros(q.shape + (4, 4))
    t[..., 0, 0] = ct
    t[..., 0, 1] = -st
    t[..., 0, 3] = a
    t[..., 1, 0] = st * ca
    t[..., 1, 1] = ct * ca
    t[..., 1, 2] = -sa
    t[..., 1, 3] = -sa * d
    t[..., 2, 0] = st * sa
    t[..., 2, 1] = ct * sa
    t[..., 2, 2] = ca
    t[..., 2, 3] = ca * d
    t[..., 3, 3] = 1.0
    return t


def base_transform(base, yaw: float) -> np.ndarray:
    """translate(base)·RotZ(base_yaw), 4×4."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0, base[0]], [s, c, 0.0, base[1]], [0.0, 0.0, 1.0, base[2]], [0.0, 0.0, 0.0, 1.0]])


def fk(q: np.ndarray, base: np.ndarray = None) -> np.ndarray:
    """q (S, 7) → world frames (S, N_FRAMES, 4, 4): base, link1..link7, flange, hand, TCP."""
    q = np.asarray(q, dtype=float)
    s = q.shape[0]
    out = np.empty((s, N_FRAMES, 4, 4))
    out[:, 0] = np.eye(4) if base is None else base
    joints = dh_transforms(q)
    for i in range(7):
        out[:, i + 1] = out[:, i] @ joints[:, i]
    flange = np.eye(4)
    flange[2, 3] = FLANGE_D
    out[:, FLANGE] = out[:, 7] @ flange
    c, s_ = math.cos(HAND_YAW), math.sin(HAND_YAW)
    hand = np.array([[c, -s_, 0.0, 0.0], [s_, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    out[:, HAND] = out[:, FLANGE] @ hand
    tcp = np.eye(4)
    tcp[2, 3] = TCP_Z
    out[:, TCP] = out[:, HAND] @ tcp
    return out


def pieces_world(frames: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """frames (S, N_FRAMES, 4, 4) → capsule end points in the world, each (S, P, 3)."""
    f = frames[:, PIECE_FRAME]  # (S, P, 4, 4)
    rot, trans = f[..., :3, :3], f[..., :3, 3]
    a = np.einsum("spij,pj->spi", rot, PIECE_A) + trans
    b = np.einsum("spij,pj->spi", rot, PIECE_B) + trans
    return a, b


# --- signed distances of points to convex solids (negative inside), vectorised ----------------


def sd_box(p: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact signed distance of points p (..., 3) to axis-aligned boxes (broadcast)."""
    q = np.abs(p - centre) - half
    qx, qy, qz = q[..., 0], q[..., 1], q[..., 2]
    ox, oy, oz = np.maximum(qx, 0.0), np.maximum(qy, 0.0), np.maximum(qz, 0.0)
    outside = np.sqrt(ox * ox + oy * oy + oz * oz)
    inside = np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0)
    return outside + inside


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]


def sd_cylinder(p: np.ndarray, base: np.ndarray, axis: np.ndarray, r: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Exact signed distance of points to solid cylinders: base centre, unit axis, radius, height."""
    v = p - base
    s = _dot(v, axis)
    radial = np.sqrt(np.maximum(_dot(v, v) - s * s, 0.0))
    dr = radial - r
    dz = np.abs(s - h / 2) - h / 2
    return np.minimum(np.maximum(dr, dz), 0.0) + np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))


GSS_ITERATIONS = 25
_INVPHI = (math.sqrt(5.0) - 1.0) / 2.0


def golden_min(lo: np.ndarray, hi: np.ndarray, g) -> np.ndarray:
    """min of g(x) over x ∈ [lo, hi] per row (GSS_ITERATIONS golden-section steps, the end points
    included); exact up to the final bracket, 0.618^25 ≈ 5.9e-6 of the interval, for g unimodal on
    it (g convex is)."""
    c = hi - _INVPHI * (hi - lo)
    e = lo + _INVPHI * (hi - lo)
    fc, fe = g(c), g(e)
    best = np.minimum(np.minimum(g(lo), g(hi)), np.minimum(fc, fe))
    for _ in range(GSS_ITERATIONS):
        left = fc < fe  # the minimum lies in [lo, e]
        hi = np.where(left, e, hi)
        lo = np.where(left, lo, c)
        x = np.where(left, hi - _INVPHI * (hi - lo), lo + _INVPHI * (hi - lo))
        fx = g(x)
        c, fc, e, fe = (np.where(left, x, e), np.where(left, fx, fe), np.where(left, c, x), np.where(left, fc, fx))
        best = np.minimum(best, fx)
    return best


def segment_min(p0: np.ndarray, p1: np.ndarray, f) -> np.ndarray:
    """min over t ∈ [0, 1] of f(p0 + t (p1 − p0)) for each row, f convex along the segment (a signed
    distance to a convex solid is): golden_min, so at most 5.9e-6 × the segment length above the true
    minimum (f is 1-Lipschitz), under 2 µm for the 0.3 m of the longest capsule."""
    d = p1 - p0
    k = p0.shape[0]
    return golden_min(np.zeros(k), np.ones(k), lambda t: f(p0 + t[:, None] * d))


def segment_segment_distance(p1, q1, p2, q2) -> np.ndarray:
    """Exact distance between segments p1q1 and p2q2 (..., 3) of positive length, closed form
    (Ericson, Real-Time Collision Detection, 5.1.9; parallel segments take s = 0)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = _dot(d1, d1)
    e = _dot(d2, d2)
    f = _dot(d2, r)
    c = _dot(d1, r)
    b = _dot(d1, d2)
    denom = a * e - b * b
    ok = denom > 1e-12 * a * e
    s = np.where(ok, np.clip((b * f - c * e) / np.where(ok, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    s = np.where(t < 0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    w = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(_dot(w, w))


CYLINDER_LINES = 32  # side lines (and rim points) of a cylinder in cylinder–box and cylinder–cylinder distances
CYLINDER_CHORD = 2.0 * math.sin(math.pi / (2 * CYLINDER_LINES))  # × r: the farthest a rim point is from a sample


def _cylinder_frame(axis: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Unit vectors u, v with (u, v, axis) right-handed; for a vertical axis u = +y, v = −x, so that
    the sampled angles include the world's axis directions (the shelf's faces and edges)."""
    helper = np.where(np.abs(axis[:, :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    return u, np.cross(axis, u)


def cylinder_lines(base: np.ndarray, axis: np.ndarray, r: np.ndarray, h: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """CYLINDER_LINES side lines of cylinders (K,) → bottom and top end points, each (K, L, 3)."""
    u, v = _cylinder_frame(axis)
    ang = np.arange(CYLINDER_LINES) * (2 * math.pi / CYLINDER_LINES)
    ring = (np.cos(ang)[None, :, None] * u[:, None, :] + np.sin(ang)[None, :, None] * v[:, None, :]) * r[:, None, None]
    bottom = base[:, None, :] + ring
    top = bottom + (h[:, None, None] * axis[:, None, :])
    return bottom, top


def cylinder_min(base: np.ndarray, axis: np.ndarray, r: np.ndarray, h: np.ndarray, f_rows) -> np.ndarray:
    """min over the surface of each of K cylinders of a convex f (the signed distance to another solid);
    f_rows(points (N, 3), rows (N,)) evaluates row k's f. The CYLINDER_LINES side lines are searched
    exactly (segment_min), then both rims by golden_min over ±one sampling step around the best line.
    The result is never below the true minimum and at most CYLINDER_CHORD × r above it; it is exact
    (to the searches' µm) when the minimum lies on a rim inside that arc, or on a side line for an
    upright cylinder facing an axis-aligned face."""
    k, n = base.shape[0], CYLINDER_LINES
    bottom, top = cylinder_lines(base, axis, r, h)
    rows = np.repeat(np.arange(k), n)
    vals = segment_min(bottom.reshape(-1, 3), top.reshape(-1, 3), lambda p: f_rows(p, rows)).reshape(k, n)
    best = vals.min(axis=1)
    step = 2 * math.pi / n
    centre = np.argmin(vals, axis=1) * step
    u, v = _cylinder_frame(axis)
    rk = np.arange(k)
    for lift in (0.0, 1.0):
        def rim(theta, lift=lift):
            p = base + (np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * v) * r[:, None] + (lift * h)[:, None] * axis
            return f_rows(p, rk)
        best = np.minimum(best, golden_min(centre - step, centre + step, rim))
    return best


def box_edges(centre: np.ndarray, half: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The 12 edges of axis-aligned boxes (K,) → end points, each (K, 12, 3)."""
    signs = np.array([(sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    pairs = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.sum(signs[i] != signs[j]) == 1]
    corners = centre[:, None, :] + signs[None] * half[:, None, :]
    return corners[:, [p[0] for p in pairs]], corners[:, [p[1] for p in pairs]]


def cylinder_box(base, axis, r, h, centre, half) -> np.ndarray:
    """Signed distance between cylinders and axis-aligned boxes (K rows; the deepest point of one in
    the other when they overlap): the cylinder's surface against the box's exact signed distance
    (cylinder_min) and the box's 12 edges against the cylinder's (exact), the smaller. Exact for
    contacts at the box's edges and corners and, for an upright cylinder, at its faces; otherwise at
    most r·(1 − cos(π/32)) ≤ 0.17 mm (r ≤ 35 mm) above the true distance for a face contact and
    CYLINDER_CHORD × r in the worst case."""
    k = base.shape[0]
    d1 = cylinder_min(base, axis, r, h, lambda p, rows: sd_box(p, centre[rows], half[rows]))
    ea, eb = box_edges(centre, half)
    rows = np.repeat(np.arange(k), 12)
    d2 = segment_min(ea.reshape(-1, 3), eb.reshape(-1, 3),
                     lambda p: sd_cylinder(p, base[rows], axis[rows], r[rows], h[rows])).reshape(k, 12).min(axis=1)
    return np.minimum(d1, d2)


def cylinder_cylinder(b1, a1, r1, h1, b2, a2, r2, h2) -> np.ndarray:
    """Signed distance between two cylinders (K rows): each one's surface (cylinder_min) against the
    other's exact signed distance, the smaller. Exact for parallel axes (one rim always lies within
    the other's height range) and for rim contacts; otherwise at most CYLINDER_CHORD × r above it."""
    d1 = cylinder_min(b1, a1, r1, h1, lambda p, rows: sd_cylinder(p, b2[rows], a2[rows], r2[rows], h2[rows]))
    d2 = cylinder_min(b2, a2, r2, h2, lambda p, rows: sd_cylinder(p, b1[rows], a1[rows], r1[rows], h1[rows]))
    return np.minimum(d1, d2)
