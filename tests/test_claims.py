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


@pytest.mark.parametrize(
    "roles, kept",
    [
        (("smc", "tsmc"), set()),
        (("tsmc",), set()),
        (("tsmc", "bel_tsmc"), {"finite_time", "bel_as_fast_as_tsmc", "bel_learns_f"}),
        (("bel_tsmc",), {"bel_learns_f"}),
        (("smc", "bel_tsmc"), {"bel_learns_f"}),
    ],
)
def test_claims_about_a_controller_that_did_not_run_are_left_out(roles, kept):
    numbers = {"smc": (2.4, 1000.0), "tsmc": (1.06, 900.0), "bel_tsmc": (0.95, 0.5)}
    verdicts = judge_claims([run(role, *numbers[role]) for role in roles])
    # Each claim and the controllers it is about: kept only if all of them ran.
    about = {
        "finite_time": {"tsmc", "bel_tsmc"},
        "chattering_order": {"smc", "tsmc", "bel_tsmc"},
        "bel_as_fast_as_tsmc": {"tsmc", "bel_tsmc"},
        "faster_than_smc": {"smc", "tsmc", "bel_tsmc"},
        "bel_learns_f": {"bel_tsmc"},
    }
    assert {c for c, needs in about.items() if needs <= set(roles)} == kept
    assert set(verdicts) == kept
    assert all(v["mark"] != "not judged" for v in verdicts.values())


def test_each_verdict_carries_the_number_it_rests_on():
    smc, tsmc, bel = (2.4, 1000.0), (1.06, 900.0), (0.95, 0.5)
    verdicts = judge_claims(paper(smc=smc, tsmc=tsmc, bel=bel, approx=(0.3, 1.2)))
    assert verdicts["chattering_order"]["number"] == (
        f"TV {bel[1]:.3g} < {tsmc[1]:.3g} < {smc[1]:.3g} N m/s"
    )
    assert verdicts["bel_as_fast_as_tsmc"]["number"] == (
        f"settle {bel[0]:.2f} s vs {tsmc[0]:.2f} s "
        f"({(bel[0] - tsmc[0]) / tsmc[0]:+.0%})"
    )
    assert verdicts["faster_than_smc"]["number"] == (
        f"settle {tsmc[0]:.2f} s, {bel[0]:.2f} s vs {smc[0]:.2f} s"
    )
    assert verdicts["bel_learns_f"]["number"] == (
        f"RMS(EC − MO) / RMS(EC) = {0.3 / 1.2:.2f}"
    )
    # The order measured, not the one claimed: TSMC chatters more than SMC.
    verdicts = judge_claims(paper(smc=(2.0, 30.0), tsmc=(1.0, 40.0), bel=(1.0, 1.0)))
    assert verdicts["chattering_order"]["number"] == "TV 1 < 40 ≥ 30 N m/s"
    assert verdicts["chattering_order"]["held"] is False


def test_the_finite_time_number_is_the_channel_with_the_least_room():
    predicted = 0.1
    limit = predicted * (1 + FINITE_TIME_RTOL) + FINITE_TIME_ATOL
    # BEL-TSMC v is 1 µs inside its limit; every ON_TIME channel of TSMC has
    # more room (0.233 s predicted, 0.232 s measured: 64 ms).
    inside = [channel(0.2, limit - 1e-6, predicted), channel(0.03, 0.05, 0.05)]
    verdict = judge_claims(paper(finite_time=inside))["finite_time"]
    assert verdict["number"] == (
        f"BEL-TSMC v: {limit - 1e-6:.3f} s vs {predicted:.3f} s predicted"
    )
    never = [dict(channel(0.2, None, 0.2), t_reach_s=None), channel(0.03, 0.09, 0.1)]
    verdict = judge_claims(paper(finite_time=never))["finite_time"]
    assert verdict["number"] == "BEL-TSMC v never reached its band"
    small = [channel(5e-4, 0.0, 0.0), channel(-7e-4, 0.0, 0.0)]
    runs = [run("tsmc", 1.0, 2.0, finite_time=small)]
    runs.append(run("bel_tsmc", 1.0, 1.0, finite_time=small))
    verdict = judge_claims(runs)["finite_time"]
    assert verdict["mark"] == "not exercised"
    assert verdict["number"] == "max |e(t_reach)| = 0.0007 ≤ 0.001"


def test_a_claim_not_judged_names_the_runs_that_did_not_track():
    runs = paper()
    runs[0] = run("smc", None, 5.0, status="failed", failure_time=0.05)
    runs[1] = run("tsmc", None, 5.0, status="not_converged")
    verdicts = judge_claims(runs)
    assert verdicts["chattering_order"]["number"] == (
        "SMC failed; TSMC did not converge"
    )
    assert verdicts["bel_as_fast_as_tsmc"]["number"] == "TSMC did not converge"
    assert verdicts["bel_learns_f"]["held"] is True
