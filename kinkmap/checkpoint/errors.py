"""What a checkpointed sweep raises and warns: a checkpoint it cannot use, a repair it made,
an interruption that kept the finished chunks."""

from __future__ import annotations

import signal

__all__ = ["CheckpointError", "CheckpointWarning", "SweepInterrupted"]

class CheckpointError(ValueError):
    """A checkpoint cannot be used: another config's, locked by a live process, damaged."""


class CheckpointWarning(UserWarning):
    """Something was repaired on resume (an unreadable chunk, a stale lock or temp file)."""


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was stopped by SIGINT or SIGTERM; the finished chunks are kept.

    ``str(exc)`` says how far it got and how to resume. Attributes: ``path`` (the
    output), ``partial`` (the checkpoint directory), ``chunks_done``, ``chunks_total``,
    ``signal_name`` ("SIGINT", "SIGTERM" or "SIGHUP") and its number ``signum``.
    """

    def __init__(self, message, *, path=None, partial=None, chunks_done=0, chunks_total=0,
                 signal_name="SIGINT"):
        super().__init__(message)
        self.path = path
        self.partial = partial
        self.chunks_done = chunks_done
        self.chunks_total = chunks_total
        self.signal_name = signal_name
        self.signum = int(getattr(signal, signal_name, signal.SIGINT))

    def __str__(self):
        return str(self.args[0]) if self.args else ""
