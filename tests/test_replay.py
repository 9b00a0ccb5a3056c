"""Meshcat HTML replays: the file, its embedded scene and animation, a browser.

The replay's scene travels inside the HTML as msgpack messages in base64
``data:`` URLs (Meshcat's ``StaticHtml``); a small msgpack reader
(``meshcat_messages.py``) opens them, so the tests check what the browser will
be told: objects, colours and the animation's keyframes, against values
computed here from the log.
"""

import base64
import fcntl
import gc
import io
import json
import math
import os
import re
import select
import shutil
import signal
import socket
import time
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from matplotlib.colors import rgb_to_hsv, to_rgb
from matplotlib.image import imread
from meshcat_messages import messages as _messages
from pydrake.geometry import Meshcat, MeshcatParams, Sphere

import drake_wmr.replay as replay
from drake_wmr import plots
from drake_wmr.controllers import controller_styles
from drake_wmr.replay import FAILED_COLOR, REPLAY_PATH, write_replay
from drake_wmr.results import make_synthetic_result
from drake_wmr.scenario import default_controllers
from drake_wmr.systems.validation import ConfigError

CONTROLLERS = ("SMC", "TSMC", "BEL-TSMC")
#: The registry's colour of each default entry, as (r, g, b) in [0, 1].
COLORS = {
    name: to_rgb(style.color)
    for name, style in controller_styles(default_controllers()).items()
}
FPS = 30


# ---------------------------------------------------------------- the file


def test_replay_is_self_contained_and_holds_the_scene(tmp_path):
    runs = [make_synthetic_result(controller=c, duration=1.0) for c in CONTROLLERS]
    path = str(tmp_path / "sub" / "all.html")
    assert write_replay(runs, path, trail_segments=4) == path
    html = Path(path).read_text(encoding="utf-8")
    assert html.lstrip().lower().startswith("<!doctype html")
    # Nothing is fetched from outside: no external scripts, styles, images.
    tags = re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html, flags=re.I)
    assert tags, "the page has no script tags at all"
    for tag in tags:
        assert not re.search(r"(?:src|href)\s*=\s*[\"']?\s*(?:https?:)?//", tag), tag
    paths = {m.get("path") for m in _messages(html)}
    assert f"{REPLAY_PATH}/reference" in paths
    for controller in CONTROLLERS:
        root = f"{REPLAY_PATH}/{controller}"
        for part in ("chassis", "chassis_failed", "heading_marker"):
            assert f"{root}/robot/base_link/{part}" in paths
        for wheel in ("wheel_right", "wheel_left"):
            assert f"{root}/robot/{wheel}/{wheel}_visual" in paths
        assert {f"{root}/trail/{k}" for k in range(4)} <= paths
        assert f"{root}/trail/4" not in paths
    assert not [name for name in os.listdir(tmp_path / "sub") if name != "all.html"]


def test_the_legend_names_each_run_in_its_colour(tmp_path):
    runs = [make_synthetic_result(controller=c, duration=1.0) for c in CONTROLLERS]
    runs.append(make_synthetic_result(controller="a <law> & co", duration=1.0))
    html = _write(runs, tmp_path)
    legend = _overlay(html).find("ul")
    assert legend.get("id") == "replay-legend"
    entries = legend.findall("li")
    assert ["".join(li.itertext()).strip() for li in entries] == [
        *CONTROLLERS,
        "a <law> & co",
    ]
    objects = _objects(html)
    names = replay._unique_names([run.controller for run in runs])
    for li, name in zip(entries, names, strict=True):
        swatch = li.find("span")
        assert swatch.get("class") == "replay-swatch"
        assert swatch.get("style") == f"background:{li.get('data-color')}"
        # The chassis's colour, which for the registry's entries is theirs.
        chassis = objects[f"{REPLAY_PATH}/{name}/robot/base_link/chassis"]
        _assert_colour(chassis["materials"][0]["color"], to_rgb(li.get("data-color")))
    for li, controller in zip(entries, CONTROLLERS, strict=False):
        np.testing.assert_allclose(
            to_rgb(li.get("data-color")), COLORS[controller], atol=1.01 / 255
        )
    assert to_rgb(entries[-1].get("data-color")) == pytest.approx(
        replay.DEFAULT_COLOR, abs=1.01 / 255
    )


