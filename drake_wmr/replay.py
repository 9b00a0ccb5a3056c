"""Self-contained Meshcat HTML replays of logged runs.

A replay is made from :class:`~drake_wmr.results.SimulationResult` objects,
not from a running simulation, so :func:`drake_wmr.simulation.simulate` stays
a pure function and the contact and the ideal plant replay the same way.

:func:`write_replay` draws one scene: the reference path (a static line from
``q_r``), and for each result a robot driven by its logged pose ``q`` and a
trail that grows behind it. With several results (the three controllers) the
robots drive overlaid in the same world frame, each in the colour the
controller registry gave it (as in the figures) with its own trail, around
one shared reference, on a light-grey floor. The scene is recorded into a
Meshcat animation and saved with ``Meshcat.StaticHtml()``: one HTML file that
plays offline in a browser.

Meshcat draws no text, so the page gets an HTML overlay (inline, nothing
fetched): a legend naming each run's controller in its colour (and when a run
failed), and a clock showing the simulated time of the frame on screen (the
animation's time). The overlay's script also sets ``window.replayReady`` to
true once the browser has handled every embedded scene command and drawn a
frame after the last, so a program that screenshots the page can wait for it.

Meshcat animations hold only transforms and properties (objects added while
recording are not recorded), so every object exists from the start and the
trail is made of pre-made segments whose ``visible`` property switches on at
the time the robot has driven them.
"""

from __future__ import annotations

