"""The first build + 6x6 compliance of an n-stage lift in a fresh process (issue 15).

After a warm-up on a 10-stage lift (imports, first-call set-up), times one
``models.scissor_lift(n, 0.25 n).compliance("ee")`` and reports it with the
process's peak RSS, as JSON: ``python benchmarks/first_call.py 10000``.
Fresh memory pages are slow on these VMs, so memory touched is time: this is
the call a user waits for.
"""

import json
import resource
import sys
import time

import models


def main(n_stages: int) -> dict[str, float]:
    models.scissor_lift(10, 2.5).compliance("ee")
    start = time.perf_counter()
    models.scissor_lift(n_stages, 0.25 * n_stages).compliance("ee")
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    return {"n_stages": n_stages, "seconds": seconds, "peak_rss_mb": peak}


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]))))