def test_the_clock_and_the_ready_flag_hook_into_meshcat(tmp_path):
    runs = [
        make_synthetic_result(controller=c, duration=d)
        for c, d in [("SMC", 1.0), ("TSMC", 2.5)]
    ]
    html = _write(runs, tmp_path)
    clock = _overlay(html).find("div")
    assert clock.get("id") == "replay-clock"
    assert clock.find("span").get("id") == "replay-time"
    # The longest run's end, the time the animation stops at.
    assert " ".join("".join(clock.itertext()).split()) == "t = 0.00 s of 2.50 s"
    # The script counts every embedded command, and is in place before the
    # first one can be handled: inside Meshcat's script, just ahead of it.
    commands = html.count(replay._EMBEDDED_COMMAND)
    assert commands == len(_messages(html))
    script = html[: html.index(replay._EMBEDDED_COMMAND)]
    assert script.rstrip().endswith("})();")
    assert f"const expected = {commands};" in script
    assert "viewer.animator.time" in script and "window.replayReady = true" in script
    assert script.rindex("<script") > script.index('<div id="meshcat-pane">')


def test_the_floor_lies_under_every_path(tmp_path):
    runs = [make_synthetic_result(controller=c, duration=2.0) for c in CONTROLLERS]
    runs[0].signals["q"] = runs[0].q + [3.0, -2.0, 0.0]  # far away
    html = _write(runs, tmp_path)
    floor = _objects(html)[f"{REPLAY_PATH}/floor"]
    (geometry,) = floor["geometries"]
    assert geometry["type"] == "BoxGeometry"
    _assert_colour(floor["materials"][0]["color"], (0.85, 0.85, 0.85))
    (matrix,) = [
        m["matrix"]
        for m in _messages(html)
        if m["type"] == "set_transform" and m["path"] == f"{REPLAY_PATH}/floor"
    ]
    center = np.asarray(matrix)[12:15]
    half = 0.5 * np.array([geometry["width"], geometry["height"], geometry["depth"]])
    assert center[2] + half[2] < 0  # under the grid and the wheels
    assert center[2] + half[2] > -0.01  # but not far under
    xy = np.vstack([run.q[:, :2] for run in runs] + [run.q_r[:, :2] for run in runs])
    assert np.all(xy - 0.5 >= center[:2] - half[:2])
    assert np.all(xy + 0.5 <= center[:2] + half[:2])


def test_geometry_and_colours_match_the_urdf_and_the_controllers(tmp_path):
    runs = [make_synthetic_result(controller=c, duration=0.5) for c in CONTROLLERS]
    objects = _objects(_write(runs, tmp_path, trail_segments=2))
    figure = plots.make_xy_figure(runs)
    chassis_colours = set()
    for controller in CONTROLLERS:
        robot = f"{REPLAY_PATH}/{controller}/robot"
        chassis = objects[f"{robot}/base_link/chassis"]
        geometry = chassis["geometries"][0]
        assert geometry["type"] == "BoxGeometry"
        assert [geometry["width"], geometry["height"], geometry["depth"]] == [
            0.5,
            0.4,
            0.08,
        ]
        colour = chassis["materials"][0]["color"]
        chassis_colours.add(colour)
        _assert_colour(colour, COLORS[controller])
        # The same colour as the run's path in the figures.
        (path,) = [
            line
            for line in figure.axes[0].get_lines()
            if line.get_label() == controller
        ]
        _assert_colour(colour, to_rgb(path.get_color()))
        failed = objects[f"{robot}/base_link/chassis_failed"]
        _assert_colour(failed["materials"][0]["color"], FAILED_COLOR)
        marker = objects[f"{robot}/failure_marker"]
        _assert_colour(marker["materials"][0]["color"], COLORS[controller])
        for k in range(2):
            trail = objects[f"{REPLAY_PATH}/{controller}/trail/{k}"]
            _assert_colour(trail["materials"][0]["color"], COLORS[controller])
        wheel = objects[f"{robot}/wheel_left/wheel_left_visual"]["geometries"][0]
        assert wheel["type"] == "CylinderGeometry"
        assert wheel["radiusTop"] == wheel["radiusBottom"] == 0.05
        assert wheel["height"] == 0.03
    assert len(chassis_colours) == 3


