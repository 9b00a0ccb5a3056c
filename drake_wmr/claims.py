"""The paper's claims, judged on the measured runs of one (scenario, plant) group.

Each verdict is ``{"held": True | False | None, "mark": ..., "number": ...,
"why": ...}``: ``mark`` is "held", "did NOT hold", "not judged" or (for the
finite-time claim) "not exercised"; ``number`` is the one comparison the
mark rests on, short enough for a table cell (or, when not judged, which
run did not track); ``why`` gives all the numbers or the reason. A claim is
judged only on runs that tracked (status ``ok``, see
:mod:`drake_wmr.status`): a run that failed or did not converge makes the
claims about it "not judged". A claim about a controller that did not run
at all is left out: there is nothing to judge. Every ``why`` says what was
compared with what, in the same units. The thresholds are the named
constants here.
"""

import itertools
import math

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

#: How each claim is judged, and what its ``number`` shows.
CLAIM_RULE = {
    "finite_time": "per channel of TSMC and BEL-TSMC, the time from entering "
    "the surface band to |e| within its tolerance, against eq. (34)'s "
    f"prediction to that tolerance: held within {FINITE_TIME_RTOL:.0%} + "
    f"{FINITE_TIME_ATOL * 1e3:g} ms; the channel with the least room is shown. "
    "Not exercised where |e| is already within the tolerance on entering the band",
    "chattering_order": "wheel-torque total variation per second (TV) over the "
    "steady part, mean of both wheels: BEL-TSMC < TSMC < SMC",
    "bel_as_fast_as_tsmc": "settling times into the band, BEL-TSMC against "
    f"TSMC: within {SIMILAR:.0%} of TSMC's",
    "faster_than_smc": "settling times into the band, TSMC and BEL-TSMC "
    "against SMC: both shorter",
    "bel_learns_f": "over the steady part, RMS(EC − MO) below "
    f"{APPROXIMATES:.0%} of RMS(EC) (EC, eq. 33, is the measured f)",
}


def judge_claims(runs: list[RunSummary]) -> dict:
    """The paper's claims checked on one (scenario, plant) group of runs.

    The paper's three controllers are found by their entry's ``paper_role``:
    the first run of an ``!Smc``, ``!Tsmc`` and ``!BelTsmc`` entry (named
    whatever the scenario calls them); ablation runs are not part of ``runs``.
    A claim about a controller with no run in the group is left out.

    Claims (section 5 and the abstract), and the ``number`` of each:

    - finite_time: in each channel of TSMC and BEL-TSMC, once |s| is within
      its band (t_reach), |e| reaches the tolerance within eq. (34)'s
      prediction (:data:`FINITE_TIME_RTOL`, :data:`FINITE_TIME_ATOL`); "not
      exercised" where |e(t_reach)| is already within the tolerance. Number:
      the channel with the least room to its limit, measured against
      predicted (or the largest |e(t_reach)| when none was exercised).
    - chattering_order: wheel-torque total variation per second over the
      steady part, mean of both wheels: BEL-TSMC < TSMC < SMC. Number: the
      three, in that order, with the relations measured.
    - bel_as_fast_as_tsmc: BEL-TSMC settles within :data:`SIMILAR` of TSMC.
      Number: both settling times and their relative difference.
    - faster_than_smc: both terminal controllers settle before SMC. Number:
      the three settling times.
    - bel_learns_f: over the steady part RMS(EC − MO) < :data:`APPROXIMATES`
      × RMS(EC), EC being the estimate of f of eq. (33). Number: the ratio.

    Args:
        runs: the runs of one group.

    Returns:
        claim -> ``{"held": True | False | None, "mark": word, "number": text,
        "why": text}``, in the order of :data:`CLAIM_TEXT`, claims about a
        controller that did not run left out.
    """
    by = {}
    for run in runs:  # the first entry of each of the paper's controller types
        if run.paper_role is not None and run.paper_role not in by:
            by[run.paper_role] = run

    def untracked(roles):
        """(short, long) reasons the claim about ``roles`` cannot be judged, or None."""
        short, long = [], []
        for role in roles:
            run = by[role]
            if run.status != "ok":
                word = "failed" if run.status == "failed" else "did not converge"
                short.append(f"{run.controller} {word}")
                # The first clause says it; the status table has the rest.
                long.append(f"{run.controller} {word}: {run.reason.split(';')[0]}")
        return ("; ".join(short), "; ".join(long)) if short else None

    judges = {
        "finite_time": (("tsmc", "bel_tsmc"), _finite_time),
        "chattering_order": (("smc", "tsmc", "bel_tsmc"), _chattering_order),
        "bel_as_fast_as_tsmc": (("tsmc", "bel_tsmc"), _bel_as_fast_as_tsmc),
        "faster_than_smc": (("smc", "tsmc", "bel_tsmc"), _faster_than_smc),
        "bel_learns_f": (("bel_tsmc",), _bel_learns_f),
    }
    verdicts = {}
    for claim, (roles, judge) in judges.items():
        if not all(role in by for role in roles):
            continue  # a controller it is about did not run
        reasons = untracked(roles)
        if reasons:
            verdicts[claim] = _verdict(None, reasons[0], reasons[1])
        else:
            verdicts[claim] = judge({role: by[role] for role in roles})
    return verdicts


def _chattering_order(by) -> dict:
    roles = ("bel_tsmc", "tsmc", "smc")  # the claim's order, least first
    tv = {r: mean_of(by[r].metrics.get("tv_rate_Nm_per_s")) for r in roles}
    return _verdict(
        tv["bel_tsmc"] < tv["tsmc"] < tv["smc"],
        f"TV {_chain([tv[r] for r in roles])} N m/s",
        "wheel-torque total variation per second over the steady part, "
        "mean of both wheels: "
        + ", ".join(f"{by[r].controller} {tv[r]:.3g} N m/s" for r in roles[::-1]),
    )


