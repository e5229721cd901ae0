"""Benchmark (not a test): wall time of ``veloce-pin --help`` against ``python3 -c "import numpy"``.

Both are started as fresh processes, alternately, RUNS times each; the medians and their ratio are printed.
Target: the median of ``veloce-pin --help`` <= 0.3 s (``add_arguments`` of every sub-command imports nothing
heavy, so ``--help`` costs about one numpy-free Python start plus argparse).

Usage: ``PYTHONPATH=. python3 tests/bench_help.py [RUNS]`` (default 11). The console script installed next
to the interpreter is timed if there is one, else ``python3 -m veloce_pin.cli``.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET_S = 0.3


def _time(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(runs: int = 11) -> int:
    script = Path(sys.executable).with_name("veloce-pin")
    help_cmd = [str(script), "--help"] if script.exists() else [sys.executable, "-m", "veloce_pin.cli", "--help"]
    numpy_cmd = [sys.executable, "-c", "import numpy"]
    _time(help_cmd), _time(numpy_cmd)  # warm the file cache
    t_help, t_numpy = [], []
    for _ in range(runs):
        t_help.append(_time(help_cmd))
        t_numpy.append(_time(numpy_cmd))
    m_help, m_numpy = statistics.median(t_help), statistics.median(t_numpy)
    print(f"load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    print(f"{' '.join(help_cmd)}: median {m_help:.3f} s over {runs} runs (min {min(t_help):.3f}, "
          f"max {max(t_help):.3f})")
    print(f"{' '.join(numpy_cmd)}: median {m_numpy:.3f} s over {runs} runs (min {min(t_numpy):.3f}, "
          f"max {max(t_numpy):.3f})")
    print(f"ratio help / numpy import: {m_help / m_numpy:.2f}; target median <= {TARGET_S} s: "
          f"{'met' if m_help <= TARGET_S else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 11))
