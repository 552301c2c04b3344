"""The paper's figures (Zou, Li, Hu 2012) from the service's replies, with matplotlib.

Each helper draws one figure on a matplotlib Figure with the Agg canvas (no
display, no pyplot state; safe in threads and scripts), writes it to `path`
(the format follows the extension: .png, .svg, .pdf) and returns the path as
a str. A reply that lacks the data raises ValueError saying which call gives it.

  plot_drive_cycle(evaluation, path)        Fig. 4: the cycle's speed over time
  plot_effects_pareto(study, path)          Fig. 5: Pareto chart of the standardized effects
  plot_fuel_map(evaluations, path, x, y)    Figs. 6/7: L/100 km over two variables
  plot_operating_points(evaluation, path)   Figs. 8/9: engine operating points (speed x torque)
  plot_gear_shifts(evaluation, path)        Figs. 10/11: gear (and speed) over time
  plot_cost_front(study, path)              the fuel vs retail cost Pareto front

`evaluation` is a DesignEvaluation from Client.evaluate(..., include_trajectory=True)
(its trajectory is the first cycle's); `study` a finished Study from Client.get
(or its StudyResult); `evaluations` a DataFrame of Evaluations.to_pandas(), an
Evaluations listing, or a finished Study (its result's evaluated points).
"""

from __future__ import annotations

import math
import os
from typing import Optional, Union

from hevsize.client import DESIGN_VARIABLES, evaluation_row
from hevsize.v1 import sizing_service_pb2 as pb

# A file path (str or os.PathLike) the figure is written to.
PathLike = Union[str, "os.PathLike[str]"]

_RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
_KMH_PER_MPS = 3.6


def _figure(width=7.0, height=4.5):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path):
    path = os.fspath(path)
    fig.tight_layout()
    fig.savefig(path)
    return path


def _trajectory(evaluation, figure):
    if not isinstance(evaluation, pb.DesignEvaluation):
        raise TypeError("%s: expected a hevsize.v1.DesignEvaluation, got %s" % (figure, type(evaluation).__name__))
    if len(evaluation.trajectory) == 0:
        if evaluation.status != pb.EVALUATION_STATUS_OPTIMAL:
            raise ValueError("%s: the evaluation is %s (%s): only a feasible design has a trajectory"
                             % (figure, pb.EvaluationStatus.Name(evaluation.status),
                                evaluation.violations or evaluation.message))
        raise ValueError("%s: the evaluation has no trajectory (Client.evaluate(..., include_trajectory=True))"
                         % figure)
    return evaluation.trajectory


def _cycle_name(evaluation):
    return evaluation.cycles[0].cycle if len(evaluation.cycles) else "cycle"


def _result(study, figure):
    if isinstance(study, pb.Study):
        if not study.HasField("result"):
            raise ValueError("%s: the study %s has no result (a finished study from Client.get)" % (figure, study.id))
        return study.result
    if isinstance(study, pb.StudyResult):
        return study
    raise TypeError("%s: expected a hevsize.v1.Study or StudyResult, got %s" % (figure, type(study).__name__))


def plot_drive_cycle(evaluation: pb.DesignEvaluation, path: PathLike, title: Optional[str] = None) -> str:
    """Fig. 4: the drive cycle's speed [km/h] over time [s], from a trajectory."""
    points = _trajectory(evaluation, "plot_drive_cycle")
    fig = _figure(8.0, 3.5)
    ax = fig.add_subplot()
    ax.plot([p.time_s for p in points], [p.speed_mps * _KMH_PER_MPS for p in points], lw=0.8, color="tab:blue")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed [km/h]")
    ax.set_xlim(points[0].time_s, points[-1].time_s)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.set_title(title or "Drive cycle %s" % _cycle_name(evaluation))
    return _save(fig, path)


