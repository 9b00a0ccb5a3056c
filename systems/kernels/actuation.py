# cython: infer_types=True
"""The torque map: τ = B̄⁻¹ τ̄, the per-wheel limit, and the applied τ̄.

:mod:`drake_wmr.systems.actuation` documents it (scale or clip mode);
:class:`TorqueMapKernel` holds B̄, B̄⁻¹ and the limit as doubles, and both
the ``WheelTorqueMap`` LeafSystem and the fused loop call its ``map``.
"""

import cython
from cython.cimports.libc.math import fabs

COMPILED = cython.compiled

INFINITY = cython.declare(cython.double, float("inf"))


def saturate(t0, t1, has_limit, limit, clip):
    """Wheel torques limited to ``|τ_i| <= limit``: ``(τ_R, τ_L, saturated)``.

    ``clip`` clips each wheel on its own; otherwise both are scaled by
    ``limit / max_i |τ_i|`` (keeps τ_R/τ_L). ``saturated`` is 1.0 where the
    limit changed them, else 0.0.

    Args:
        t0, t1: the demanded torques [N m].
        has_limit: whether there is a limit (else nothing changes).
        limit: the per-wheel limit [N m].
        clip: clip mode (else scale mode).
    """
    if not has_limit:
        return t0, t1, 0.0
    peak = fabs(t0) if fabs(t0) > fabs(t1) else fabs(t1)
    if peak <= limit:
        return t0, t1, 0.0
    if not clip:
        k = limit / peak
        return t0 * k, t1 * k, 1.0
    return (
        limit if t0 > limit else (-limit if t0 < -limit else t0),
        limit if t1 > limit else (-limit if t1 < -limit else t1),
        1.0,
    )


def saturate_each(t0, t1, limit_R, limit_L, clip):
    """Wheel torques limited to ``|τ_R| <= limit_R``, ``|τ_L| <= limit_L``.

    The per-wheel form of :func:`saturate` (traction control lowers one
    wheel's limit): ``clip`` clips each wheel to its own limit; otherwise
    both are scaled by ``k = min(1, min_i limit_i / |τ_i|)``, which keeps
    τ_R/τ_L. With equal limits this is :func:`saturate` to the last bit.

    Args:
        t0, t1: the demanded torques [N m].
        limit_R, limit_L: the limits of the right and left wheel [N m].
        clip: clip mode (else scale mode).

    Returns:
        ``(τ_R, τ_L, saturated)``, saturated 1.0 where a limit changed them.
    """
    a0 = fabs(t0)
    a1 = fabs(t1)
    if a0 <= limit_R and a1 <= limit_L:
        return t0, t1, 0.0
    if not clip:
        k = 1.0
        if a0 > limit_R:
            k = limit_R / a0
        if a1 > limit_L:
            k1 = limit_L / a1
            if k1 < k:
                k = k1
        return t0 * k, t1 * k, 1.0
    return (
        limit_R if t0 > limit_R else (-limit_R if t0 < -limit_R else t0),
        limit_L if t1 > limit_L else (-limit_L if t1 < -limit_L else t1),
        1.0,
    )


class TorqueMapKernel:
    """τ̄ → wheel torques, limited (``limit`` None: unlimited).

    Args:
        B: B̄ as four floats, row-major.
        B_inverse: B̄⁻¹ as four floats, row-major.
        limit: per-wheel limit [N m] or None.
        mode: "scale" or "clip" (validated by the caller).
    """

    def __init__(self, B, B_inverse, limit, mode):
        self.b00, self.b01, self.b10, self.b11 = (float(x) for x in B)
        self.i00, self.i01, self.i10, self.i11 = (float(x) for x in B_inverse)
        self.has_limit = limit is not None
        self.limit = INFINITY if limit is None else float(limit)
        self.clip = mode == "clip"

    def map(self, f, m):
        """``(τ_R demand, τ_L demand, τ_R, τ_L, saturated, F applied, M applied)``.

        Args:
            f: the generalized force's F [N].
            m: the generalized force's M [N m].

        Returns:
            The wheel torques B̄⁻¹ τ̄ before the limit and after it [N m], 1.0
            if the limit acted else 0.0, and B̄ times the applied torques
            [N, N m].
        """
        d0 = self.i00 * f + self.i01 * m
        d1 = self.i10 * f + self.i11 * m
        t0, t1, saturated = saturate(d0, d1, self.has_limit, self.limit, self.clip)
        return (
            d0,
            d1,
            t0,
            t1,
            saturated,
            self.b00 * t0 + self.b01 * t1,
            self.b10 * t0 + self.b11 * t1,
        )

    def map_limited(self, f, m, factor_R, factor_L):
        """:meth:`map` with each wheel's limit times its factor (traction control).

        Args:
            f: the generalized force's F [N].
            m: the generalized force's M [N m].
            factor_R, factor_L: the right and left wheel's share of the limit
                (1.0: the limit itself).

        Returns:
            As :meth:`map`.
        """
        d0 = self.i00 * f + self.i01 * m
        d1 = self.i10 * f + self.i11 * m
        t0, t1, saturated = saturate_each(
            d0, d1, factor_R * self.limit, factor_L * self.limit, self.clip
        )
        return (
            d0,
            d1,
            t0,
            t1,
            saturated,
            self.b00 * t0 + self.b01 * t1,
            self.b10 * t0 + self.b11 * t1,
        )


__all__ = ["TorqueMapKernel", "saturate", "saturate_each"]
