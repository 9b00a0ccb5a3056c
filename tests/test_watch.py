"""``drake-wmr run --meshcat``: live runs, then the last run's recording served
until Ctrl-C, on the loopback interface only."""

import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import urllib.request

import numpy as np
import psutil
import pytest
from meshcat_messages import messages
from pydrake.geometry import Meshcat

import drake_wmr.watch as watch_module
from drake_wmr.scenario import load_scenario
from drake_wmr.systems.validation import ConfigError
from drake_wmr.watch import RECORDING_FPS, watch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Generous: a run of 0.05 s, but the process imports Drake and builds the
# plant first, and CI machines are busy. Only an upper bound on waiting.
PATIENCE = 300.0


def test_the_command_serves_its_url_until_ctrl_c(tmp_path):
    argv = ["run", "field", "--controller", "TSMC", "--meshcat", "--duration", "0.05"]
    process = subprocess.Popen(
        [sys.executable, "-m", "drake_wmr.cli", *argv],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        out, err = _lines(process.stdout), _lines(process.stderr)
        url = out.get(timeout=PATIENCE).rstrip("\n")
        assert url.startswith("http://localhost:")
        port = int(url.rsplit(":", 1)[1])
        # Bound to loopback only: the one socket listening on the port.
        (listening,) = [
            c.laddr
            for c in psutil.Process(process.pid).net_connections(kind="tcp")
            if c.status == psutil.CONN_LISTEN and c.laddr.port == port
        ]
        assert listening.ip in ("127.0.0.1", "::1")
        stderr = [err.get(timeout=PATIENCE)]
        while "Ctrl-C to stop" not in stderr[-1]:
            stderr.append(err.get(timeout=PATIENCE))
        assert "recording of field/contact/TSMC" in stderr[-1]
        # The run is over and Meshcat still serves its page.
        with urllib.request.urlopen(url, timeout=30) as response:
            assert response.status == 200
            assert "<title>Drake MeshCat</title>" in response.read().decode()
        assert process.poll() is None
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=PATIENCE) == 0
        rest_out, rest_err = process.communicate(timeout=PATIENCE)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert rest_out == ""  # the URL was the only line on stdout
    assert "Traceback" not in "".join(stderr) + rest_err
    assert os.listdir(tmp_path) == []  # writes no study
    with pytest.raises(ConnectionRefusedError):
        socket.create_connection(("localhost", port), timeout=5).close()


def test_the_last_run_is_recorded_and_published(monkeypatch, capsys):
    made, seen = [], {}
    monkeypatch.setattr(watch_module, "Meshcat", _keep(made))

    def serve():
        meshcat = made.pop()
        seen["html"], seen["port"] = meshcat.StaticHtml(), meshcat.port()
        socket.create_connection(("localhost", seen["port"]), timeout=5).close()

    scenario = load_scenario("field")
    duration = 0.1
    results = watch(
        scenario,
        ["contact", "ideal"],
        duration=duration,
        announce=lambda url: seen.setdefault("url", url),
        serve=serve,
    )
    assert [r.controller for r in results] == list(scenario.controllers)
    assert {r.plant for r in results} == {"contact"}
    assert "--meshcat leaves out the ideal plant" in capsys.readouterr().err
    assert seen["url"] == f"http://localhost:{seen['port']}" and made == []
    (animation,) = [m for m in messages(seen["html"]) if m["type"] == "set_animation"]
    tracks = {
        (entry["path"], track["name"]): (entry["clip"]["fps"], track["keys"])
        for entry in animation["animations"]
        for track in entry["clip"]["tracks"]
    }
    fps, keys = tracks[("/drake/visualizer/wmr/base_link", ".position")]
    assert fps == RECORDING_FPS == 64.0
    # A frame every 1/64 s from 0 to the end of the run.
    frames = [key["time"] for key in keys]
    assert frames == list(range(int(duration * fps) + 1))
    # The chassis where the last run's log has it. Drake publishes at the end
    # of a step and updates the discrete plant at the start of the next, so
    # the pose drawn at a frame's time is the one the log holds at its first
    # sample at or after that time (1 ms samples, 1/64 s frames).
    last = results[-1]
    for frame, key in zip(frames, keys, strict=True):
        k = np.searchsorted(last.t, frame / fps - 1e-9)
        assert key["value"][:2] == pytest.approx(last.signals["q"][k, :2], abs=1e-12)


def test_an_ideal_plant_only_is_an_error_before_meshcat_opens(monkeypatch):
    made = []
    monkeypatch.setattr(watch_module, "Meshcat", _keep(made))
    with pytest.raises(ConfigError, match=r"--plant must include contact .*'ideal'"):
        watch(load_scenario("paper"), ["ideal"], serve=lambda: None)
    assert made == []


def _keep(made):
    def meshcat(*args, **kwargs):
        made.append(Meshcat(*args, **kwargs))
        return made[-1]

    return meshcat


def _lines(stream) -> queue.Queue:
    """Each line ``stream`` gives, as it comes, in a queue (read by a thread)."""
    lines = queue.Queue()

    def read():
        for line in stream:
            lines.put(line)

    threading.Thread(target=read, daemon=True).start()
    return lines
