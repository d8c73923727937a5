"""Figures of one point's orbit: kappa(s) by each method and its 3-D centreline
(:func:`orbit_figure`), and the seed's Figures 1 and 2 (:func:`seed_figure1`,
:func:`seed_figure2`) from the data :mod:`kinkmap.seed` builds."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .. import checks, variables
from ..solvers import METHODS
from .arguments import check_arguments
from .curves import (MIN_SAMPLES_PER_PERIOD, draw_sampled, grouped_notes, period_of,
                     sampling_of, stops_early, trajectory_period)
from .honest import refuse_panel
from .labels import axis_label, length_note, params_text
from .style import method_label, method_style


@checks.checked
def seed_figure1(ds: xr.Dataset) -> Figure:
    """The seed's Figure 1: kappa(s) by EBM and RK4 with the exact solution, and errors.

    Parameters
    ----------
    ds : xarray.Dataset
        ``kappa_exact`` and any of ``kappa_rk4``, ``kappa_ebm`` over ``s`` (see
        :func:`kinkmap.seed.seed_figure1_data`).

    Returns
    -------
    matplotlib.figure.Figure
        Top: kappa(s) of each method. Bottom: ``|kappa_method - kappa_exact|`` on a log
        axis.
    """
    check_arguments(ds)
    if "kappa_exact" not in ds:
        raise ValueError("seed_figure1 needs kappa_exact (the reference) in the Dataset")
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    s = ds["s"].values
    ref = ds["kappa_exact"].values
    samplings, notes = {}, []
    for m, method in METHODS.items():
        var = variables.variable_name("kappa", m, single=False)
        if var in ds:
            opts = method.options_from_attrs(ds.attrs)
            samplings[m] = sampling_of(s, period_of(ds.attrs, m, opts))
            note = draw_sampled(top, s, ds[var].values, samplings[m], label=method_label(m),
                                style=method_style(m), name=m)
            if note:
                notes.append(note)
    top.set_ylabel(variables.label("kappa"))
    top.axhline(0.0, color="0.75", linewidth=0.6, zorder=0)
    top.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=3, frameon=False,
               fontsize="small")
    fig.suptitle(f"Seed Figure 1: EBM and RK4 against the exact solution\n"
                 f"{params_text(ds.attrs, ('sigma1', 'r', 'J', 'c', 'D'))}, "
                 f"{length_note(ds.attrs, ds.attrs.get('r'))}"
                 + "".join(f"\n{n}" for n in grouped_notes(notes)))
    for m, method in METHODS.items():
        var = variables.variable_name("kappa", m, single=False)
        if method.is_reference or var not in ds:
            continue
        diff = np.abs(ds[var].values - ref)
        diff[~(diff > 0)] = np.nan
        style = method_style(m)
        style["linestyle"] = "-"
        label = method_label(m)
        recorded = method.options_from_attrs(ds.attrs)
        for key, value in recorded.items():          # the numeric options the data record
            if method.options[key].type is float:
                label += f", {key} = {value:g}"
        draw_sampled(bottom, s, diff, samplings[m], label=label, style=style)
    bottom.set_yscale("log")
    bottom.set_xlabel(axis_label("s"))
    bottom.set_ylabel(rf"$|\kappa - \kappa_\mathrm{{exact}}|$ ({variables.get('kappa').units})")
    bottom.legend(loc="lower right", fontsize="small", framealpha=0.9)
    bottom.grid(True, which="major", color="0.9", linewidth=0.6)
    bottom.set_xlim(s[0], s[-1])
    return fig


def _centerline_axes(ax, ds: xr.Dataset, title: str):
    pos = ds["position"].values
    ok = np.all(np.isfinite(pos), axis=1)
    pos = pos[ok]
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color="#2166ac", linewidth=2.0)
    ax.scatter(*pos[0], color="black", s=18, depthshade=False, label="s = 0")
    ax.scatter(*pos[-1], color="#b2182b", s=18, depthshade=False,
               label=f"s = {float(ds['s'].values[ok][-1]):.3g}")
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.05 or 1.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.85)
    ax.set_xlabel("x (l)")
    ax.set_ylabel("y (l)")
    ax.set_zlabel("z (l)")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize="small")
    ax.set_title(title, fontsize="medium")
    ax.legend(loc="upper left", fontsize="small", frameon=False)


def _centreline_refusal(ds: xr.Dataset, period: float | None) -> str | None:
    """Why a centreline is not drawn (None if its samples resolve every period)."""
    smp = sampling_of(ds["s"].values, period)
    if smp.mode == "curve":
        return None
    if smp.mode == "envelope":
        return ("centreline not drawn: kappa(s) was sampled in separate windows, and the "
                "Frenet-Serret integration needs one continuous run (see "
                "kinkmap.plot.orbit_samples)")
    return (f"centreline not drawn: kappa(s) was sampled at {smp.per_period:.2g} points "
            f"per period ({period:.4g} l), and the Frenet-Serret integration needs >= "
            f"{MIN_SAMPLES_PER_PERIOD} (see kinkmap.plot.orbit_samples)")


@checks.checked
def seed_figure2(datasets: Sequence[xr.Dataset]) -> Figure:
    """The seed's Figure 2: the rod's 3-D centreline for each D, equal aspect.

    Parameters
    ----------
    datasets : sequence of xarray.Dataset
        Centrelines (:meth:`kinkmap.CenterlineResult.to_dataset`) with attributes D and m
        (see :func:`kinkmap.seed.seed_figure2_data`).

    Returns
    -------
    matplotlib.figure.Figure
        One 3-D panel per Dataset, labelled (A), (B), ...
    """
    datasets = list(datasets)
    if not datasets:
        raise ValueError("seed_figure2 needs at least one centreline Dataset")
    n = len(datasets)
    fig = Figure(figsize=(5.2 * n, 5.8))
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.02, top=0.81, wspace=0.05)
    for i, ds in enumerate(datasets):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        a = ds.attrs
        tau = float(np.nanmean(ds["torsion"].values))
        label = f"({chr(ord('A') + i)}) D = {a.get('D', float('nan')):.3g}"
        refusal = _centreline_refusal(ds, period_of(a))
        if refusal is not None:
            ax.remove()
            refuse_panel(fig.add_subplot(1, n, i + 1), f"{label}\n{refusal}")
            continue
        _centerline_axes(ax, ds, f"{label}\nm = {a.get('m', float('nan')):.3g}, "
                                 rf"$\tau = m/2 + J/\kappa^2$ = {tau:.3g} 1/l")
    first = datasets[0].attrs
    common = f"{params_text(first, ('sigma1', 'r', 'J', 'c'))}, " \
        f"{length_note(first, first.get('r'))}"
    fig.suptitle(f"Seed Figure 2: rod centreline from Frenet-Serret\n{common}; "
                 "m is not given by the seed (our choice)")
    return fig


@checks.checked
def orbit_figure(trajectories: Sequence[xr.Dataset], centreline: xr.Dataset | None = None
                 ) -> Figure:
    """One point's kappa(s) by each method and, if given, its 3-D centreline.

    Parameters
    ----------
    trajectories : sequence of xarray.Dataset
        From :func:`kinkmap.trajectory` (``kappa`` over ``s``; attrs ``method``, ...).
        For a long arclength make ``s`` with :func:`orbit_samples`.
    centreline : xarray.Dataset, optional
        From :meth:`kinkmap.CenterlineResult.to_dataset`, with attribute ``m``.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Each kappa(s) is checked against its own method's period (recomputed from the
    trajectory's attributes): with at least :data:`MIN_SAMPLES_PER_PERIOD` samples per
    period it is a line; as windows of one period each (:func:`orbit_samples` for very
    long arclengths) an envelope; coarser, points. The legend says which. A centreline
    from samples too coarse for a curve is not drawn (the panel says why); one over
    less arclength than kappa(s) says how much it covers.
    """
    trajectories = list(trajectories)
    if not trajectories:
        raise ValueError("orbit_figure needs at least one trajectory")
    fig = Figure(figsize=(11.0 if centreline is not None else 7.0, 4.8), layout="constrained")
    ax = fig.add_subplot(1, 2 if centreline is not None else 1, 1)
    notes = []
    for traj in trajectories:
        m = str(traj.attrs.get("method", ""))
        note = draw_sampled(ax, traj["s"].values, traj["kappa"].values,
                            sampling_of(traj["s"].values, trajectory_period(traj)),
                            label=f"{method_label(m)}: {traj.attrs.get('regime', '')}",
                            style=method_style(m), name=m)
        if note:
            notes.append(note)
        stop = stops_early(traj)
        if stop:
            notes.append(stop)
    a = trajectories[0].attrs
    r = float(a.get("r", 1.0))
    finite = np.concatenate([t["kappa"].values[np.isfinite(t["kappa"].values)]
                             for t in trajectories])
    limits = [sign for sign in (1, -1) if np.any(sign * finite > 0.8 / r)]
    for sign in limits:
        ax.axhline(sign / r, color="#b2182b", linewidth=1.0, linestyle=":",
                   label=r"kink limit $r|\kappa| = 1$" if sign == limits[0] else None)
    ax.set_xlabel(axis_label("s"))
    ax.set_ylabel(variables.label("kappa"))
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=2, fontsize="small",
              frameon=False)
    fig.suptitle(f"Eq. 9 from rest at D: {params_text(a, ('sigma1', 'r', 'J', 'c', 'D'))}, "
                 f"{length_note(a, a.get('r'))}"
                 + "".join(f"\n{n}" for n in grouped_notes(notes)))
    if centreline is not None:
        m = centreline.attrs.get("m", float("nan"))
        period = period_of(a)
        refusal = _centreline_refusal(centreline, period)
        if refusal is not None:
            refuse_panel(fig.add_subplot(1, 2, 2), refusal)
            return fig
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        label = f"centreline ({centreline.attrs.get('method', 'exact')}), m = {m:.3g}"
        cs = np.asarray(centreline["s"].values, float)
        pos = np.asarray(centreline["position"].values, float)
        ok = np.all(np.isfinite(pos), axis=1)
        rod = float(cs[ok][-1] - cs[ok][0]) if ok.any() else 0.0
        shown = max(float(np.nanmax(t["s"].values)) for t in trajectories)
        if float(np.nanmax(cs)) < shown * (1 - 1e-9):
            label += f"\nthe first {float(np.nanmax(cs)):.4g} l of the {shown:.4g} l at left"
            if period is not None:
                label += f" ({float(np.nanmax(cs)) / period:.4g} periods)"
        if ok.sum() >= 2 and rod > 0:
            # a long coiled rod looks straight at its own scale: say how coiled it is
            reach = float(np.linalg.norm(pos[ok][-1] - pos[ok][0]))
            label += f"\nend to end {reach:.3g} l over {rod:.3g} l of rod"
        _centerline_axes(ax3, centreline, label)
    return fig
