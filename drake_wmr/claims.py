"""The paper's claims, judged on the measured runs of one (scenario, plant) group.

Each verdict is ``{"held": True | False | None, "why": ...}``: ``None`` is
"not judged", with the reason. The thresholds are named constants here.
"""

from drake_wmr.runs import RunSummary
from drake_wmr.runs import fmt as _fmt

#: Two values count as "about equal" when they differ by less than this share.
SIMILAR = 0.25

#: MO "approximates f" when RMS(EC − MO) is below this share of RMS(EC).
APPROXIMATES = 0.5


def judge_claims(runs: list[RunSummary]) -> dict:
    """The paper's claims checked on one (scenario, plant) group of runs.

    The paper's three controllers are found by their entry's ``paper_role``:
    the first run of an ``!Smc``, ``!Tsmc`` and ``!BelTsmc`` entry (named
    whatever the scenario calls them); ablation runs are not part of ``runs``.

    Args:
        runs: the runs of one group.

    Returns claim -> {"held": True | False | None, "why": text with numbers}.
    ``None`` means the claim could not be judged (a run is missing or failed).

    Claims (section 5 and the abstract):
      finite_time: TSMC and BEL-TSMC bring the position error into the band
          and keep it there (settling time exists) before the run ends.
      chattering_order: chattering (total variation of the wheel torques per
          second, over the steady part) is BEL-TSMC < TSMC < SMC.
      bel_as_fast_as_tsmc: BEL-TSMC settles within 25 % of TSMC's time.
      faster_than_smc: both terminal controllers settle before SMC.
      bel_learns_f: MO approximates f (Remark 4.2): over the steady part,
          RMS(EC − MO) < 50 % of RMS(EC), EC being the estimate of f (33).
    """
    by = {}
    for run in runs:  # the first entry of each of the paper's controller types
        role = run.paper_role
        if role is not None and role not in by:
            by[role] = run
    label = {role: run.controller for role, run in by.items()}

    def name_of(role):
        return label.get(role, {"smc": "SMC", "tsmc": "TSMC"}.get(role, "BEL-TSMC"))

    verdicts = {}
    failed = [r for r in by.values() if r.status != "ok"]
    failed_note = (
        (
            "cannot compare: "
            + ", ".join(
                f"{r.controller} failed at t = {r.failure_time:.2f} s" for r in failed
            )
        )
        if failed
        else None
    )

    def settle(kind):
        run = by.get(kind)
        if run is None or run.status != "ok":
            return None
        return run.metrics.get("settling_time_s")

    def chatter(kind):
        run = by.get(kind)
        if run is None or run.status != "ok":
            return None
        values = run.metrics.get("tv_rate_Nm_per_s")
        return None if values is None else sum(values) / len(values)

    terminal = [k for k in ("tsmc", "bel_tsmc") if k in by]
    if not terminal:
        verdicts["finite_time"] = {"held": None, "why": "no terminal controller ran"}
    else:
        parts, held = [], True
        for kind in terminal:
            run = by[kind]
            t_settle = settle(kind)
            name = label[kind]
            if run.status != "ok":
                held = False
                parts.append(f"{name} failed at t = {run.failure_time:.2f} s")
            elif t_settle is None:
                held = False
                final = run.metrics.get("final_error_m")
                parts.append(
                    f"{name} never stayed within the band (final {final:.3g} m)"
                )
            else:
                parts.append(f"{name} within the band from t = {t_settle:.2f} s")
        verdicts["finite_time"] = {"held": held, "why": "; ".join(parts)}

    values = {k: chatter(k) for k in ("smc", "tsmc", "bel_tsmc")}
    if any(v is None for v in values.values()):
        verdicts["chattering_order"] = {
            "held": None,
            "why": failed_note or "a run is missing: cannot compare chattering",
        }
    else:
        held = values["bel_tsmc"] < values["tsmc"] < values["smc"]
        verdicts["chattering_order"] = {
            "held": held,
            "why": "torque total variation per second (mean of both wheels): "
            + ", ".join(f"{label[k]} {v:.1f} N m/s" for k, v in values.items()),
        }

    t_bel, t_tsmc, t_smc = settle("bel_tsmc"), settle("tsmc"), settle("smc")
    if t_bel is None or t_tsmc is None:
        verdicts["bel_as_fast_as_tsmc"] = {
            "held": None if failed_note else False,
            "why": failed_note
            or f"settling times: {name_of('bel_tsmc')} {_fmt(t_bel)}, "
            f"{name_of('tsmc')} {_fmt(t_tsmc)}",
        }
    else:
        held = abs(t_bel - t_tsmc) <= SIMILAR * max(t_tsmc, 1e-9)
        verdicts["bel_as_fast_as_tsmc"] = {
            "held": held,
            "why": f"settling times: {name_of('bel_tsmc')} {t_bel:.2f} s, "
            f"{name_of('tsmc')} {t_tsmc:.2f} s",
        }
    if t_bel is None or t_tsmc is None:
        verdicts["faster_than_smc"] = {
            "held": None if failed_note else False,
            "why": failed_note or "a terminal controller did not settle",
        }
    else:
        held = t_smc is None or (t_bel < t_smc and t_tsmc < t_smc)
        verdicts["faster_than_smc"] = {
            "held": held,
            "why": f"settling times: {name_of('smc')} {_fmt(t_smc)}, "
            f"{name_of('tsmc')} {t_tsmc:.2f} s, {name_of('bel_tsmc')} {t_bel:.2f} s",
        }
    bel = by.get("bel_tsmc")
    error = size = None
    if bel is not None and bel.status == "ok":
        error = bel.metrics.get("bel_rms_approx_error")
        size = bel.metrics.get("bel_rms_ec")
    if error is None or size is None:
        verdicts["bel_learns_f"] = {
            "held": None,
            "why": failed_note or "no BEL-TSMC run with a non-zero EC",
        }
    else:
        verdicts["bel_learns_f"] = {
            "held": error < APPROXIMATES * size,
            "why": f"steady part: RMS(EC − MO) = {error:.3g} against "
            f"RMS(EC) = {size:.3g} (N, N m)",
        }
    return verdicts


CLAIM_TEXT = {
    "finite_time": "TSMC and BEL-TSMC converge in finite time",
    "chattering_order": "BEL-TSMC chatters less than TSMC, both less than SMC",
    "bel_as_fast_as_tsmc": "BEL-TSMC converges about as fast as TSMC",
    "faster_than_smc": "TSMC and BEL-TSMC converge faster than SMC",
    "bel_learns_f": "BEL's output MO approximates the lumped uncertainty f",
}

__all__ = ["APPROXIMATES", "CLAIM_TEXT", "SIMILAR", "judge_claims"]
