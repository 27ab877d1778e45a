"""numerics.avalanche.bandwidth: the STREAM-like triad and the step floor."""

import pytest

from numerics.avalanche import bandwidth


def test_triad_measures_a_plausible_bandwidth():
    bw = bandwidth.triad_bandwidth(1200 * 600, repeats=5)
    # any machine of this decade moves between 0.5 GB/s and 2 TB/s
    assert 5e8 < bw.bytes_per_second < 2e12
    floor = bw.floor_seconds(4, 1200 * 600)
    assert floor == pytest.approx(4 * 1200 * 600 * 8 / bw.bytes_per_second)


def test_too_small_arrays_are_refused():
    with pytest.raises(ValueError):
        bandwidth.triad_bandwidth(10)


def test_bench_triad(benchmark):
    bw = benchmark.pedantic(bandwidth.triad_bandwidth, args=(1200 * 600,),
                            kwargs={"repeats": 10}, rounds=1, iterations=1)
    assert bw.seconds > 0