def test_the_robot_follows_the_logged_pose(tmp_path):
    run = make_synthetic_result(controller="TSMC", duration=1.0, dt=0.01)
    run.signals["chassis_height"] = 0.05 + 0.01 * run.t  # a visible trend
    tracks = _tracks(_write(run, tmp_path))
    robot = f"{REPLAY_PATH}/TSMC/robot"
    position = tracks[(robot, ".position")]
    quaternion = tracks[(robot, ".quaternion")]
    assert [key["time"] for key in position] == list(range(FPS + 1))
    for key, rotation in zip(position, quaternion, strict=True):
        t = key["time"] / FPS
        x, y, theta = (np.interp(t, run.t, run.q[:, k]) for k in range(3))
        z = 0.05 + 0.01 * t
        np.testing.assert_allclose(key["value"], [x, y, z], atol=1e-9)
        # three.js order (x, y, z, w); a pure yaw about +z.
        expected = [0, 0, math.sin(theta / 2), math.cos(theta / 2)]
        _assert_same_rotation(rotation["value"], expected)


def test_the_wheels_roll_with_the_logged_velocity(tmp_path):
    run = make_synthetic_result(controller="SMC", duration=1.0, dt=0.001)
    run.signals["V"] = np.tile([0.5, 1.0], (len(run.t), 1))  # v [m/s], w [rad/s]
    tracks = _tracks(_write(run, tmp_path))
    robot = f"{REPLAY_PATH}/SMC/robot"
    # After 1 s: right wheel (0.5 + 0.25 * 1) / 0.05 = 15 rad, left 5 rad,
    # both about the wheel axis +y, the wheels at y = -0.25 and +0.25.
    for wheel, angle, y in (("wheel_right", 15.0, -0.25), ("wheel_left", 5.0, 0.25)):
        last = tracks[(f"{robot}/{wheel}", ".quaternion")][-1]["value"]
        _assert_same_rotation(last, [0, math.sin(angle / 2), 0, math.cos(angle / 2)])
        first = tracks[(f"{robot}/{wheel}", ".position")][0]["value"]
        np.testing.assert_allclose(first, [0, y, 0], atol=1e-12)


def test_the_trail_grows_behind_the_robot(tmp_path):
    run = make_synthetic_result(controller="BEL-TSMC", duration=2.0)
    html = _write(run, tmp_path, trail_segments=7)
    tracks, objects = _tracks(html), _objects(html)
    root = f"{REPLAY_PATH}/BEL-TSMC"
    position = {k["time"]: k["value"] for k in tracks[(f"{root}/robot", ".position")]}
    shown_at = []
    for k in range(7):
        keys = tracks[(f"{root}/trail/{k}", ".visible")]
        assert keys[0] == {"time": 0, "value": False}
        (switch,) = [key["time"] for key in keys if key["value"]]
        shown_at.append(switch)
        vertices = _float32(objects[f"{root}/trail/{k}"]).reshape(-1, 3)
        # The piece that appears at frame f ends where the robot is at f:
        # the trail never shows the future.
        np.testing.assert_allclose(vertices[-1, :2], position[switch][:2], atol=1e-5)
    assert shown_at == sorted(shown_at) and len(set(shown_at)) == 7
    assert shown_at[-1] == 2 * FPS
    first = _float32(objects[f"{root}/trail/0"]).reshape(-1, 3)
    np.testing.assert_allclose(first[0, :2], run.q[0, :2], atol=1e-5)
    reference = _float32(objects[f"{REPLAY_PATH}/reference"]).reshape(-1, 3)
    np.testing.assert_allclose(reference[:, :2], run.q_r[:, :2], atol=1e-5)


