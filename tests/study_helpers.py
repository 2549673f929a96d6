"""Executors for the study tests."""

from rockdrill.studies.executor import SerialExecutor


class InterruptAfter(SerialExecutor):
    """A serial executor whose caller is interrupted (Ctrl-C) after `n` finished designs, counted
    over all its calls."""

    def __init__(self, n):
        self.n = n
        self.finished = 0

    def as_completed(self, fn, items, lost=None):
        for i, r in super().as_completed(fn, items, lost):
            if self.finished == self.n:
                raise KeyboardInterrupt
            self.finished += 1
            yield i, r
