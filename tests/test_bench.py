"""drake-wmr bench: the rows it prints and the figures it returns."""

from drake_wmr.bench import run_bench


def test_bench_prints_ratios(capsys):
    lines = []
    figures = run_bench(duration=0.05, out=lines.append)
    assert set(figures) == {"contact", "ideal"}
    assert set(figures["contact"]) == {"plant_only", "SMC", "TSMC", "BEL-TSMC"}
    assert sum("ratio to plant only" in line for line in lines) == 6
    assert all(value > 0 for row in figures.values() for value in row.values())