def test_a_failed_run_stops_and_turns_grey_at_its_failure_time(tmp_path):
    run = make_synthetic_result(controller="SMC", duration=1.0, dt=0.01)
    keep = run.t <= 0.6 + 1e-9
    run.t = run.t[keep]
    run.signals = {name: value[keep] for name, value in run.signals.items()}
    run.signals["q"][-1] = np.nan  # the sample that blew up
    run.status, run.failure, run.failure_time = "failed", "tipped over", 0.6
    ok = make_synthetic_result(controller="TSMC", duration=1.0, dt=0.01)
    html = _write([run, ok], tmp_path)
    tracks = _tracks(html)
    robot = f"{REPLAY_PATH}/SMC/robot"
    position = tracks[(robot, ".position")]
    # The last finite sample (t = 0.59 s) is held from frame 18 (0.6 s) on.
    assert position[-1]["time"] == 18
    np.testing.assert_allclose(position[-1]["value"][:2], run.q[-2, :2], atol=1e-9)
    at_failure = 18  # 0.6 s * 30 fps
    for part, before in (
        ("base_link/chassis", True),
        ("base_link/chassis_failed", False),
        ("failure_marker", False),
    ):
        keys = tracks[(f"{robot}/{part}", ".visible")]
        assert keys == [
            {"time": 0, "value": before},
            {"time": at_failure, "value": not before},
        ], part
    # The shared reference is the longest one, the failed log's ends early.
    reference = _float32(_objects(html)[f"{REPLAY_PATH}/reference"]).reshape(-1, 3)
    np.testing.assert_allclose(reference[-1, :2], ok.q_r[-1, :2], atol=1e-5)
    # The legend says so, in grey, and what happened.
    smc, tsmc = _overlay(html).find("ul").findall("li")
    (note,) = smc.findall("span[@class='replay-failed']")
    assert note.text == "failed at 0.60 s: tipped over"
    assert not tsmc.findall("span[@class='replay-failed']")
    # The run that went well keeps its colour to the end.
    keys = tracks[(f"{REPLAY_PATH}/TSMC/robot/base_link/chassis", ".visible")]
    assert keys == [{"time": 0, "value": True}]


def test_defaults_for_missing_signals_names_and_colours(tmp_path):
    bare = make_synthetic_result(controller="my law", duration=0.5)
    del bare.signals["chassis_height"], bare.signals["V"], bare.signals["q_r"]
    twin = make_synthetic_result(controller="my law", duration=0.5)
    html = _write([bare, twin], tmp_path)
    objects, tracks = _objects(html), _tracks(html)
    assert f"{REPLAY_PATH}/reference" in objects  # from the twin
    for index in range(2):  # same controller twice: numbered folders
        robot = f"{REPLAY_PATH}/my_law_{index}/robot"
        chassis = objects[f"{robot}/base_link/chassis"]
        _assert_colour(chassis["materials"][0]["color"], replay.DEFAULT_COLOR)
    robot = f"{REPLAY_PATH}/my_law_0/robot"
    # No chassis_height: the axle at the wheel radius; no V: wheels still.
    assert {key["value"][2] for key in tracks[(robot, ".position")]} == {0.05}
    for key in tracks[(f"{robot}/wheel_left", ".quaternion")]:
        _assert_same_rotation(key["value"], [0, 0, 0, 1])
    hidden = _write(bare, tmp_path, show_reference=False)
    assert f"{REPLAY_PATH}/reference" not in _objects(hidden)


def test_its_own_meshcat_is_shut_down_also_on_error(tmp_path, monkeypatch):
    ports = []

    def recording_meshcat(*args, **kwargs):
        meshcat = Meshcat(*args, **kwargs)
        ports.append(meshcat.port())
        return meshcat

    monkeypatch.setattr(replay, "Meshcat", recording_meshcat)
    run = make_synthetic_result(duration=0.2)
    write_replay(run, str(tmp_path / "ok.html"))

    def broken_camera(*args):
        raise RuntimeError("camera broke")

    monkeypatch.setattr(replay, "_aim_camera", broken_camera)
    with pytest.raises(RuntimeError, match="camera broke"):
        write_replay(run, str(tmp_path / "broken.html"))
    assert len(ports) == 2
    for port in ports:
        with pytest.raises(ConnectionRefusedError):
            socket.create_connection(("localhost", port), timeout=2).close()
    assert os.listdir(tmp_path) == ["ok.html"]  # no half-written file


