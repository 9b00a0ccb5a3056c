"""The paper's claims, judged on the measured runs of one (scenario, plant) group.

Each verdict is ``{"held": True | False | None, "mark": ..., "why": ...}``:
``mark`` is "held", "did NOT hold", "not judged" or (for the finite-time
claim) "not exercised", and ``why`` gives the numbers or the reason. A
claim is judged only on runs that tracked (status ``ok``, see
:mod:`drake_wmr.status`): a run that failed or did not converge, or a
controller that did not run, makes the claims about it "not judged". Every
``why`` says what was compared with what, in the same units. The thresholds
are the named constants here.
"""

from drake_wmr.runs import RunSummary, mean_of

#: Two settling times count as "about equal" when they differ by less than
#: this share of TSMC's.
SIMILAR = 0.25

#: MO "approximates f" when RMS(EC − MO) is below this share of RMS(EC).
APPROXIMATES = 0.5

#: Eq. (34) holds in a channel when the measured time from reaching the
#: surface to |e| <= e_tol is at most the prediction to that tolerance times
#: (1 + FINITE_TIME_RTOL) plus FINITE_TIME_ATOL seconds.
FINITE_TIME_RTOL = 0.25
FINITE_TIME_ATOL = 0.005

CLAIM_TEXT = {
    "finite_time": "TSMC and BEL-TSMC converge in finite time, as eq. (34) predicts",
    "chattering_order": "BEL-TSMC chatters less than TSMC, both less than SMC",
    "bel_as_fast_as_tsmc": "BEL-TSMC converges about as fast as TSMC",
    "faster_than_smc": "TSMC and BEL-TSMC converge faster than SMC",
    "bel_learns_f": "BEL's output MO approximates the lumped uncertainty f",
}

_DEFAULT_NAMES = {"smc": "SMC", "tsmc": "TSMC", "bel_tsmc": "BEL-TSMC"}


def judge_claims(runs: list[RunSummary]) -> dict:
    """The paper's claims checked on one (scenario, plant) group of runs.

    The paper's three controllers are found by their entry's ``paper_role``:
    the first run of an ``!Smc``, ``!Tsmc`` and ``!BelTsmc`` entry (named
    whatever the scenario calls them); ablation runs are not part of ``runs``.

    Claims (section 5 and the abstract):

    - finite_time: in each channel of TSMC and BEL-TSMC, once |s| is within
      its band (t_reach), |e| reaches the tolerance within eq. (34)'s
      prediction (:data:`FINITE_TIME_RTOL`, :data:`FINITE_TIME_ATOL`); "not
      exercised" where |e(t_reach)| is already within the tolerance.
    - chattering_order: wheel-torque total variation per second over the
      steady part, mean of both wheels: BEL-TSMC < TSMC < SMC.
    - bel_as_fast_as_tsmc: BEL-TSMC settles within :data:`SIMILAR` of TSMC.
    - faster_than_smc: both terminal controllers settle before SMC.
    - bel_learns_f: over the steady part RMS(EC − MO) < :data:`APPROXIMATES`
      × RMS(EC), EC being the estimate of f of eq. (33).

    Args:
        runs: the runs of one group.

    Returns:
        claim -> ``{"held": True | False | None, "mark": word, "why": text}``.
    """
    by = {}
    for run in runs:  # the first entry of each of the paper's controller types
        if run.paper_role is not None and run.paper_role not in by:
            by[run.paper_role] = run
    names = {
        role: by[role].controller if role in by else _DEFAULT_NAMES[role]
        for role in _DEFAULT_NAMES
    }

    def untracked(roles):
        """The reason the claim about ``roles`` cannot be judged, or None."""
        reasons = []
        for role in roles:
            run = by.get(role)
            if run is None:
                reasons.append(f"{names[role]} did not run")
            elif run.status != "ok":
                word = "failed" if run.status == "failed" else "did not converge"
                # The first clause says it; the status line has the rest.
                reasons.append(f"{run.controller} {word}: {run.reason.split(';')[0]}")
        return "; ".join(reasons) or None

    def not_judged(roles):
        return _verdict(None, untracked(roles))

    def settle(role):
        return by[role].metrics.get("settling_time_s")

    verdicts = {"finite_time": _finite_time(by, names, untracked)}

    roles = ("smc", "tsmc", "bel_tsmc")
    if untracked(roles):
        verdicts["chattering_order"] = not_judged(roles)
    else:
        tv = {r: mean_of(by[r].metrics.get("tv_rate_Nm_per_s")) for r in roles}
        verdicts["chattering_order"] = _verdict(
            tv["bel_tsmc"] < tv["tsmc"] < tv["smc"],
            "wheel-torque total variation per second over the steady part, "
            "mean of both wheels: "
            + ", ".join(f"{names[r]} {tv[r]:.3g} N m/s" for r in roles),
        )

    pair = ("tsmc", "bel_tsmc")
    if untracked(pair):
        verdicts["bel_as_fast_as_tsmc"] = not_judged(pair)
    else:
        t_bel, t_tsmc = settle("bel_tsmc"), settle("tsmc")
        verdicts["bel_as_fast_as_tsmc"] = _verdict(
            abs(t_bel - t_tsmc) <= SIMILAR * max(t_tsmc, 1e-9),
            f"settling time into the band: {names['bel_tsmc']} "
            f"{t_bel:.2f} s against {names['tsmc']} {t_tsmc:.2f} s "
            f"(about equal: within {SIMILAR:.0%})",
        )

    if untracked(roles):
        verdicts["faster_than_smc"] = not_judged(roles)
    else:
        t = {r: settle(r) for r in roles}
        verdicts["faster_than_smc"] = _verdict(
            t["tsmc"] < t["smc"] and t["bel_tsmc"] < t["smc"],
            "settling time into the band: "
            + ", ".join(f"{names[r]} {t[r]:.2f} s" for r in roles),
        )

    if untracked(("bel_tsmc",)):
        verdicts["bel_learns_f"] = not_judged(("bel_tsmc",))
    else:
        m = by["bel_tsmc"].metrics
        error, size = m.get("bel_rms_approx_error"), m.get("bel_rms_ec")
        if error is None or size is None:
            verdicts["bel_learns_f"] = _verdict(
                None, f"{names['bel_tsmc']} logged no EC over the steady part"
            )
        else:
            verdicts["bel_learns_f"] = _verdict(
                error < APPROXIMATES * size,
                f"steady part: RMS(EC − MO) = {error:.3g} against "
                f"RMS(EC) = {size:.3g} (norm of [N, N m]; approximates if below "
                f"{APPROXIMATES:.0%} of it)",
            )
    return verdicts