def plot_effects_pareto(study: Union[pb.Study, pb.StudyResult], path: PathLike, title: Optional[str] = None) -> str:
    """Fig. 5: the response surface's terms by |coefficient|, their share of the
    sum of |b| [%] as bars (blue: raises L/100 km, red: lowers it) and the
    cumulative share as a line. From StudyResult.response_surface.pareto."""
    result = _result(study, "plot_effects_pareto")
    if not result.HasField("response_surface") or len(result.response_surface.pareto) == 0:
        why = result.response_surface_message or "no response surface"
        raise ValueError("plot_effects_pareto: the study has no response surface (%s)" % why)
    rs = result.response_surface
    terms = list(rs.pareto)
    names = [t.name for t in terms]
    shares = [t.effect_percent for t in terms]
    cumulative, total = [], 0.0
    for s in shares:
        total += s
        cumulative.append(total)
    fig = _figure(7.0, max(3.0, 0.3 * len(terms) + 1.5))
    ax = fig.add_subplot()
    y = list(range(len(terms)))
    ax.barh(y, shares, color=["tab:blue" if t.coefficient >= 0 else "tab:red" for t in terms])
    ax.plot(cumulative, y, "k.-", lw=0.8, label="cumulative")
    ax.set_yticks(y)
    ax.set_yticklabels(names)
    ax.invert_yaxis()
    ax.set_xlabel("share of the standardized effects [%]")
    ax.set_xlim(0, 100)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(loc="center right")
    model = pb.ResponseSurface.Model.Name(rs.model).replace("MODEL_", "").lower()
    ax.set_title(title or "Pareto of standardized effects (%s, R\u00b2 = %.3f)" % (model, rs.r_squared))
    return _save(fig, path)


def _frame(evaluations, figure):
    """A DataFrame with the design variables, l_per_100km and status."""
    import pandas as pd

    if isinstance(evaluations, pd.DataFrame):
        return evaluations
    if isinstance(evaluations, (pb.Study, pb.StudyResult)):
        result = _result(evaluations, figure)
        rows = []
        for p in result.evaluations:
            row = {v: getattr(p.design, v) for v in DESIGN_VARIABLES}
            row["status"] = pb.EvaluationStatus.Name(p.status)
            row["l_per_100km"] = p.l_per_100km if p.feasible else float("nan")
            rows.append(row)
        return pd.DataFrame.from_records(rows, columns=list(DESIGN_VARIABLES) + ["status", "l_per_100km"])
    if hasattr(evaluations, "to_pandas"):
        return evaluations.to_pandas()
    return pd.DataFrame.from_records([evaluation_row(e) for e in evaluations])


def plot_fuel_map(evaluations, path: PathLike, x: str = "motorp", y: str = "vdscale",
                  title: Optional[str] = None) -> str:
    """Figs. 6/7: L/100 km over two columns (x, y; default motor power x engine
    size, Fig. 6; x="i0", y="doh" is Fig. 7), one marker per evaluated design
    coloured by fuel, filled contours of a triangulation under them when
    three or more feasible designs span an area; infeasible designs as grey x."""
    df = _frame(evaluations, "plot_fuel_map")
    for c in (x, y, "l_per_100km"):
        if c not in df.columns:
            raise ValueError("plot_fuel_map: no column %r (columns: %s)" % (c, ", ".join(map(str, df.columns))))
    if len(df) == 0:
        raise ValueError("plot_fuel_map: no evaluations")
    feasible = df[df["l_per_100km"].notna()]
    infeasible = df[df["l_per_100km"].isna()]
    fig = _figure(6.5, 5.0)
    ax = fig.add_subplot()
    if len(feasible) >= 3:
        try:
            import matplotlib.tri as mtri

            tri = mtri.Triangulation(feasible[x].to_numpy(float), feasible[y].to_numpy(float))
            ax.tricontourf(tri, feasible["l_per_100km"].to_numpy(float), levels=12, cmap="viridis", alpha=0.45)
        except (ValueError, RuntimeError):
            pass  # collinear or repeated points: no area to contour
    if len(feasible):
        sc = ax.scatter(feasible[x], feasible[y], c=feasible["l_per_100km"], cmap="viridis", edgecolors="k",
                        linewidths=0.4, s=30, zorder=3)
        fig.colorbar(sc, ax=ax, label="fuel [L/100 km]")
        best = feasible["l_per_100km"].idxmin()
        ax.plot(feasible.loc[best, x], feasible.loc[best, y], "r*", ms=14, zorder=4, label="best")
    if len(infeasible):
        ax.scatter(infeasible[x], infeasible[y], marker="x", color="0.5", s=25, zorder=3, label="infeasible")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.grid(alpha=0.3)
    if len(feasible) or len(infeasible):
        ax.legend(loc="best", fontsize="small")
    ax.set_title(title or "Fuel over %s \u00d7 %s (%d designs, %d feasible)" % (x, y, len(df), len(feasible)))
    return _save(fig, path)