import gc
import html as html_text
import math
import re
import traceback
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from pydrake.geometry import (
    Box,
    Meshcat,
    MeshcatAnimation,
    MeshcatParams,
    Rgba,
    Shape,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.results import SimulationResult, atomic_write
from drake_wmr.systems.validation import fail, require, require_positive
from drake_wmr.wmr_plant import BASE_LINK, add_wmr_plant, robot_geometry

#: Chassis colour of a result that carries no colour (the URDF's blue).
DEFAULT_COLOR = (0.20, 0.40, 0.80)

#: Chassis colour of a robot after its run failed.
FAILED_COLOR = (0.45, 0.45, 0.45)

#: Meshcat folder that holds the whole replay.
REPLAY_PATH = "/drake/replay"

# The URDF visual painted in the controller's colour.
_CHASSIS_VISUAL = "chassis"
# Heights [m] of the reference line and the trails above the floor; the
# trails sit above the reference so both stay visible where they coincide.
_REFERENCE_Z = 0.004
_TRAIL_Z = 0.008
# The floor: light grey, its top just below Meshcat's grid (z = 0) so the grid
# stays visible on it; thickness [m].
_FLOOR_COLOR = (0.85, 0.85, 0.85)
_FLOOR_THICKNESS = 0.01
_FLOOR_TOP = -0.001
# Margin [m] around every path and robot: holds a robot (0.5 m x 0.53 m) at
# the edge.
_SCENE_MARGIN = 0.5
# How StaticHtml embeds each scene command: a fetch of a data: URL whose
# bytes go to the viewer.
_EMBEDDED_COMMAND = 'fetch("data:application/octet-binary;base64,'
# A few thousand vertices draw any path smoothly; a 1 kHz log has more.
_MAX_REFERENCE_VERTICES = 2000
# Robots at the same pose would flicker (coplanar faces); robot i is lifted
# by i times this [m], far below what the eye reads as height.
_ROBOT_LIFT = 0.002


def write_replay(
    results: SimulationResult | list[SimulationResult],
    path: str,
    *,
    meshcat: Meshcat | None = None,
    fps: float = 30,
    trail_segments: int = 60,
    show_reference: bool = True,
) -> str:
    """Record ``results`` into one Meshcat scene and save it as HTML at ``path``.

    Args:
        results: one run, or several (e.g. the three controllers on one
            scenario and plant) to drive overlaid in one scene (one world
            frame), each robot in its run's ``metadata["color"]``.
        path: the HTML file to write (atomically: a temporary file beside it,
            then a rename); its folder is created if missing.
        meshcat: a Meshcat to draw into: the folder :data:`REPLAY_PATH` is
            cleared first and its animation replaced; it stays open. When
            None, a private Meshcat is opened (on an ephemeral localhost
            port) and shut down before returning, also on error.
        fps: animation frames per second [1/s]; the pose is sampled at this
            rate (linear interpolation of the log).
        trail_segments: number of pieces each robot's trail is cut into; a
            piece appears once the robot has driven all of it.
        show_reference: draw the reference path q_r as a static line (from
            the run whose log of it lasts longest: a failed log ends early).

    Returns:
        ``path``.

    The page shows a legend (each run's controller in its colour, and when
    a failed run failed) and a clock with the simulated time of the frame on
    screen. A robot is placed at the logged [x, y, θ] of its run, at the logged
    ``chassis_height`` (the axle midpoint above the floor; the wheel radius
    when absent); its wheels roll with the logged ``V``. The chassis tilt is
    not shown (the log has its magnitude, not its axis). A failed run's robot
    stops at its last valid sample, turns grey at the failure time and gets a
    ball in its colour above it.
    """
    runs = [results] if isinstance(results, SimulationResult) else list(results)
    require(len(runs) > 0, "results", results, "hold at least one result")
    require_positive("fps", fps)
    require(
        isinstance(trail_segments, int) and trail_segments >= 1,
        "trail_segments",
        trail_segments,
        "be a positive integer",
    )
    tracks = [_robot_track(run, fps) for run in runs]
    if meshcat is not None:
        html = _record(meshcat, runs, tracks, fps, trail_segments, show_reference)
    else:
        own = Meshcat(MeshcatParams(host="localhost", port=0))
        try:
            html = _record(own, runs, tracks, fps, trail_segments, show_reference)
        except BaseException as error:
            # The traceback's frames hold the Meshcat too; let it go with ours.
            traceback.clear_frames(error.__traceback__)
            raise
        finally:
            # Meshcat has no close(): its server thread stops when the last
            # reference goes, so drop ours and collect now, not some day.
            del own
            gc.collect()
    return atomic_write(path, lambda handle: handle.write(html), binary=False)


@dataclass
class _Track:
    """A run resampled on the animation's frames."""

    frames: np.ndarray  # frame numbers (int)
    times: np.ndarray  # their times [s]
    pose: np.ndarray  # (n, 3) x [m], y [m], θ [rad]
    height: np.ndarray  # (n,) axle midpoint above the floor [m]
    wheel_angle: np.ndarray  # (n, 2) right, left wheel rotation [rad]
    failed_at: float | None  # time the run failed [s], None if it did not
    fps: float  # frames per second [1/s]


@dataclass(frozen=True)
class _Visual:
    """One visual geometry of the robot, posed in the base frame."""

    name: str
    body: str  # BASE_LINK or a wheel link
    shape: Shape
    X_BodyG: RigidTransform
    rgba: Rgba


@dataclass(frozen=True)
class _RobotModel:
    visuals: tuple[_Visual, ...]
    wheel_bodies: tuple[str, str]  # right, left
    X_BaseWheel: tuple[RigidTransform, RigidTransform]
    wheel_radius: float
    half_axle: float


def _record(meshcat, runs, tracks, fps, trail_segments, show_reference) -> str:
    """Draw the scene, record the animation, return the static HTML."""
    model = _robot_model()
    meshcat.Delete(REPLAY_PATH)
    names = _unique_names([run.controller for run in runs])
    low, high = _scene_box(runs, tracks)
    _add_floor(meshcat, low, high)
    q_r = _longest_reference(runs)
    if show_reference and len(q_r):
        stride = max(1, math.ceil(len(q_r) / _MAX_REFERENCE_VERTICES))
        q_r = q_r[np.unique(np.r_[np.arange(0, len(q_r), stride), len(q_r) - 1])]
        vertices = np.vstack([q_r[:, 0], q_r[:, 1], np.full(len(q_r), _REFERENCE_Z)])
        meshcat.SetLine(
            f"{REPLAY_PATH}/reference",
            np.asfortranarray(vertices),
            line_width=3.0,
            rgba=Rgba(0.1, 0.1, 0.1, 1.0),
        )
    colors = [_rgb(run.metadata.get("color")) for run in runs]
    for index, (name, track, color) in enumerate(
        zip(names, tracks, colors, strict=True)
    ):
        _add_robot(meshcat, f"{REPLAY_PATH}/{name}/robot", model, color)
        _add_trail(meshcat, f"{REPLAY_PATH}/{name}/trail", track, color, trail_segments)
        _set_initial_pose(meshcat, f"{REPLAY_PATH}/{name}", model, track, index)

    animation = MeshcatAnimation(frames_per_second=fps)
    for index, (name, track) in enumerate(zip(names, tracks, strict=True)):
        root = f"{REPLAY_PATH}/{name}"
        _animate_robot(animation, root, model, track, index)
        _animate_trail(animation, f"{root}/trail", track, trail_segments)
        _animate_failure(animation, f"{root}/robot", track)
    meshcat.SetAnimation(animation)
    _aim_camera(meshcat, low, high)
    duration = max(float(track.times[-1]) for track in tracks)
    return _with_overlay(meshcat.StaticHtml(), runs, tracks, colors, duration)


def _robot_track(run: SimulationResult, fps: float) -> _Track:
    """Resample ``run`` on frames of 1/fps, up to its last valid sample."""
    q = np.asarray(run.signals.get("q", np.zeros((0, 3))), dtype=float)
    if q.ndim != 2 or q.shape[1] != 3 or len(q) != len(run.t):
        fail(f"{run.label}.q", q.shape, f"have shape ({len(run.t)}, 3)")
    valid = _finite_rows(run, "q")
    valid = valid[np.isfinite(run.t[valid])]
    if valid.size == 0:
        fail(f"{run.label}.q", "no finite sample", "hold at least one finite pose")
    t, q = np.asarray(run.t, dtype=float)[valid], q[valid]
    # Frames from the first sample to just past the last, which holds the last
    # valid pose (np.interp clamps): a failed run stops exactly there.
    first, last = math.ceil(t[0] * fps - 1e-9), math.ceil(t[-1] * fps - 1e-9)
    frames = np.arange(first, last + 1)
    times = frames / fps
    pose = np.column_stack([np.interp(times, t, q[:, k]) for k in range(3)])
    model = _robot_model()
    height = _signal_or(run, "chassis_height", valid, model.wheel_radius)
    wheel_rate = _wheel_rates(run, valid, model)
    wheel_angle = np.column_stack(
        [
            np.interp(times, t, _cumulative_integral(t, wheel_rate[:, k]))
            for k in range(2)
        ]
    )
    failed_at = None
    if not run.ok:
        failed_at = float(t[-1] if run.failure_time is None else run.failure_time)
    return _Track(
        frames=frames.astype(int),
        times=times,
        pose=pose,
        height=np.interp(times, t, height),
        wheel_angle=wheel_angle,
        failed_at=failed_at,
        fps=fps,
    )


@lru_cache(maxsize=1)
def _robot_model() -> _RobotModel:
    """The robot's visuals, wheel placement, r and R, read from the URDF."""
    wmr = add_wmr_plant(DiagramBuilder(), add_floor=False)
    plant, scene_graph, model_instance = wmr
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    visuals = []
    wheels = {}
    for body_index in plant.GetBodyIndices(model_instance):
        body = plant.get_body(body_index)
        if body.name() != BASE_LINK:
            wheels[body.name()] = plant.CalcRelativeTransform(
                context, base.body_frame(), body.body_frame()
            )
        for geometry in plant.GetVisualGeometriesForBody(body):
            properties = inspector.GetIllustrationProperties(geometry)
            rgba = properties.GetPropertyOrDefault(
                "phong", "diffuse", Rgba(0.9, 0.9, 0.9, 1.0)
            )
            visuals.append(
                _Visual(
                    name=inspector.GetName(geometry).split("::")[-1],
                    body=body.name(),
                    # A copy: the scene graph that owns the shape goes away.
                    shape=inspector.GetShape(geometry).Clone(),
                    X_BodyG=inspector.GetPoseInFrame(geometry),
                    rgba=rgba,
                )
            )
    # Right wheel first (negative y), as everywhere in drake-wmr.
    right, left = sorted(wheels, key=lambda name: wheels[name].translation()[1])
    geometry = robot_geometry(wmr)
    return _RobotModel(
        visuals=tuple(visuals),
        wheel_bodies=(right, left),
        X_BaseWheel=(wheels[right], wheels[left]),
        wheel_radius=geometry.wheel_radius,
        half_axle=geometry.half_axle,
    )


def _add_robot(meshcat, root, model: _RobotModel, color) -> None:
    """The robot's visuals under ``root``, the chassis in ``color``."""
    for visual in model.visuals:
        rgba = Rgba(*color, 1.0) if visual.name == _CHASSIS_VISUAL else visual.rgba
        path = f"{root}/{visual.body}/{visual.name}"
        meshcat.SetObject(path, visual.shape, rgba)
        meshcat.SetTransform(path, visual.X_BodyG)
        if visual.name == _CHASSIS_VISUAL:
            failed = f"{root}/{visual.body}/{visual.name}_failed"
            meshcat.SetObject(failed, visual.shape, Rgba(*FAILED_COLOR, 1.0))
            meshcat.SetTransform(failed, visual.X_BodyG)
            meshcat.SetProperty(failed, "visible", False)
    # Over a grey chassis, the marker in the controller's colour says whose.
    marker = f"{root}/failure_marker"
    meshcat.SetObject(marker, Sphere(0.06), Rgba(*color, 1.0))
    meshcat.SetTransform(marker, RigidTransform([0.0, 0.0, 0.35]))
    meshcat.SetProperty(marker, "visible", False)


def _add_trail(meshcat, root, track: _Track, color, segments: int) -> None:
    """Pre-made, hidden pieces of the driven path (shown by the animation)."""
    for k, (start, stop) in enumerate(_segment_bounds(len(track.times), segments)):
        piece = track.pose[start : stop + 1]
        vertices = np.vstack([piece[:, 0], piece[:, 1], np.full(len(piece), _TRAIL_Z)])
        path = f"{root}/{k}"
        meshcat.SetLine(
            path, np.asfortranarray(vertices), line_width=3.0, rgba=Rgba(*color, 1.0)
        )
        meshcat.SetProperty(path, "visible", False)


def _set_initial_pose(meshcat, root, model, track: _Track, index: int) -> None:
    meshcat.SetTransform(f"{root}/robot", _base_pose(track, 0, index))
    for side in range(2):
        body = model.wheel_bodies[side]
        meshcat.SetTransform(f"{root}/robot/{body}", _wheel_pose(model, track, 0, side))


def _animate_robot(animation, root, model, track: _Track, index: int) -> None:
    for i, frame in enumerate(track.frames):
        frame = int(frame)
        animation.SetTransform(frame, f"{root}/robot", _base_pose(track, i, index))
        for side in range(2):
            animation.SetTransform(
                frame,
                f"{root}/robot/{model.wheel_bodies[side]}",
                _wheel_pose(model, track, i, side),
            )


def _animate_trail(animation, root, track: _Track, segments: int) -> None:
    first = int(track.frames[0])
    for k, (_, stop) in enumerate(_segment_bounds(len(track.times), segments)):
        animation.SetProperty(first, f"{root}/{k}", "visible", False)
        animation.SetProperty(int(track.frames[stop]), f"{root}/{k}", "visible", True)


def _animate_failure(animation, root, track: _Track) -> None:
    """Swap the chassis to grey and show the marker from the failure time on."""
    first = int(track.frames[0])
    chassis = f"{root}/{BASE_LINK}/{_CHASSIS_VISUAL}"
    switches = [(chassis, True), (f"{chassis}_failed", False)]
    switches.append((f"{root}/failure_marker", False))
    for path, visible in switches:
        animation.SetProperty(first, path, "visible", visible)
    if track.failed_at is None:
        return
    # The frame of the failure time (Meshcat's floor rule), the robot being
    # frozen at its last valid pose from there on.
    frame = max(first, math.floor(track.failed_at * track.fps + 1e-9))
    for path, visible in switches:
        animation.SetProperty(frame, path, "visible", not visible)


def _scene_box(runs, tracks) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper (x, y) corners [m] of every path and robot, with margin."""
    points = [track.pose[:, :2] for track in tracks]
    for run in runs:
        rows = _finite_rows(run, "q_r")
        if rows.size:
            points.append(run.signals["q_r"][rows, :2])
    xy = np.vstack(points)
    return xy.min(axis=0) - _SCENE_MARGIN, xy.max(axis=0) + _SCENE_MARGIN


def _add_floor(meshcat, low, high) -> None:
    """A light-grey slab under the scene box, wider by the box's own size.

    Wider so the floor, not the background, fills the camera's view.
    """
    size = high - low
    meshcat.SetObject(
        f"{REPLAY_PATH}/floor",
        Box(2.0 * size[0], 2.0 * size[1], _FLOOR_THICKNESS),
        Rgba(*_FLOOR_COLOR, 1.0),
    )
    center = [*(0.5 * (low + high)), _FLOOR_TOP - 0.5 * _FLOOR_THICKNESS]
    meshcat.SetTransform(f"{REPLAY_PATH}/floor", RigidTransform(center))


def _aim_camera(meshcat, low, high) -> None:
    """Look down at about 60° onto the scene box."""
    extent = float(np.max(high - low))
    target = np.array([*(0.5 * (low + high)), 0.0])
    # At 0.8 extents the 75° field of view spans the box with a little room.
    camera = target + extent * np.array([0.0, -0.4, 0.7])
    meshcat.SetCameraPose(camera, target)


def _with_overlay(page: str, runs, tracks, colors, duration: float) -> str:
    """``page`` (Meshcat's StaticHtml) with the legend, the clock, the flag.

    The script goes into Meshcat's own, just before its first embedded
    command: a script of its own could run after some commands were handled
    (the browser may run their fetches between two scripts), and the count
    behind ``window.replayReady`` would never be reached.
    """
    commands = page.count(_EMBEDDED_COMMAND)
    body = re.search(r"<body\b[^>]*>", page)
    if commands == 0 or body is None:
        raise RuntimeError(
            "Meshcat's StaticHtml page has no <body> or no embedded command "
            f"({_EMBEDDED_COMMAND}...): this pydrake writes a page that "
            "drake_wmr.replay does not know how to annotate"
        )
    entries = []
    for run, track, color in zip(runs, tracks, colors, strict=True):
        swatch = _hex(color)
        note = ""
        if track.failed_at is not None:
            why = f": {run.failure}" if run.failure else ""
            text = html_text.escape(f"failed at {track.failed_at:.2f} s{why}")
            note = f' <span class="replay-failed">{text}</span>'
        entries.append(
            f'<li data-color="{swatch}"><span class="replay-swatch" '
            f'style="background:{swatch}"></span>'
            f"{html_text.escape(run.controller)}{note}</li>"
        )
    overlay = _OVERLAY.format(entries="\n    ".join(entries), duration=duration)
    script = _OVERLAY_SCRIPT.replace("EXPECTED_COMMANDS", str(commands))
    at = page.index(_EMBEDDED_COMMAND)
    page = page[:at] + script + page[at:]
    return page[: body.end()] + overlay + page[body.end() :]


# Fixed over the top-left corner (Meshcat's controls are top right), above the
# canvas; inline so the page stays self-contained.
_OVERLAY = """
  <style>
    #replay-overlay {{
      position: fixed; left: 12px; top: 12px; z-index: 1000;
      padding: 6px 10px; border-radius: 4px;
      background: rgba(255, 255, 255, 0.85); color: #222;
      font: 14px/1.5 sans-serif; pointer-events: none;
    }}
    #replay-clock {{ font-weight: bold; font-variant-numeric: tabular-nums; }}
    #replay-legend {{ list-style: none; margin: 0; padding: 0; }}
    .replay-swatch {{
      display: inline-block; width: 14px; height: 14px; margin-right: 6px;
      vertical-align: -2px; border-radius: 2px;
    }}
    .replay-failed {{ color: #737373; }}
  </style>
  <div id="replay-overlay">
    <div id="replay-clock">t = <span id="replay-time">0.00</span> s
      of {duration:.2f} s</div>
    <ul id="replay-legend">
    {entries}
    </ul>
  </div>
"""

# The animation's time is the simulated time: keyframe k is at k / fps s.
_OVERLAY_SCRIPT = """
    // drake-wmr replay overlay: the clock, and window.replayReady once every
    // embedded command is handled and a frame is drawn after the last.
    window.replayReady = false;
    window.replayCommandsHandled = 0;
    (function () {
      const expected = EXPECTED_COMMANDS;
      const handle = viewer.handle_command_bytearray.bind(viewer);
      viewer.handle_command_bytearray = function (bytes) {
        handle(bytes);
        window.replayCommandsHandled += 1;
        if (window.replayCommandsHandled === expected) {
          requestAnimationFrame(() => requestAnimationFrame(() => {
            window.replayReady = true;
          }));
        }
      };
      const time = document.getElementById("replay-time");
      function tick() {
        time.textContent = viewer.animator.time.toFixed(2);
        requestAnimationFrame(tick);
      }
      requestAnimationFrame(tick);
    })();

"""


def _base_pose(track: _Track, i: int, index: int) -> RigidTransform:
    x, y, theta = track.pose[i]
    z = track.height[i] + index * _ROBOT_LIFT
    return RigidTransform(RollPitchYaw(0.0, 0.0, theta), [x, y, z])


def _wheel_pose(model: _RobotModel, track: _Track, i: int, side: int) -> RigidTransform:
    spin = RigidTransform(RollPitchYaw(0.0, track.wheel_angle[i, side], 0.0), [0, 0, 0])
    return model.X_BaseWheel[side] @ spin


def _wheel_rates(run, valid, model: _RobotModel) -> np.ndarray:
    """Rolling rates (v ± R w)/r of the right and left wheel [rad/s]."""
    V = run.signals.get("V")
    if V is None or np.shape(V) != (len(run.t), 2):
        return np.zeros((valid.size, 2))
    V = np.nan_to_num(np.asarray(V, dtype=float)[valid])
    v, w = V[:, 0], V[:, 1]
    R, r = model.half_axle, model.wheel_radius
    return np.column_stack([(v + R * w) / r, (v - R * w) / r])


def _cumulative_integral(t: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Trapezoidal ∫ rate dt from t[0], one value per sample."""
    steps = 0.5 * (rate[1:] + rate[:-1]) * np.diff(t)
    return np.concatenate([[0.0], np.cumsum(steps)])


def _signal_or(run, name: str, rows: np.ndarray, default: float) -> np.ndarray:
    """Signal ``name`` at ``rows`` with non-finite values (or none) as ``default``."""
    value = run.signals.get(name)
    if value is None or np.shape(value)[:1] != (len(run.t),):
        return np.full(rows.size, default)
    value = np.asarray(value, dtype=float).reshape(len(run.t), -1)[rows, 0]
    return np.where(np.isfinite(value), value, default)


def _longest_reference(runs) -> np.ndarray:
    """The finite q_r samples of the run whose reference lasts longest.

    A failed run's log, so its reference too, ends at the failure.
    """
    best = np.zeros((0, 3))
    best_span = -math.inf
    for run in runs:
        rows = _finite_rows(run, "q_r")
        if rows.size and run.t[rows[-1]] - run.t[rows[0]] > best_span:
            best = np.asarray(run.signals["q_r"], dtype=float)[rows]
            best_span = run.t[rows[-1]] - run.t[rows[0]]
    return best


def _finite_rows(run, name: str) -> np.ndarray:
    """Indices of the samples where signal ``name`` is finite (none if absent)."""
    value = run.signals.get(name)
    if value is None or np.shape(value)[:1] != (len(run.t),):
        return np.zeros(0, dtype=int)
    value = np.asarray(value, dtype=float).reshape(len(run.t), -1)
    return np.flatnonzero(np.all(np.isfinite(value), axis=1))


def _segment_bounds(n: int, segments: int) -> list[tuple[int, int]]:
    """Cut samples 0..n-1 into at most ``segments`` pieces sharing end points."""
    if n < 2:
        return [(0, 0)]
    edges = np.unique(
        np.linspace(0, n - 1, min(segments, n - 1) + 1).round().astype(int)
    )
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def _unique_names(controllers: list[str]) -> list[str]:
    """Meshcat folder per run: the controller, numbered if it repeats."""
    names = []
    for index, controller in enumerate(controllers):
        clean = "".join(c if c.isalnum() or c in "_-" else "_" for c in controller)
        names.append(
            clean if controllers.count(controller) == 1 else f"{clean}_{index}"
        )
    return names


__all__ = [
    "DEFAULT_COLOR",
    "FAILED_COLOR",
    "REPLAY_PATH",
    "write_replay",
]


def _hex(rgb) -> str:
    """``#rrggbb`` of (r, g, b) in [0, 1]."""
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb)


def _rgb(color: str | None) -> tuple[float, float, float]:
    """(r, g, b) in [0, 1] of a ``#rrggbb`` colour; DEFAULT_COLOR for None."""
    if not color:
        return DEFAULT_COLOR
    return tuple(int(color[i : i + 2], 16) / 255.0 for i in (1, 3, 5))
