"""The loop's kernels: every per-sample law written once, compiled from that source.

A kernel is one part of the closed loop (the kinematic law, a controller,
the torque map, the robot readout, the ideal plant's step, the sensors): its
parameters as plain doubles set once from the part's typed config, its state
as a flat run of doubles, and its per-sample step on flat doubles. The
modular diagram's LeafSystems and the fused loop call the same kernels, so
each law exists once.

Each module here is Cython's *pure Python mode*: a ``.py`` file that runs as
it is, plus a ``.pxd`` beside it that declares the C types. ``pip install``
compiles every module to an extension (``pyproject.toml``, build requirement
``cython``); where that fails (no C compiler) the ``.py`` files run
interpreted, with the same results, only slower. :func:`implementation` says
which form is loaded, and the run's metadata, metrics and terminal line say
it too.

``DRAKE_WMR_FUSED_STEP=python`` (read when this package is first imported)
loads the interpreted form even where the compiled one is built: the
reference the tests compare the compiled form with.

A configuration whose law is a kernel (a reference shape, a disturbance
profile) is a :class:`KernelConfig`: it builds its kernel once and delegates
to it; :func:`kernel_of` gives the kernel of such a config, or runs any other
object with the same Python method through a wrapper kernel.
"""

import dataclasses
import importlib
import importlib.abc
import importlib.util
import os
import sys
import types
from pathlib import Path

#: The two forms of the kernels.
IMPLEMENTATIONS = ("compiled", "python")

_HERE = Path(__file__).resolve().parent
_FORCED = os.environ.get("DRAKE_WMR_FUSED_STEP", "") == "python"


class _SourceFinder(importlib.abc.MetaPathFinder):
    """Finds this package's modules as their ``.py`` source (not the extension)."""

    def find_spec(self, fullname, path, target=None):
        prefix, _, name = fullname.rpartition(".")
        if prefix != __name__:
            return None
        source = _HERE / f"{name}.py"
        if not source.is_file():
            return None
        return importlib.util.spec_from_file_location(fullname, source)


if _FORCED:
    sys.meta_path.insert(0, _SourceFinder())


class _CImported(types.ModuleType):
    """``cython.cimports.<kernel module>`` for the interpreted form.

    A kernel module cimports another (``from cython.cimports.drake_wmr.systems.
    kernels.sliding_mode import write_state``); compiled, that is resolved at
    build time; interpreted, Cython's shadow module resolves only top-level
    names, so this stands in: the real module, imported on first use.
    """

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(importlib.import_module(self.__name__[16:]), name)


for _source in _HERE.glob("*.py"):
    if _source.stem != "__init__":
        _alias = f"cython.cimports.{__name__}.{_source.stem}"
        sys.modules.setdefault(_alias, _CImported(_alias))


def implementation(*kernels) -> tuple[str, str]:
    """Which form of the kernels runs, and why: ``(form, reason)``.

    ``form`` is "compiled" when every kernel module in question is, else
    "python"; ``reason`` says why the interpreted form runs ("" for the
    compiled one).

    Args:
        *kernels: the kernel objects of a loop (their classes' modules, bases
            included, are the ones in question); none: every kernel module.
    """
    if kernels:
        names = {
            cls.__module__.rpartition(".")[2]
            for kernel in kernels
            if kernel is not None
            for cls in type(kernel).__mro__
            if cls.__module__.startswith(__name__ + ".")
        }
    else:
        names = {p.stem for p in _HERE.glob("*.py") if p.stem != "__init__"}
    modules = {n: importlib.import_module(f"{__name__}.{n}") for n in sorted(names)}
    interpreted = [n for n, m in modules.items() if not m.COMPILED]
    if not interpreted:
        return "compiled", ""
    if _FORCED:
        return "python", "DRAKE_WMR_FUSED_STEP=python"
    return "python", (
        f"kernel modules not compiled: {', '.join(interpreted)} (the package "
        "was installed without a C compiler, or these were added since; "
        "reinstall it)"
    )


class KernelConfig:
    """A config dataclass whose law is a kernel, built from its fields once.

    A subclass gives ``validate()`` and ``build_kernel()`` (the kernel of the
    fields as they are). :meth:`kernel` keeps the kernel while the fields
    keep their values, and validates and rebuilds it when they change
    (assigned, as ``yaml_load_typed`` does after ``__init__``, or a list
    edited in place). Copies and pickles leave it out: it is rebuilt on first
    use.
    """

    def kernel(self):
        """The kernel of the fields' current values."""
        fields = dataclasses.astuple(self)
        cached = self.__dict__.get("_kernel")
        if cached is None or cached[0] != fields:
            self.validate()
            cached = (fields, self.build_kernel())
            self.__dict__["_kernel"] = cached
        return cached[1]

    def build_kernel(self):
        """A new kernel of the fields (a subclass gives it)."""
        raise NotImplementedError

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_kernel"}


def kernel_of(config, interface, wrapper):
    """The kernel of ``config``: its own, or ``config`` run through ``wrapper``.

    Args:
        config: a kernel (an ``interface``, returned as it is), a
            :class:`KernelConfig`, or any other object (a user's, in Python).
        interface: the kernels' base class (e.g. ``ReferenceKernel``).
        wrapper: the kernel class that runs a Python object through
            ``interface`` (e.g. ``PythonReference``).
    """
    if isinstance(config, interface):
        return config
    if isinstance(config, KernelConfig):
        return config.kernel()
    return wrapper(config)


__all__ = ["IMPLEMENTATIONS", "KernelConfig", "implementation", "kernel_of"]
