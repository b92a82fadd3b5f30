"""Reusable memory for the solver's output blocks over a loop of batches.

A generation worker simulates batch after batch of the same size. Each batch's output blocks
(about 1 GB for 16 runs of 12 s at 20 kHz) are fresh memory from the operating system, which
zeroes every page on first touch: measured with ``perf`` on a 64-run generation with two
workers, ``clear_page_erms`` took 11 % of all CPU time. An :class:`OutputArena` keeps one
block and hands it out again, as long as no array of its last use is still alive (a result
someone kept): then it allocates a new block and lets the old one go with its last view, so a
kept result is never overwritten.

The kernel writes every sample of every output array it is given, so a reused block needs no
clearing (:func:`rvfault.dynamics.contact.solver.simulate_contact` relies on that). The check
and the carving happen under a lock, so threads sharing an arena (a multi-threaded dask worker)
never get the same memory.
"""

from __future__ import annotations

import sys
import threading

import numpy as np

__all__ = ["OutputArena"]


class OutputArena:
    """One reusable float64 block, carved into output arrays.

    Examples
    --------
    >>> arena = OutputArena()
    >>> a = arena.arrays([(2, 3), (4,)])
    >>> [x.shape for x in a]
    [(2, 3), (4,)]
    >>> first = arena.block_id
    >>> del a                                   # nothing of the last use is alive
    >>> b = arena.arrays([(5,)]); arena.block_id == first
    True
    >>> c = arena.arrays([(5,)]); arena.block_id == first   # b still alive: a new block
    False
    """

    def __init__(self):
        self._block = None
        self.block_id = 0
        self._lock = threading.Lock()

    def _free(self) -> bool:
        # references: self._block and getrefcount's argument; any view adds one (a view's
        # base is the block itself)
        return self._block is not None and sys.getrefcount(self._block) <= 2

    def arrays(self, shapes) -> list:
        """Arrays of the given shapes (float64, contents undefined), views of one block."""
        sizes = [int(np.prod(s)) for s in shapes]
        total = max(sum(sizes), 1)
        with self._lock:           # the views exist (the block is taken) before another looks
            if not (self._free() and self._block.size >= total):
                self._block = None                   # a kept result keeps its own block
                self._block = np.empty(total)
                self.block_id += 1
            out, start = [], 0
            for shape, size in zip(shapes, sizes):
                out.append(self._block[start:start + size].reshape(shape))
                start += size
        return out

    def release(self) -> None:
        """Drop the block (its memory goes back when the last array of it is gone)."""
        with self._lock:
            self._block = None