def test_a_given_meshcat_is_drawn_into_and_left_open(tmp_path):
    meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
    try:
        meshcat.SetObject(f"{REPLAY_PATH}/stale", Sphere(1.0))
        write_replay(
            make_synthetic_result(duration=0.2),
            str(tmp_path / "r.html"),
            meshcat=meshcat,
        )
        assert meshcat.HasPath(f"{REPLAY_PATH}/TSMC/robot/base_link/chassis")
        assert not meshcat.HasPath(f"{REPLAY_PATH}/stale")
        socket.create_connection(("localhost", meshcat.port()), timeout=2).close()
    finally:
        del meshcat
        gc.collect()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"fps": 0}, "fps"),
        ({"trail_segments": 0}, "trail_segments"),
        ({"trail_segments": 2.5}, "trail_segments"),
    ],
)
def test_bad_arguments_are_rejected(tmp_path, kwargs, field):
    with pytest.raises(ConfigError, match=f"^{field} must"):
        write_replay(make_synthetic_result(), str(tmp_path / "r.html"), **kwargs)


def test_an_empty_or_all_nan_run_is_rejected(tmp_path):
    with pytest.raises(ConfigError, match="results must"):
        write_replay([], str(tmp_path / "r.html"))
    run = make_synthetic_result()
    run.signals["q"][:] = np.nan
    with pytest.raises(ConfigError, match=r"paper/ideal/TSMC\.q must"):
        write_replay(run, str(tmp_path / "r.html"))
    assert not os.listdir(tmp_path)


# ------------------------------------------------------------- the browser


#: Flags that render WebGL in headless Chromium on a machine without a GPU
#: (SwiftShader, opted in explicitly: the silent fallback is deprecated).
#: The test drives Chromium over the DevTools protocol (on a pipe) and waits
#: for the page's own ``window.replayReady``; neither ``--timeout`` (real
#: time: too short on a loaded machine, "smc: only 8 pixels") nor
#: ``--virtual-time-budget`` (Chromium 156 hangs on Meshcat's render loop).
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-pipe",
]

#: A guard against a hung browser, not a speed requirement: on a loaded
#: machine a replay takes seconds to draw, here it may take minutes.
BROWSER_TIMEOUT = 300.0


def test_the_replay_renders_in_headless_chromium(tmp_path):
    chromium = shutil.which("chromium")
    if chromium is None:
        if os.environ.get("DRAKE_WMR_REQUIRE_BROWSER") == "1":
            pytest.fail("DRAKE_WMR_REQUIRE_BROWSER=1 but chromium is not on PATH")
        pytest.skip("headless Chromium not found: apt-get install chromium")
    runs = [make_synthetic_result(controller=c, duration=0.5) for c in CONTROLLERS]
    for i, run in enumerate(runs):  # apart by 0.7 m, so each robot shows
        run.signals["q"] = run.q + [0.0, 0.7 * (i - 1), 0.0]
    html = write_replay(runs, str(tmp_path / "all.html"))
    with _DevTools(chromium, html, tmp_path / "profile") as page:
        page.wait_for("window.replayReady === true")
        # The clock follows the animation: it leaves 0 as the robots drive.
        page.wait_for('document.getElementById("replay-time").textContent > "0.00"')
        left, top, right, bottom = page.evaluate(
            "(() => { const r = document.getElementById('replay-overlay')"
            ".getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; })()"
        )
        image = page.screenshot()
    assert image.shape[:2] == (600, 800)
    overlay = np.zeros(image.shape[:2], dtype=bool)
    overlay[int(top) : math.ceil(bottom), int(left) : math.ceil(right)] = True
    assert 0 < overlay.sum() < 0.1 * overlay.size  # a small legend in a corner
    problems = _scene_problems(image, ~overlay)
    assert not problems, problems
    # The legend's swatches are on screen, in the controllers' colours.
    for controller in CONTROLLERS:
        pixels = _colour_pixels(image, overlay, COLORS[controller])
        assert pixels >= 100, f"legend: {pixels} pixels of {controller}'s colour"


@pytest.mark.parametrize("background", [1.0, 0.5])  # white page, grey page
def test_the_screenshot_check_sees_an_empty_page(background):
    image = np.full((600, 800, 3), background)
    image[10:30, 550:800] = 0.0  # the "Open Controls" bar of the Meshcat page
    everywhere = np.ones(image.shape[:2], dtype=bool)
    problems = " ".join(_scene_problems(image, everywhere))
    assert "distinct colours" in problems
    for controller in CONTROLLERS:
        assert f"{controller}: only 0 pixels" in problems


