"""Watch runs live in Drake's Meshcat, then keep serving the last one's recording.

:func:`watch` opens one Meshcat on the loopback interface (an ephemeral port
on localhost, never reachable from another machine), announces its URL, runs
each controller of the scenario on the contact plant one after the other,
drawn live by Drake's ``MeshcatVisualizer``, and records each run with
Meshcat's own recording (``StartRecording`` before, ``StopRecording`` after).
After the last run it publishes that run's recording (``PublishRecording``:
Meshcat's animation controls play it back, scrub it and loop it), says so in
one line on stderr and keeps serving until Ctrl-C (SIGINT) or SIGTERM.

Meshcat holds one animation, and each run's visualizer clears the scene it
drew before, so the recording left to play is the last run's: name one
controller (``--controller``) to watch that one.
"""

import sys
import time

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizerParams

from drake_wmr.simulation import simulate
from drake_wmr.systems.validation import require

#: Frames per second of the recording: the visualizer's publish rate (64 Hz),
#: so every frame it draws live is a frame of the recording.
RECORDING_FPS = 1.0 / MeshcatVisualizerParams().publish_period


def watch(
    scenario,
    plants,
    *,
    duration: float | None = None,
    realtime: bool = False,
    announce=None,
    serve=None,
) -> list:
    """Run ``scenario``'s controllers live in Meshcat, then serve the recording.

    Args:
        scenario: the scenario; each of its ``controllers`` runs once on the
            contact plant, one after the other.
        plants: plant names to run on; only "contact" has geometry to draw,
            so it must be among them (an "ideal" one is left out, with a
            line on stderr saying so).
        duration: run length [s]; default the scenario's.
        realtime: pace each run to real time (default: as fast as it goes).
        announce: called with Meshcat's URL once it serves, before the first
            run (default: print it, alone on its line).
        serve: called after the last run's recording is published, with
            Meshcat still serving; serving stops when it returns or raises
            ``KeyboardInterrupt`` (Ctrl-C; default:
            :func:`serve_until_interrupted`, which waits for that).

    Returns:
        The :class:`~drake_wmr.results.SimulationResult` of every run, in
        order. Meshcat's server stops with the process: each run's diagram
        holds it, and pydrake does not free a diagram of Python systems.
    """
    plants = list(plants)
    require(
        "contact" in plants,
        "--plant",
        plants,
        "include contact with --meshcat (the ideal plant has no geometry to "
        "draw; leave out --meshcat and open the study's replay_*.html)",
    )
    for plant in plants:
        if plant != "contact":
            print(
                f"drake-wmr: --meshcat leaves out the {plant} plant (no geometry "
                "to draw; leave out --meshcat and open the study's replay_*.html)",
                file=sys.stderr,
                flush=True,
            )
    announce = announce or (lambda url: print(url, flush=True))
    serve = serve or serve_until_interrupted
    meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
    announce(meshcat.web_url())
    on_plant = scenario.with_plant("contact")
    results = []
    for name in on_plant.controllers:
        meshcat.Delete()
        meshcat.DeleteRecording()
        meshcat.StartRecording(frames_per_second=RECORDING_FPS)
        results.append(
            simulate(
                on_plant,
                name,
                duration=duration,
                raise_on_failure=False,
                meshcat=meshcat,
                realtime_rate=1.0 if realtime else 0.0,
            )
        )
        meshcat.StopRecording()
    meshcat.PublishRecording()
    # Ctrl-C from the moment the line below says so ends the serving cleanly.
    try:
        print(
            f"drake-wmr: {len(results)} run(s) done; Meshcat plays the recording "
            f"of {results[-1].label} ({results[-1].status}); Ctrl-C to stop",
            file=sys.stderr,
            flush=True,
        )
        serve()
    except KeyboardInterrupt:
        pass
    return results


def serve_until_interrupted(poll: float = 0.2) -> None:
    """Block until Ctrl-C or SIGTERM (a ``KeyboardInterrupt``, which it raises).

    Sleeps in short steps: the signal may reach one of Meshcat's server
    threads, and Python raises the interrupt in the main thread only when it
    next runs bytecode.

    Args:
        poll: the longest sleep between checks [s].
    """
    while True:
        time.sleep(poll)
