"""The first call in a fresh process (issue 15): pytest-benchmark times each fresh process
(start-up and imports included); ``extra_info`` holds what ``first_call.py`` measures inside
it, the first build + compliance after a 10-stage warm-up and the peak RSS. Target for
10,000 stages: under 1 s and under 300 MB. CI runs the ``tiny`` case."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).with_name("first_call.py")


@pytest.mark.parametrize(
    "n_stages, rounds", [pytest.param(100, 1, id="tiny-100"), pytest.param(10000, 5, id="10000")]
)
def test_first_call_in_a_fresh_process(benchmark, n_stages, rounds):
    runs = []

    def fresh():
        out = subprocess.run(
            [sys.executable, str(SCRIPT), str(n_stages)], capture_output=True, text=True, check=True
        )
        runs.append(json.loads(out.stdout))

    benchmark.pedantic(fresh, rounds=rounds, iterations=1, warmup_rounds=0)
    seconds = sorted(run["seconds"] for run in runs)
    benchmark.extra_info["first_call_median_s"] = seconds[len(seconds) // 2]
    benchmark.extra_info["peak_rss_mb_max"] = max(run["peak_rss_mb"] for run in runs)
    assert all(run["n_stages"] == n_stages for run in runs)