def test_the_screenshot_check_ignores_the_legend():
    """A legend's swatches alone are not a rendered scene."""
    image = np.full((600, 800, 3), 0.5)
    for k, controller in enumerate(CONTROLLERS):
        image[10 + 40 * k : 40 + 40 * k, 10:40] = COLORS[controller]
    scene = np.ones(image.shape[:2], dtype=bool)
    scene[:200, :100] = False
    for controller in CONTROLLERS:
        assert f"{controller}: only 0 pixels" in " ".join(_scene_problems(image, scene))


class _DevTools:
    """Headless Chromium on ``html``, driven over the DevTools protocol.

    The protocol runs on a pipe (``--remote-debugging-pipe``: the browser
    reads commands on its fd 3 and writes answers on fd 4, JSON messages
    ending in NUL), so nothing listens on a port and no client library is
    needed. Every wait ends at one deadline, :data:`BROWSER_TIMEOUT` from the
    start; the browser and its helpers (one process group) are killed on exit.
    """

    def __init__(self, chromium, html, profile):
        self.deadline = time.monotonic() + BROWSER_TIMEOUT
        self.stderr = profile.parent / "chromium.stderr"
        to_browser, self._send_fd = os.pipe()
        self._receive_fd, from_browser = os.pipe()
        # Above 4, so that placing them on fds 3 and 4 cannot overwrite one.
        child = [
            fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
            for fd in (to_browser, from_browser)
        ]
        os.close(to_browser)
        os.close(from_browser)
        argv = [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"file://{html}",
        ]
        try:
            self.pid = os.posix_spawn(
                chromium,
                argv,
                os.environ,
                file_actions=[
                    (os.POSIX_SPAWN_DUP2, child[0], 3),
                    (os.POSIX_SPAWN_DUP2, child[1], 4),
                    (os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
                    (
                        os.POSIX_SPAWN_OPEN,
                        2,
                        str(self.stderr),
                        os.O_WRONLY | os.O_CREAT,
                        0o600,
                    ),
                ],
                setsid=True,  # its helpers go with it when killed
            )
        finally:
            for fd in child:
                os.close(fd)
        self._buffer = b""
        self._next_id = 0
        self.session = None

    def __enter__(self):
        try:
            while True:
                targets = self.call("Target.getTargets")["targetInfos"]
                pages = [t for t in targets if t["type"] == "page"]
                if pages:
                    break
                self._pause()
            (page,) = pages
            self.session = self.call(
                "Target.attachToTarget", targetId=page["targetId"], flatten=True
            )["sessionId"]
            # The window's viewport is smaller than --window-size: set it.
            self.call(
                "Emulation.setDeviceMetricsOverride",
                width=800,
                height=600,
                deviceScaleFactor=1,
                mobile=False,
            )
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc_info):
        try:
            self.session = None
            self.call("Browser.close")
        except (AssertionError, OSError):
            pass
        finally:
            try:
                os.killpg(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self.pid, 0)
            os.close(self._send_fd)
            os.close(self._receive_fd)

    def evaluate(self, expression: str):
        """The value of a JavaScript ``expression`` in the page."""
        answer = self.call(
            "Runtime.evaluate", expression=expression, returnByValue=True
        )
        assert "exceptionDetails" not in answer, answer["exceptionDetails"]
        return answer["result"].get("value")

    def wait_for(self, expression: str) -> None:
        """Until ``expression`` is true in the page (or the deadline)."""
        while not self.evaluate(expression):
            handled = self.evaluate("window.replayCommandsHandled")
            self._pause(f"waiting for {expression} (commands handled: {handled})")

    def screenshot(self) -> np.ndarray:
        """The page's viewport as RGB floats in [0, 1]."""
        data = self.call("Page.captureScreenshot", format="png")["data"]
        return imread(io.BytesIO(base64.b64decode(data)), format="png")[:, :, :3]

    def call(self, method: str, **params) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if self.session is not None:
            message["sessionId"] = self.session
        os.write(self._send_fd, json.dumps(message).encode() + b"\0")
        while True:
            answer = json.loads(self._receive())
            if answer.get("id") == self._next_id:
                assert "error" not in answer, f"{method}: {answer['error']}"
                return answer["result"]

    def _receive(self) -> bytes:
        while b"\0" not in self._buffer:
            left = self.deadline - time.monotonic()
            ready, _, _ = select.select([self._receive_fd], [], [], max(0.0, left))
            if not ready:
                self._fail("no answer from the browser")
            chunk = os.read(self._receive_fd, 1 << 20)
            if not chunk:
                self._fail("the browser closed its DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return message

    def _pause(self, doing: str = "waiting for the page") -> None:
        if time.monotonic() > self.deadline:
            self._fail(doing)
        time.sleep(0.2)

    def _fail(self, doing: str):
        tail = self.stderr.read_text(errors="replace")[-2000:]
        pytest.fail(f"headless Chromium, {BROWSER_TIMEOUT:.0f} s: {doing}\n{tail}")


def _scene_problems(image: np.ndarray, scene: np.ndarray) -> list[str]:
    """What says an RGB screenshot (floats in [0, 1]) shows no rendered scene.

    ``scene`` marks the pixels to judge (not the legend, whose swatches are
    in the controllers' colours too). The scene is grey (floor, grid,
    background); colour is the robots and their trails, so each controller's
    colour must cover a robot-sized patch.
    """
    problems = []
    if image.std() < 0.05:
        problems.append(f"nearly uniform (std {image.std():.3f})")
    rgb = (image * 255).astype(np.uint32)
    distinct = np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2])
    if len(distinct) < 200:
        problems.append(f"only {len(distinct)} distinct colours")
    for controller in CONTROLLERS:
        pixels = _colour_pixels(image, scene, COLORS[controller])
        if pixels < 500:
            problems.append(f"{controller}: only {pixels} pixels of its colour")
    return problems


