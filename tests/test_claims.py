"""The paper's claims judged on runs: held, did not hold, not judged, with numbers."""

import pytest
from run_summaries import channel, run

from drake_wmr.claims import (
    FINITE_TIME_ATOL,
    FINITE_TIME_RTOL,
    judge_claims,
)


def paper(smc=(2.4, 1000.0), tsmc=(1.06, 900.0), bel=(0.95, 0.5), **bel_kwargs):
    return [run("smc", *smc), run("tsmc", *tsmc), run("bel_tsmc", *bel, **bel_kwargs)]


def test_claims_hold_when_numbers_say_so():
    verdicts = judge_claims(paper())
    assert all(v["held"] is True for v in verdicts.values()), verdicts
    assert all(v["mark"] == "held" for v in verdicts.values())
    why = verdicts["bel_as_fast_as_tsmc"]["why"]
    assert "BEL-TSMC 0.95 s against TSMC 1.06 s" in why and "within 25%" in why
    assert (
        "SMC 1e+03 N m/s, TSMC 900 N m/s, BEL-TSMC 0.5 N m/s"
        in (verdicts["chattering_order"]["why"])
    )
    assert (
        "0.232 s measured against 0.233 s predicted" in (verdicts["finite_time"]["why"])
    )


def test_claims_fail_with_their_numbers():
    verdicts = judge_claims(paper(smc=(1.0, 10.0), tsmc=(3.0, 20.0), bel=(1.0, 30.0)))
    assert verdicts["chattering_order"]["held"] is False
    assert verdicts["chattering_order"]["mark"] == "did NOT hold"
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    assert verdicts["faster_than_smc"]["held"] is False
    # RMS(EC − MO) of 0.6 against RMS(EC) of 1.0 is no approximation of f.
    verdicts = judge_claims(paper(approx=(0.6, 1.0)))
    assert verdicts["bel_learns_f"]["held"] is False
    assert "RMS(EC − MO) = 0.6 against RMS(EC) = 1" in verdicts["bel_learns_f"]["why"]
    # 25 % rule: 1.3 s against 1.0 s is not "about as fast".
    verdicts = judge_claims(paper(smc=(2.0, 3.0), tsmc=(1.0, 2.0), bel=(1.3, 1.0)))
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    assert verdicts["faster_than_smc"]["held"] is True


def test_finite_time_is_judged_by_eq_34_per_channel():
    # The tolerance: measured <= predicted (1 + rtol) + atol.
    predicted = 0.1
    limit = predicted * (1 + FINITE_TIME_RTOL) + FINITE_TIME_ATOL  # 0.13 s
    inside = [channel(0.2, limit - 1e-6, predicted), channel(0.03, 0.05, 0.05)]
    outside = [channel(0.2, limit + 1e-3, predicted), channel(0.03, 0.05, 0.05)]
    assert judge_claims(paper(finite_time=inside))["finite_time"]["held"] is True
    verdict = judge_claims(paper(finite_time=outside))["finite_time"]
    assert verdict["held"] is False
    assert "BEL-TSMC v: 0.131 s measured against 0.100 s predicted" in verdict["why"]
    assert "held within 25% + 5 ms of the prediction" in verdict["why"]


def test_finite_time_not_exercised_when_the_errors_are_already_small():
    small = [channel(5e-4, 0.0, 0.0), channel(-2e-4, 0.0, 0.0)]
    runs = [run("smc", 2.0, 3.0), run("tsmc", 1.0, 2.0, finite_time=small)]
    runs.append(run("bel_tsmc", 1.0, 1.0, finite_time=small))
    verdict = judge_claims(runs)["finite_time"]
    assert verdict["held"] is None and verdict["mark"] == "not exercised"
    assert "|e(t_reach)| = 0.0005 already within 0.001" in verdict["why"]
    # One exercised channel that agrees: held, the others said not exercised.
    mixed = [channel(0.2, 0.232, 0.233), channel(-2e-4, 0.0, 0.0)]
    runs[2] = run("bel_tsmc", 1.0, 1.0, finite_time=mixed)
    verdict = judge_claims(runs)["finite_time"]
    assert verdict["held"] is True and "BEL-TSMC w: not exercised" in verdict["why"]


def test_never_reaching_the_surface_does_not_hold():
    never = [dict(channel(0.2, None, 0.2), t_reach_s=None), channel(0.03, 0.09, 0.1)]
    verdict = judge_claims(paper(finite_time=never))["finite_time"]
    assert verdict["held"] is False
    assert "BEL-TSMC v: never stayed on the surface band" in verdict["why"]


@pytest.mark.parametrize("status", ["failed", "not_converged"])
def test_runs_that_did_not_track_make_their_claims_not_judged(status):
    runs = paper()
    runs[2] = run("bel_tsmc", None, 5.0, status=status, failure_time=0.05)
    verdicts = judge_claims(runs)
    word = "failed" if status == "failed" else "did not converge"
    for claim in ("finite_time", "chattering_order", "bel_as_fast_as_tsmc"):
        assert verdicts[claim]["held"] is None, claim
        assert verdicts[claim]["mark"] == "not judged"
        assert f"BEL-TSMC {word}: " in verdicts[claim]["why"]
    assert verdicts["bel_learns_f"]["held"] is None


def test_claims_find_the_papers_controllers_by_role_whatever_their_names():
    runs = paper()
    for summary, name in zip(runs, ("baseline", "terminal", "learning"), strict=True):
        summary.controller = name
    verdicts = judge_claims(runs)
    assert all(v["held"] is True for v in verdicts.values()), verdicts
    assert (
        "learning 0.95 s against terminal 1.06 s"
        in (verdicts["bel_as_fast_as_tsmc"]["why"])
    )


def test_a_missing_controller_is_not_judged():
    verdicts = judge_claims([run("smc", 2.4, 1000.0), run("tsmc", 1.06, 900.0)])
    assert verdicts["bel_learns_f"] == {
        "held": None,
        "mark": "not judged",
        "why": "BEL-TSMC did not run",
    }
    assert verdicts["chattering_order"]["held"] is None
    assert verdicts["finite_time"]["why"] == "BEL-TSMC did not run"
