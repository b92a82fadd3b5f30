"""Throughput of the compiled contact solver: simulated run-seconds per CPU-second.

The figure ``rvfault bench`` reports as ``contact_run_s_per_s`` (16 units of the paper reducer
with the typical 2 µm errors, 1 s each, force channels, 20 kHz output), measured alone so that
two versions of the solver can be timed one after the other on the same machine. The kernel is
compiled (or loaded from numba's cache) by a warm-up run first.

    python benchmarks/contact_throughput.py [--batch 16] [--duration 1.0] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from rvfault.dynamics.checks.timing import typical_unit
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import FORCE_CHANNELS, simulate_contact


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    system = contact_system()
    rng = np.random.default_rng(0)
    units = [typical_unit(system.geometry, rng) for _ in range(args.batch)]
    simulate_contact(system=system, errors=units[:1], duration=0.001)     # compile / load
    best = 0.0
    for _ in range(args.repeat):
        c0 = time.process_time()
        simulate_contact(system=system, errors=units, duration=args.duration,
                         channels=FORCE_CHANNELS)
        best = max(best, args.batch * args.duration / (time.process_time() - c0))
    print(f"contact_run_s_per_s {best:.2f} (best of {args.repeat}, {args.batch} runs x "
          f"{args.duration:g} s)")


if __name__ == "__main__":
    main()
