"""The workers benchmark's account of a gain: the cores used times the CPU a request, on hand-worked rounds."""
from __future__ import annotations

import pytest

from bench.http_load import decompose


def test_a_gain_is_the_cores_used_times_the_cpu_a_request() -> None:
    # One process: 600 req/s on 1.5 cores = 2.5 CPU ms a request. Two: 780 req/s on 1.8 cores
    # = 1.8 / 780 s = 2.3077 ms. So 780 / 600 = 1.3 = (1.8 / 1.5 = 1.2) x (2.5 / 2.3077 = 1.0833).
    one = {"service_cores": 1.5, "client_cores": 0.25}
    many = {"service_cores": 1.8, "client_cores": 0.3}
    d = decompose(one, many, 600.0, 780.0, 1.5, 2)
    assert d["gain"] == pytest.approx(1.3)
    assert d["cpu_ms_one"] == pytest.approx(2.5)
    assert d["cpu_ms_many"] == pytest.approx(1.8 / 780 * 1e3)
    assert d["cores_many"] / d["cores_one"] * d["cpu_ms_one"] / d["cpu_ms_many"] == pytest.approx(d["gain"])
    # 1.5 x 600 = 900 req/s at 2.3077 ms each: 2.0769 cores, where the load generator left 1.7 of 2.
    assert d["need_cores"] == pytest.approx(900 * 1.8 / 780)
    assert d["need_cores"] == pytest.approx(2.0769, abs=1e-4)
    assert d["free_cores"] == pytest.approx(1.7)