def _finite_time(by, names, untracked) -> dict:
    """The finite-time verdict of eq. (34), channel by channel."""
    terminal = ("tsmc", "bel_tsmc")
    reason = untracked(terminal)
    if reason:
        return _verdict(None, reason)
    tolerance = (
        f"(held within {FINITE_TIME_RTOL:.0%} + {FINITE_TIME_ATOL * 1e3:g} ms of "
        "the prediction)"
    )
    parts, held, exercised = [], True, False
    for role in terminal:
        run = by[role]
        checks = run.metrics.get("finite_time") or []
        e_tol = run.metrics.get("finite_time_e_tol", 1e-3)
        for channel, check in zip(("v", "w"), checks, strict=False):
            label = f"{names[role]} {channel}"
            if check.get("t_reach_s") is None:
                held = False
                exercised = True
                parts.append(f"{label}: never stayed on the surface band")
                continue
            e_reach = abs(check["e_at_reach"])
            if e_reach <= e_tol:
                parts.append(
                    f"{label}: not exercised (|e(t_reach)| = {e_reach:.2g} "
                    f"already within {e_tol:g})"
                )
                continue
            exercised = True
            measured, predicted = check.get("measured_s"), check["predicted_to_tol_s"]
            if measured is None:
                held = False
                parts.append(f"{label}: |e| never stayed within {e_tol:g}")
                continue
            ok = measured <= predicted * (1 + FINITE_TIME_RTOL) + FINITE_TIME_ATOL
            held = held and ok
            parts.append(
                f"{label}: {measured:.3f} s measured against {predicted:.3f} s "
                f"predicted from |e(t_reach)| = {e_reach:.3g}"
            )
    if not exercised:
        return _verdict(
            None,
            "the errors were already within the tolerance when the surface was "
            "reached; " + "; ".join(parts),
            mark="not exercised",
        )
    return _verdict(held, "; ".join(parts) + f" {tolerance}")


def _verdict(held, why, mark=None) -> dict:
    """``{"held", "mark", "why"}``; the mark follows ``held`` unless given."""
    if mark is None:
        mark = {True: "held", False: "did NOT hold", None: "not judged"}[held]
    return {"held": held, "mark": mark, "why": why}


__all__ = [
    "APPROXIMATES",
    "CLAIM_TEXT",
    "FINITE_TIME_ATOL",
    "FINITE_TIME_RTOL",
    "SIMILAR",
    "judge_claims",
]