def _bel_as_fast_as_tsmc(by) -> dict:
    t_bel = by["bel_tsmc"].metrics.get("settling_time_s")
    t_tsmc = by["tsmc"].metrics.get("settling_time_s")
    reference = max(t_tsmc, 1e-9)
    return _verdict(
        abs(t_bel - t_tsmc) <= SIMILAR * reference,
        f"settle {t_bel:.2f} s vs {t_tsmc:.2f} s ({(t_bel - t_tsmc) / reference:+.0%})",
        f"settling time into the band: {by['bel_tsmc'].controller} "
        f"{t_bel:.2f} s against {by['tsmc'].controller} {t_tsmc:.2f} s "
        f"(about equal: within {SIMILAR:.0%})",
    )


def _faster_than_smc(by) -> dict:
    roles = ("tsmc", "bel_tsmc", "smc")
    t = {r: by[r].metrics.get("settling_time_s") for r in roles}
    return _verdict(
        t["tsmc"] < t["smc"] and t["bel_tsmc"] < t["smc"],
        f"settle {t['tsmc']:.2f} s, {t['bel_tsmc']:.2f} s vs {t['smc']:.2f} s",
        "settling time into the band: "
        + ", ".join(f"{by[r].controller} {t[r]:.2f} s" for r in ("smc", *roles[:2])),
    )


def _bel_learns_f(by) -> dict:
    bel = by["bel_tsmc"]
    error, size = bel.metrics.get("bel_rms_approx_error"), bel.metrics.get("bel_rms_ec")
    if error is None or size is None:
        return _verdict(
            None, "no EC logged", f"{bel.controller} logged no EC over the steady part"
        )
    return _verdict(
        error < APPROXIMATES * size,
        f"RMS(EC − MO) / RMS(EC) = {_share(error, size)}",
        f"steady part: RMS(EC − MO) = {error:.3g} against "
        f"RMS(EC) = {size:.3g} (norm of [N, N m]; approximates if below "
        f"{APPROXIMATES:.0%} of it)",
    )


def _finite_time(by) -> dict:
    """The finite-time verdict of eq. (34), channel by channel."""
    tolerance = (
        f"(held within {FINITE_TIME_RTOL:.0%} + {FINITE_TIME_ATOL * 1e3:g} ms of "
        "the prediction)"
    )
    parts, held, exercised = [], True, False
    # The number: the exercised channel with the least room (most negative:
    # furthest beyond its limit), else the largest |e(t_reach)|.
    worst, room, largest = None, math.inf, None
    for role in ("tsmc", "bel_tsmc"):
        run = by[role]
        checks = run.metrics.get("finite_time") or []
        e_tol = run.metrics.get("finite_time_e_tol", 1e-3)
        for channel, check in zip(("v", "w"), checks, strict=False):
            label = f"{run.controller} {channel}"
            if check.get("t_reach_s") is None:
                held = False
                exercised = True
                parts.append(f"{label}: never stayed on the surface band")
                worst, room = f"{label} never reached its band", -math.inf
                continue
            e_reach = abs(check["e_at_reach"])
            if e_reach <= e_tol:
                parts.append(
                    f"{label}: not exercised (|e(t_reach)| = {e_reach:.2g} "
                    f"already within {e_tol:g})"
                )
                if largest is None or e_reach > largest[0]:
                    largest = (e_reach, e_tol)
                continue
            exercised = True
            measured, predicted = check.get("measured_s"), check["predicted_to_tol_s"]
            if measured is None:
                held = False
                parts.append(f"{label}: |e| never stayed within {e_tol:g}")
                if room > -math.inf:
                    worst, room = f"{label}: |e| never within {e_tol:g}", -math.inf
                continue
            limit = predicted * (1 + FINITE_TIME_RTOL) + FINITE_TIME_ATOL
            held = held and measured <= limit
            if limit - measured < room:
                worst = f"{label}: {measured:.3f} s vs {predicted:.3f} s predicted"
                room = limit - measured
            parts.append(
                f"{label}: {measured:.3f} s measured against {predicted:.3f} s "
                f"predicted from |e(t_reach)| = {e_reach:.3g}"
            )
    if not exercised:
        number = "no channel"
        if largest is not None:
            number = f"max |e(t_reach)| = {largest[0]:.2g} ≤ {largest[1]:g}"
        return _verdict(
            None,
            number,
            "the errors were already within the tolerance when the surface was "
            "reached; " + "; ".join(parts),
            mark="not exercised",
        )
    return _verdict(held, worst, "; ".join(parts) + f" {tolerance}")


def _chain(values) -> str:
    """``"a < b ≥ c"``: the values (3 significant digits) with the relation
    measured between each neighbouring pair."""
    text = f"{values[0]:.3g}"
    for a, b in itertools.pairwise(values):
        sign = "<" if a < b else "≥" if a >= b else "?"  # "?": a NaN
        text += f" {sign} {b:.3g}"
    return text


def _share(value, reference) -> str:
    return f"{value / reference:.2f}" if reference else "–"


def _verdict(held, number, why, mark=None) -> dict:
    """``{"held", "mark", "number", "why"}``; the mark follows ``held`` unless
    given."""
    if mark is None:
        mark = {True: "held", False: "did NOT hold", None: "not judged"}[held]
    return {"held": held, "mark": mark, "number": number, "why": why}


__all__ = [
    "APPROXIMATES",
    "CLAIM_RULE",
    "CLAIM_TEXT",
    "FINITE_TIME_ATOL",
    "FINITE_TIME_RTOL",
    "SIMILAR",
    "judge_claims",
]
