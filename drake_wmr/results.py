"""The result of one closed-loop run: numpy arrays on one time base.

A :class:`SimulationResult` is plain data (picklable, no Drake objects), so
studies of many runs can ship results between processes. It saves to ``.npz``
(everything, loadable again) and to ``.csv`` (one row per sample, for a
spreadsheet); both are written to a temporary file first and renamed, so a
crash never leaves a half-written file behind. :meth:`SimulationResult.to_dataframe`
gives the same table as the CSV, with the same column names
(:data:`SIGNAL_COLUMNS`).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from drake_wmr.controllers import controller_metadata
from drake_wmr.scenario import default_controllers

#: Logged signals: name -> (width, unit, meaning). Order is the CSV's.
SIGNALS: dict[str, tuple[int, str, str]] = {
    "q": (3, "m, m, rad", "robot pose [x, y, θ] (θ continuous)"),
    "q_r": (3, "m, m, rad", "reference pose [x_r, y_r, θ_r]"),
    "V": (2, "m/s, rad/s", "robot velocity [v, w]"),
    "V_d": (2, "m/s, rad/s", "kinematic-law command [v_d, w_d], eq. (16)"),
    "pose_error": (3, "m, m, rad", "e_q = [e1, e2, e3] in the robot frame, eq. (15)"),
    "e": (2, "m, rad", "integrated velocity error e = ∫(V_d − V) dt"),
    "s": (2, "m/s, rad/s", "sliding variable, eq. (18)"),
    "tau_bar": (2, "N, N m", "controller output τ̄ = [F, M]"),
    "wheel_torque_demand": (2, "N m", "B̄⁻¹ τ̄ before the torque limit [τ_R, τ_L]"),
    "wheel_torque": (2, "N m", "applied wheel torque after the limit [τ_R, τ_L]"),
    "saturated": (1, "-", "1 while the torque limit was active"),
    "wheel_slip": (2, "m/s", "rim minus ground speed per wheel [right, left]"),
    "mo": (
        2,
        "N, N m",
        "estimate of f added to τ̄: BEL's MO, eq. (1); DOB-TSMC's f̂ (else zero)",
    ),
    "ec": (
        2,
        "N, N m",
        "measured lumped uncertainty EC, eq. (33) (BEL-TSMC, DOB-TSMC; else zero)",
    ),
    "G_A": (4, "-", "amygdala weights, channel-major"),
    "G_OC": (4, "-", "orbitofrontal weights, channel-major"),
    "chassis_height": (1, "m", "height of the axle midpoint above the floor"),
    "chassis_tilt": (1, "rad", "angle between the chassis z axis and vertical"),
}

#: Signals logged only when the scenario asks (``log``): name -> (width,
#: unit, meaning). A run that did not log one has no such key (not zeros).
ASKED_SIGNALS: dict[str, tuple[int, str, str]] = {
    "f_true": (
        2,
        "N, N m",
        "true lumped uncertainty f = B̄ τ − M̄0 V̇ of eq. (26), the plant's true "
        "V̇ (log.f_true)",
    ),
}

#: Column names of each signal in the CSV and the DataFrame, one per column of
#: :data:`SIGNALS` and :data:`ASKED_SIGNALS` (weights channel-major:
#: ``G_A_v0`` is channel v, input 0).
SIGNAL_COLUMNS: dict[str, tuple[str, ...]] = {
    "q": ("x", "y", "theta"),
    "q_r": ("x_r", "y_r", "theta_r"),
    "V": ("v", "w"),
    "V_d": ("v_d", "w_d"),
    "pose_error": ("e1", "e2", "e3"),
    "e": ("e_v", "e_w"),
    "s": ("s_v", "s_w"),
    "tau_bar": ("F", "M"),
    "wheel_torque_demand": ("tau_R_demand", "tau_L_demand"),
    "wheel_torque": ("tau_R", "tau_L"),
    "saturated": ("saturated",),
    "wheel_slip": ("slip_R", "slip_L"),
    "mo": ("mo_v", "mo_w"),
    "ec": ("ec_v", "ec_w"),
    "G_A": ("G_A_v0", "G_A_v1", "G_A_w0", "G_A_w1"),
    "G_OC": ("G_OC_v0", "G_OC_v1", "G_OC_w0", "G_OC_w1"),
    "chassis_height": ("chassis_height",),
    "chassis_tilt": ("chassis_tilt",),
    "f_true": ("f_true_v", "f_true_w"),
}

# How the temporary files of atomic_write end (".<name>.<random>.tmp").
_TEMPORARY_SUFFIX = ".tmp"

# Rows per block written to the CSV: a few MB of text at most, never the
# whole table at once.
_CSV_ROWS_PER_BLOCK = 4096


@dataclass
class SimulationResult:
    """One run: metadata plus arrays ``t`` (N,) and each of :data:`SIGNALS` (N, k).

    ``status`` is ``"ok"`` (tracked), ``"not_converged"`` (finished but did
    not track) or ``"failed"`` (stopped by the failure monitor), and
    ``reason`` says why in one sentence (:mod:`drake_wmr.status`). A failed
    run keeps the samples up to the failure, and ``failure`` says what
    happened at ``failure_time``.
    """

    scenario: str
    plant: str
    controller: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    status: str = "ok"
    failure: str | None = None
    failure_time: float | None = None
    metadata: dict = field(default_factory=dict)
    # Why the run has its status, one plain sentence (drake_wmr.status).
    reason: str = ""

    def __getattr__(self, name):
        # Signals read as attributes: result.q, result.wheel_torque, ...
        signals = self.__dict__.get("signals")
        if signals is not None and name in signals:
            return signals[name]
        raise AttributeError(name)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def label(self) -> str:
        return f"{self.scenario}/{self.plant}/{self.controller}"

    def __repr__(self) -> str:
        if self.ok:
            status = "ok"
        elif self.failure_time is None:
            status = self.status
        else:
            status = f"{self.status} at {self.failure_time:.3f} s"
        n = len(self.t)
        span = f", {self.t[0]:.3f}-{self.t[-1]:.3f} s" if n else ""
        samples = "1 sample" if n == 1 else f"{n} samples"
        return f"<SimulationResult {self.label}: {status}, {samples}{span}>"

    def as_mapping(self) -> dict[str, np.ndarray]:
        """``{"t": t, **signals}``, the input of :func:`drake_wmr.metrics`."""
        return {"t": self.t, **self.signals}

    def save(self, path: str) -> str:
        """Write ``path`` (.npz) atomically; return the path.

        Args:
            path: file to write, normally ending in ``.npz`` (numpy appends
                nothing: the name is used as given); its directory is
                created if missing. :meth:`load` reads it back.
        """
        header = {
            "scenario": self.scenario,
            "plant": self.plant,
            "controller": self.controller,
            "status": self.status,
            "failure": self.failure,
            "failure_time": self.failure_time,
            "metadata": self.metadata,
            "reason": self.reason,
        }
        arrays = {"t": self.t, **{f"signal_{k}": v for k, v in self.signals.items()}}
        arrays["header"] = np.array(json.dumps(header))

        def write(handle):
            np.savez_compressed(handle, **arrays)

        return atomic_write(path, write, binary=True)

    @classmethod
    def load(cls, path: str) -> SimulationResult:
        """Read a result written by :meth:`save`.

        Args:
            path: the ``.npz`` file :meth:`save` wrote.
        """
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            signals = {
                key[len("signal_") :]: data[key]
                for key in data.files
                if key.startswith("signal_")
            }
            t = data["t"]
        return cls(t=t, signals=signals, **header)

    def to_dataframe(self) -> pandas.DataFrame:  # noqa: F821
        """One row per sample: index ``t`` [s], the columns of :data:`SIGNAL_COLUMNS`.

        The signals present appear in the order of :data:`SIGNALS`, in SI
        units as documented there; :meth:`save_csv` writes the same table.

        Raises:
            ValueError: a signal is not one of :data:`SIGNALS` or has the
                wrong number of columns or rows.
        """
        # pandas is imported here, not with the module: a process that only
        # simulates (a study's or a sweep's worker) then does without its
        # 39 MB (tests/test_layering.py lists this import as allowed).
        import pandas as pd  # noqa: PLC0415

        columns, blocks = self._table()
        table = np.column_stack(blocks) if blocks else np.zeros((len(self.t), 0))
        index = pd.Index(self.t, name="t")
        return pd.DataFrame(table, index=index, columns=columns)

    def save_csv(self, path: str) -> str:
        """Write one row per sample (``t``, then the signals) atomically.

        Args:
            path: the ``.csv`` file to write; its directory is created if
                missing. Columns are ``t`` [s], then those of
                :data:`SIGNAL_COLUMNS` as in :meth:`to_dataframe`, with 9
                significant digits.

        Raises:
            ValueError: as :meth:`to_dataframe`.
        """
        columns, blocks = self._table()
        t = self.t[:, None]

        def write(handle):
            handle.write(",".join(["t", *columns]) + "\n")
            for start in range(0, len(t), _CSV_ROWS_PER_BLOCK):
                rows = slice(start, start + _CSV_ROWS_PER_BLOCK)
                block = np.hstack([t[rows], *(b[rows] for b in blocks)])
                np.savetxt(handle, block, delimiter=",", fmt="%.9g")

        return atomic_write(path, write, binary=False)

    def _table(self) -> tuple[list[str], list[np.ndarray]]:
        """Column names and (N, width) blocks of the signals, in SIGNALS order."""
        unknown = sorted(set(self.signals) - set(SIGNAL_COLUMNS))
        if unknown:
            raise ValueError(
                f"{self.label}: signals {unknown} are not in "
                f"drake_wmr.results.SIGNALS or ASKED_SIGNALS; known: "
                f"{[*SIGNALS, *ASKED_SIGNALS]}"
            )
        columns, blocks = [], []
        for name, names in SIGNAL_COLUMNS.items():
            if name not in self.signals:
                continue
            value = np.asarray(self.signals[name])
            if value.ndim == 1:
                value = value[:, None]
            if value.shape != (len(self.t), len(names)):
                raise ValueError(
                    f"{self.label}: signal {name} must have shape "
                    f"({len(self.t)}, {len(names)}) (samples, columns "
                    f"{', '.join(names)}), got {value.shape}"
                )
            columns += names
            blocks.append(value)
        return columns, blocks


def atomic_write(path: str, writer, *, binary: bool) -> str:
    """Call ``writer(handle)`` on a temporary file beside ``path``, then rename.

    Args:
        path: the file to produce; its directory is created if missing, and
            an existing file is replaced only once ``writer`` has succeeded.
        writer: a callable taking the open handle of the temporary file and
            writing the whole content to it.
        binary: open the handle in binary (``"wb"``) rather than text mode.
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        dir=directory, prefix=f".{os.path.basename(path)}.", suffix=_TEMPORARY_SUFFIX
    )
    try:
        with os.fdopen(fd, "wb" if binary else "w") as handle:
            writer(handle)
        # mkstemp makes the file private (0600); give it the usual mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException as error:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if not isinstance(error, KeyboardInterrupt) and _interrupted(error):
            # Ctrl-C or SIGTERM stopped the writer, and its cleanup then
            # failed (zipfile: "Can't close the ZIP file while there is an
            # open writing handle"): the interrupt is what happened.
            raise KeyboardInterrupt from error
        raise
    return path


