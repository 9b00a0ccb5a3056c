"""The paper's claims judged on runs: held, did not hold, not judged, with numbers."""

from run_summaries import run

from drake_wmr.claims import judge_claims


def test_claims_hold_when_numbers_say_so():
    verdicts = judge_claims(
        [run("smc", 2.4, 1000.0), run("tsmc", 1.06, 900.0), run("bel_tsmc", 0.95, 0.5)]
    )
    assert all(v["held"] is True for v in verdicts.values()), verdicts
    assert "BEL-TSMC 0.95 s, TSMC 1.06 s" in verdicts["bel_as_fast_as_tsmc"]["why"]


def test_claims_fail_with_their_numbers():
    verdicts = judge_claims(
        [run("smc", 1.0, 10.0), run("tsmc", 3.0, 20.0), run("bel_tsmc", None, 30.0)]
    )
    assert verdicts["finite_time"]["held"] is False
    assert "BEL-TSMC never stayed within the band" in verdicts["finite_time"]["why"]
    assert verdicts["chattering_order"]["held"] is False
    assert "SMC 10.0 N m/s" in verdicts["chattering_order"]["why"]
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    # RMS(EC − MO) of 0.6 against RMS(EC) of 1.0 is no approximation of f.
    verdicts = judge_claims(
        [
            run("smc", 1.0, 3.0),
            run("tsmc", 1.0, 2.0),
            run("bel_tsmc", 1.0, 1.0, approx=(0.6, 1.0)),
        ]
    )
    assert verdicts["bel_learns_f"]["held"] is False
    assert "RMS(EC − MO) = 0.6 against RMS(EC) = 1" in verdicts["bel_learns_f"]["why"]
    # 25 % rule: 1.3 s against 1.0 s is not "about as fast".
    verdicts = judge_claims(
        [run("smc", 2.0, 3.0), run("tsmc", 1.0, 2.0), run("bel_tsmc", 1.3, 1.0)]
    )
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    assert verdicts["faster_than_smc"]["held"] is True


def test_failed_run_makes_claims_unjudged_not_true():
    verdicts = judge_claims(
        [
            run("smc", None, 5.0, status="failed", failure_time=1.01),
            run("tsmc", None, 5.0, status="failed", failure_time=0.17),
            run("bel_tsmc", None, 5.0, status="failed", failure_time=0.05),
        ]
    )
    assert verdicts["finite_time"]["held"] is False
    assert "TSMC failed at t = 0.17 s" in verdicts["finite_time"]["why"]
    assert verdicts["chattering_order"]["held"] is None
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is None


def test_claims_find_the_papers_controllers_by_type_whatever_their_names():
    runs = [
        run("smc", 2.4, 1000.0),
        run("tsmc", 1.06, 900.0),
        run("bel_tsmc", 0.95, 0.5),
    ]
    for summary, name in zip(runs, ("baseline", "terminal", "learning"), strict=True):
        summary.controller = name
    verdicts = judge_claims(runs)
    assert all(v["held"] is True for v in verdicts.values()), verdicts
    assert "learning 0.95 s, terminal 1.06 s" in verdicts["bel_as_fast_as_tsmc"]["why"]


def test_a_missing_controller_is_not_judged():
    verdicts = judge_claims([run("smc", 2.4, 1000.0), run("tsmc", 1.06, 900.0)])
    assert verdicts["bel_learns_f"]["held"] is None
    assert verdicts["chattering_order"]["held"] is None
