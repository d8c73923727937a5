"""The data of the seed paper's figures, computed afresh.

Figure 1 compares kappa(s) by the exact solution, RK4 and the EBM (Eq. 11) at one
oscillating point; Figure 2 draws the rod's centreline (Frenet-Serret) for two initial
curvatures. The functions return Datasets; :mod:`kinkmap.plot` draws them
(:func:`kinkmap.plot.seed_figure1`, :func:`kinkmap.plot.seed_figure2`) and
:func:`kinkmap.scene.render_scene` writes them for ``kinkmap reproduce``.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from . import checks
from .estimate import Estimate, estimate_samples
from .centerline import centerline, torsion_from_curvature
from .solvers import get_method, orbit, reference_method, trajectory

__all__ = ["DEFAULT_M", "DEFAULT_NUM", "FIGURE2_D", "seed_figure1_data", "seed_figure2_data",
           "estimate_seed_figure", "shown_length"]

DEFAULT_M = 0.2
"""Default of the seed's m = omega_3 - a/2 for Figure 2 (1/l; the seed gives none, so this
is our choice)."""

DEFAULT_NUM = 2001
"""Default samples of s of both figures."""
FIGURE2_D = (0.8, 0.5)
"""Figure 2's initial curvatures (1/l): the seed's two panels."""

_FALLBACK_LENGTH = 50.0  # arclength drawn when the orbit neither oscillates nor kinks


def shown_length(D, sigma1, *, c=0.0, J=0.0, r=1.0, periods=2.0) -> float:
    """The arclength a figure of the orbit from rest at D shows.

    Parameters
    ----------
    D, sigma1, c, J, r : float
        The point, as for :func:`kinkmap.orbit`.
    periods : float
        How many periods of an oscillating orbit to show.

    Returns
    -------
    float
        `periods` periods of the reference (exact) orbit if it oscillates, its kink
        arclength if it kinks, 50 otherwise (an equilibrium or separatrix shows no
        period); lengths in l.
    """
    ref = orbit(D, sigma1, c=c, J=J, r=r, method=reference_method().name)
    if ref.regime == "oscillation" and math.isfinite(ref.period):
        return periods * ref.period
    if ref.regime == "kink":
        return ref.s_kink
    return _FALLBACK_LENGTH


def estimate_seed_figure(figure: int, *, num=DEFAULT_NUM, D=FIGURE2_D, **_) -> Estimate:
    """What :func:`seed_figure1_data` (``figure=1``) or :func:`seed_figure2_data` (2) with
    these keyword arguments takes, with its drawing, before anything is computed.

    Parameters
    ----------
    figure : {1, 2}
    num : int
        Samples of s (per D value of Figure 2), >= 2.
    D : float or sequence of float
        Figure 2's D values (one panel each; ignored for Figure 1).
    **_
        The functions' other arguments, which do not change the size.

    Returns
    -------
    kinkmap.budget.Estimate
        :func:`kinkmap.budget.estimate_samples`; :meth:`~kinkmap.budget.Estimate.check`
        raises BudgetError if it does not fit in memory.
    """
    num = checks.count("num", num, minimum=2)
    panels = 1 if figure == 1 else int(np.atleast_1d(np.asarray(D, dtype=float)).size)
    return estimate_samples(figure, num, panels=panels)


def seed_figure1_data(*, D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0, periods=2.0,
                      num=DEFAULT_NUM, h=0.05) -> xr.Dataset:
    """kappa(s) by the exact, RK4 and EBM solvers: the data of the seed's Figure 1.

    Parameters
    ----------
    D, sigma1, c, J, r : float
        The point (default: the seed's, D = 0.8, sigma1 = 1e-5, c = 0.01, J = 0, r = 1;
        D and c in 1/l and 1/l^2, r in l).
    periods : float
        Arclength covered, in periods of the exact orbit (up to the kink if it kinks).
    num : int
        Samples of s.
    h : float
        RK4 step (l).

    Returns
    -------
    xarray.Dataset
        ``kappa_exact``, ``kappa_rk4``, ``kappa_ebm`` over ``s`` (NaN past a kink), with
        the parameters and each method's regime in the attributes.

    Raises
    ------
    kinkmap.budget.BudgetError
        (a ValueError) If `num` samples and their figure need more than half the memory
        available (:func:`estimate_seed_figure`), before anything is computed.
    """
    num = estimate_seed_figure(1, num=num).check().shape["num"]
    s_max = shown_length(D, sigma1, c=c, J=J, r=r, periods=periods)
    s = np.linspace(0.0, s_max, int(num))
    data, attrs = {}, {"D": D, "sigma1": sigma1, "c": c, "J": J, "r": r, "periods": periods,
                       **get_method("rk4").option_attrs({"h": h})}
    for method, opts in (("exact", {}), ("rk4", {"h": h}), ("ebm", {})):
        traj = trajectory(D, sigma1, c=c, J=J, r=r, method=method, s=s, **opts)
        data[f"kappa_{method}"] = ("s", traj["kappa"].values,
                                   {"long_name": f"curvature ({method})", "units": "1/l"})
        attrs[f"regime_{method}"] = traj.attrs["regime"]
    return xr.Dataset(data, coords={"s": ("s", s, {"long_name": "arclength", "units": "l"})},
                      attrs=attrs)


def seed_figure2_data(*, D=FIGURE2_D, sigma1=1e-5, c=0.01, J=0.0, r=1.0, m=DEFAULT_M,
                      periods=2.0, num=DEFAULT_NUM) -> list[xr.Dataset]:
    """The rod's centreline for each D: the data of the seed's Figure 2.

    kappa(s) from the exact solver, torsion ``tau = m/2 + J/kappa^2`` (from
    ``kappa^2 (tau - m/2) = J``, see docs/model.md; the seed gives no m, so `m` is a
    parameter, default :data:`DEFAULT_M`), centreline from :func:`kinkmap.centerline`
    (Frenet-Serret).

    Parameters
    ----------
    D : float or sequence of float
        One panel per value (1/l; default the seed's 0.8 and 0.5).
    sigma1, c, J, r : float
        Model parameters (default the seed's).
    m : float
        The seed's m = omega_3 - a/2 (1/l).
    periods : float
        Rod length in periods of kappa(s) (up to the kink if it kinks).
    num : int
        Samples along the rod.

    Returns
    -------
    list of xarray.Dataset
        :meth:`kinkmap.CenterlineResult.to_dataset` for each D, with attributes D,
        sigma1, c, J, r and m.

    Raises
    ------
    kinkmap.budget.BudgetError
        (a ValueError) If `num` samples per D value and their figure need more than half
        the memory available (:func:`estimate_seed_figure`), before anything is computed.
    """
    num = estimate_seed_figure(2, num=num, D=D).check().shape["num"]
    reference = reference_method().name
    out = []
    for d in np.atleast_1d(np.asarray(D, dtype=float)):
        d = float(d)
        s_max = shown_length(d, sigma1, c=c, J=J, r=r, periods=periods)
        s = np.linspace(0.0, s_max, int(num))
        kappa = trajectory(d, sigma1, c=c, J=J, r=r, method=reference, s=s)["kappa"].values
        ok = np.isfinite(kappa)
        s, kappa = s[ok], kappa[ok]
        tau = torsion_from_curvature(kappa, J, m)
        ds = centerline(s, kappa, tau).to_dataset()
        ds.attrs.update({"D": d, "sigma1": sigma1, "c": c, "J": J, "r": r, "m": m,
                         "periods": periods})
        out.append(ds)
    return out
