"""Executors for the study tests."""

from rockdrill.studies.executor import SerialExecutor


class InterruptAfter(SerialExecutor):
    """A serial executor whose caller is interrupted (Ctrl-C) after `n` finished designs."""

    def __init__(self, n):
        self.n = n

    def as_completed(self, fn, items, lost=None):
        for k, (i, r) in enumerate(super().as_completed(fn, items, lost)):
            if k == self.n:
                raise KeyboardInterrupt
            yield i, r