def plot_operating_points(evaluation: pb.DesignEvaluation, path: PathLike, title: Optional[str] = None) -> str:
    """Figs. 8/9: the engine's operating points, speed [rpm] x torque [N m],
    coloured by fuel rate [g/s]; stages with the engine off (no fuel, no
    torque) are left out."""
    points = [p for p in _trajectory(evaluation, "plot_operating_points")
              if p.fuel_rate_g_s > 0 or p.engine_torque_nm != 0]
    if not points:
        raise ValueError("plot_operating_points: the engine never runs on this trajectory")
    fig = _figure(6.5, 5.0)
    ax = fig.add_subplot()
    sc = ax.scatter([p.engine_speed_rad_s * _RPM_PER_RAD_S for p in points], [p.engine_torque_nm for p in points],
                    c=[p.fuel_rate_g_s for p in points], cmap="plasma", s=10, alpha=0.7)
    fig.colorbar(sc, ax=ax, label="fuel rate [g/s]")
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("engine torque [N m]")
    ax.grid(alpha=0.3)
    ax.set_title(title or "Engine operating points, %s (%d stages)" % (_cycle_name(evaluation), len(points)))
    return _save(fig, path)


def plot_gear_shifts(evaluation: pb.DesignEvaluation, path: PathLike, title: Optional[str] = None) -> str:
    """Figs. 10/11: the gear over time (steps) with the speed [km/h] on a second axis."""
    points = _trajectory(evaluation, "plot_gear_shifts")
    t = [p.time_s for p in points]
    fig = _figure(8.0, 3.8)
    ax = fig.add_subplot()
    ax.step(t, [p.gear for p in points], where="post", color="tab:green", lw=0.9, label="gear")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("gear")
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3)
    speed = ax.twinx()
    speed.plot(t, [p.speed_mps * _KMH_PER_MPS for p in points], color="0.6", lw=0.6)
    speed.set_ylabel("speed [km/h]", color="0.4")
    shifts = sum(1 for a, b in zip(points, points[1:]) if a.gear != b.gear)
    ax.set_title(title or "Gear over time, %s (%d shifts)" % (_cycle_name(evaluation), shifts))
    return _save(fig, path)


def plot_cost_front(study: Union[pb.Study, pb.StudyResult], path: PathLike, title: Optional[str] = None) -> str:
    """The fuel [L/100 km] vs retail cost [$] front of a STUDY_KIND_PARETO study
    (StudyResult.pareto.front), its TCO optimum starred, with the sweep's
    other points (dominated) as grey circles and the front's gaps
    (StudyResult.pareto.gaps: stalled or infeasible epsilon runs) shaded."""
    result = _result(study, "plot_cost_front")
    front = result.pareto
    if not result.HasField("pareto") or len(front.front) == 0:
        why = front.message if result.HasField("pareto") else "not a STUDY_KIND_PARETO study"
        raise ValueError("plot_cost_front: the study has no fuel-cost front (%s)" % (why or "empty front"))
    fig = _figure(6.5, 4.8)
    ax = fig.add_subplot()
    on_front = {(p.retail_cost_usd, p.l_per_100km) for p in front.front}
    others = [p for p in front.sweep if p.feasible and (p.retail_cost_usd, p.l_per_100km) not in on_front]
    if others:
        ax.scatter([p.retail_cost_usd for p in others], [p.l_per_100km for p in others], facecolors="none",
                   edgecolors="0.6", s=30, label="sweep (dominated)")
    ax.plot([p.retail_cost_usd for p in front.front], [p.l_per_100km for p in front.front], "o-", color="tab:blue",
            ms=5, label="front")
    for k, g in enumerate(front.gaps):  # cost stretches no epsilon run explored (stalled or infeasible)
        ax.axvspan(g.from_usd, g.to_usd, color="tab:red", alpha=0.1, lw=0,
                   label="not explored (stalled / infeasible runs)" if k == 0 else None)
    tco = [p for p in front.front if p.tco_optimal]
    if tco:
        ax.plot([tco[0].retail_cost_usd], [tco[0].l_per_100km], "r*", ms=15,
                label="least TCO (%.0f $)" % tco[0].tco_usd)
    ax.set_xlabel("retail component cost [$]")
    ax.set_ylabel("fuel [L/100 km]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(title or "Fuel vs cost front (%d points)" % len(front.front))
    return _save(fig, path)