def remove_temporary_files(directory: str) -> list[str]:
    """Remove what writes into ``directory`` (and below) left unfinished.

    :func:`atomic_write` removes its temporary file itself unless its
    process was killed outright (SIGKILL): those are left, and this removes
    them. Returns the paths removed.

    Args:
        directory: a directory only :func:`atomic_write` writes into (a
            study's working directory), which no process writes into now.
    """
    removed = []
    for folder, _, names in os.walk(directory):
        for name in names:
            if name.startswith(".") and name.endswith(_TEMPORARY_SUFFIX):
                path = os.path.join(folder, name)
                os.unlink(path)
                removed.append(path)
    return removed


def _interrupted(error: BaseException) -> bool:
    """Whether a KeyboardInterrupt is among the exceptions ``error`` arose from."""
    seen = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, KeyboardInterrupt):
            return True
        seen.add(id(error))
        error = error.__context__
    return False


def empty_signals(n: int = 0) -> dict[str, np.ndarray]:
    """All of :data:`SIGNALS` as zero arrays of ``n`` samples.

    Args:
        n: the number of samples N; width-1 signals get shape (N,), the
            others (N, width).
    """
    return {
        name: np.zeros((n, width)) if width > 1 else np.zeros(n)
        for name, (width, _, _) in SIGNALS.items()
    }