def _colour_pixels(image: np.ndarray, where: np.ndarray, colour) -> int:
    """How many pixels at ``where`` have the hue of ``colour``.

    Shading changes brightness, not hue: pixels are matched by hue.
    """
    hsv = rgb_to_hsv(image)
    saturated = (hsv[..., 1] > 0.5) & (hsv[..., 2] > 0.25)
    hue = rgb_to_hsv(np.array(colour))[0]
    distance = np.abs((hsv[..., 0] - hue + 0.5) % 1.0 - 0.5)
    return int(np.sum(where & saturated & (distance < 0.03)))


# ------------------------------------------------------------- helpers


def _write(results, tmp_path, **kwargs) -> str:
    path = write_replay(results, str(tmp_path / "replay.html"), **kwargs)
    return Path(path).read_text(encoding="utf-8")


def _overlay(html: str) -> ElementTree.Element:
    """The page's legend and clock (well-formed markup, or this fails)."""
    (markup,) = re.findall(r'<div id="replay-overlay">.*?</ul>\s*</div>', html, re.S)
    return ElementTree.fromstring(markup)


def _objects(html: str) -> dict[str, dict]:
    """path -> the three.js object description of every set_object."""
    return {
        m["path"]: m["object"] for m in _messages(html) if m["type"] == "set_object"
    }


def _tracks(html: str) -> dict[tuple[str, str], list[dict]]:
    """(path, track name) -> keyframes [{"time": frame, "value": ...}]."""
    (animation,) = [m for m in _messages(html) if m["type"] == "set_animation"]
    tracks = {}
    for entry in animation["animations"]:
        assert entry["clip"]["fps"] == FPS
        for track in entry["clip"]["tracks"]:
            tracks[(entry["path"], track["name"])] = track["keys"]
    return tracks


def _float32(line: dict) -> np.ndarray:
    array = line["geometries"][0]["data"]["attributes"]["position"]["array"]
    assert array[0] == "ext"
    return np.frombuffer(array[2], dtype="<f4")


def _assert_colour(packed: int, rgb) -> None:
    """A three.js 0xRRGGBB colour is ``rgb`` to within one step of 1/255."""
    channels = [(packed >> shift) & 0xFF for shift in (16, 8, 0)]
    np.testing.assert_allclose(np.array(channels) / 255, rgb, atol=1.01 / 255)


def _assert_same_rotation(quaternion, expected) -> None:
    """Unit quaternions q and -q are the same rotation."""
    assert abs(float(np.dot(quaternion, expected))) == pytest.approx(1.0, abs=1e-9)
