"""``bench reproduce`` (the main job, ``make demo``) against the same work done command by command.

Run: ``.venv/bin/python benchmarks/reproduce.py``. Not a test.

* **bench reproduce**: one process, four records, four orbit runs, two comparisons, six figures and the
  summary. Target: under 60 s on a 2-core machine.
* **baseline**: what a user would script without it, in the same run: ``bench record`` four times,
  ``bench orbits --plot`` four times and ``bench compare`` twice, one process each (figures of the
  response and summary not included, so the baseline does less work).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH = str(Path(sys.executable).with_name("bench"))


def run(cmd: list[str]) -> None:
    subprocess.run(cmd, check=True, capture_output=True)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run([BENCH, "reproduce", "-o", str(Path(tmp) / "repro")])
        t_job = time.perf_counter() - t0

        t0 = time.perf_counter()
        files = {}
        for case in ("mistuned", "tuned"):
            for grams in ("250g", "500g"):
                path = str(Path(tmp) / f"{case}-{grams}.h5")
                run([BENCH, "record", "--case", case, "--unbalance", grams, "-o", path])
                run([BENCH, "orbits", path, "--plot", path.replace(".h5", ".png")])
                files[(case, grams)] = path
        for grams in ("250g", "500g"):
            run([BENCH, "compare", files[("mistuned", grams)], files[("tuned", grams)]])
        t_base = time.perf_counter() - t0
    print(f"bench reproduce (one process): {t_job:.1f} s (target < 60 s)")
    print(f"baseline, 10 separate commands (record x4, orbits --plot x4, compare x2): {t_base:.1f} s")
    print(f"ratio baseline / bench reproduce: {t_base / t_job:.2f}x")


if __name__ == "__main__":
    main()