def make_synthetic_result(
    controller: str = "TSMC",
    plant: str = "ideal",
    scenario: str = "paper",
    duration: float = 2.0,
    dt: float = 0.01,
) -> SimulationResult:
    """A small, self-consistent fake run (a robot converging onto a circle).

    For tests of plots, replays and reports that should not pay for a
    simulation. Not a physical result: never report it.

    Args:
        controller: the controller entry's name. For one of the default
            entries (``"SMC"``, ``"TSMC"``, ``"BEL-TSMC"``) ``metadata`` holds
            its ``"controller_type"`` and ``"color"`` as
            :func:`drake_wmr.simulation.simulate` records them; any other name
            gets neither, like a result from outside the registry.
        plant: the plant name recorded in the result ("ideal", "contact").
        scenario: the scenario name recorded in the result.
        duration: length of the fake log [s].
        dt: its sample period [s].
    """
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    n = len(t)
    signals = empty_signals(n)
    theta = np.pi / 4 + t  # the paper's circle: v_r = 2, w_r = 1, radius 2
    q_r = np.stack(
        [
            2 * (np.sin(theta) - np.sin(np.pi / 4)),
            -2 * (np.cos(theta) - np.cos(np.pi / 4)),
            theta,
        ],
        axis=1,
    )
    decay = np.exp(-3 * t)[:, None]
    q = q_r + decay * np.array([1.0, 1.0, -np.pi / 12])
    signals["q_r"] = q_r
    signals["q"] = q
    signals["V"] = np.tile([2.0, 1.0], (n, 1)) - decay * 1.5
    signals["V_d"] = np.tile([2.0, 1.0], (n, 1))
    signals["wheel_torque"] = np.stack(
        [np.sin(5 * t) * decay[:, 0] + 0.3, np.cos(5 * t) * decay[:, 0] + 0.2], axis=1
    )
    signals["wheel_torque_demand"] = signals["wheel_torque"].copy()
    signals["tau_bar"] = signals["wheel_torque"] @ np.array([[20, 5], [20, -5]])
    signals["s"] = decay * np.array([1.0, -0.5])
    signals["e"] = decay * np.array([0.2, 0.1])
    signals["chassis_height"] = np.full(n, 0.05)
    metadata = {}
    entries = default_controllers()
    if controller in entries:
        metadata.update(controller_metadata(entries, controller))
    return SimulationResult(scenario, plant, controller, t, signals, metadata=metadata)


__all__ = [
    "ASKED_SIGNALS",
    "SIGNALS",
    "SIGNAL_COLUMNS",
    "SimulationResult",
    "atomic_write",
    "empty_signals",
    "make_synthetic_result",
    "remove_temporary_files",
]
