"""What a ``progress=`` argument of the library may be, and the bar ``progress=True`` draws.

The long functions (:func:`kinkmap.sweep`, :func:`kinkmap.checkpoint.sweep_to_file`)
report as ``progress(done, total, what)``. Their ``progress`` is a callable of that
protocol, None (no report), or True: a :class:`TqdmBar`, a ``tqdm.auto`` bar, which is the
notebook widget in Jupyter and a text bar on stderr elsewhere. The library draws nothing
unless it is asked to: a bar exists only for ``progress=True``. tqdm is imported on the
first report, so ``import kinkmap`` does not load it.
"""

from __future__ import annotations

from collections.abc import Callable

from .checks import KinkmapTypeError, callback

__all__ = ["TqdmBar", "progress_callback", "close_progress"]


class TqdmBar:
    """``progress=True``: a ``tqdm.auto`` bar of points, called as ``bar(done, total, what)``.

    The bar is made on the first call; a call whose `done` goes back or whose `total`
    changes (the next method of a sweep, a resumed checkpoint) starts it again, so its
    rate and time left are those of the phase being run. `what` (a method's name, a
    message such as "computed chunk 3 (4/9 chunks done)") is shown after the numbers.
    After :meth:`close` a further call starts a new bar.

    Parameters
    ----------
    **options
        Passed on to ``tqdm.auto.tqdm`` (``desc``, ``leave``, ``file``, ``disable``, ...).
    """

    def __init__(self, **options):
        self.options = {"unit": " points", **options}
        self._bar = None

    def __call__(self, done, total, what=None, *_ignored) -> None:
        bar = self._bar
        if bar is None:
            from tqdm.auto import tqdm  # lazily: `import kinkmap` stays light

            # "1.23M points" for big sweeps; whole numbers ("42/42", not "42.0") for small
            options = {"unit_scale": total >= 10_000, **self.options}
            bar = self._bar = tqdm(total=total, **options)
        elif done < bar.n or total != bar.total:
            bar.reset(total=total)
        if what is not None:
            bar.set_postfix_str(str(what), refresh=False)
        bar.update(done - bar.n)

    def close(self) -> None:
        """End the bar (its last state stays shown); nothing if it was never drawn."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def progress_callback(parameter: str, progress) -> Callable | None:
    """The callable a ``progress=`` argument stands for.

    Parameters
    ----------
    parameter : str
        The parameter's name, for the message.
    progress : callable, bool or None
        A callable ``progress(done, total, what)``: itself. True: a new :class:`TqdmBar`
        (close it with :func:`close_progress`). None or False: None.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        For anything else.
    """
    if progress is True:
        return TqdmBar()
    if progress is None or progress is False:
        return None
    try:
        return callback(parameter, progress)
    except KinkmapTypeError as exc:   # the type rule's own words, and what True does
        raise KinkmapTypeError(f"{exc}; True draws a tqdm bar") from None


def close_progress(report) -> None:
    """Close `report` if it is a :class:`TqdmBar` (what ``progress=True`` made); a
    callable of the user's is left alone."""
    if isinstance(report, TqdmBar):
        report.close()
