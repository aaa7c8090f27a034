"""The evaluation's figures, drawn with matplotlib's Agg backend (no display needed).

``fig9``: random, ordered and interests; ``fig10``: interests, own knowledge and others'
knowledge (and own knowledge by the paper's rule); both as the paper draws them:
ContentGain (% of the relevant content, in the paper's metric: the content on the
participants' interests that the robots know) against the share of the content provided
(% of what is provided by the end of the tour).
``fig_tradeoff``: coverage against transfers per participant as the transfer cost varies;
``fig_fairness``: coverage of the least-served participant per strategy and team size.
"""
from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

from mrtm.collab.matching import STRATEGIES, strategy  # noqa: E402

log = logging.getLogger(__name__)

__all__ = ["curve_figure", "fig9", "fig10", "tradeoff_figure", "fairness_figure"]

_BASELINE_LABELS = {"random": "Random", "ordered": "Ordered"}


def label(name: str) -> str:
    """A baseline's or a registered strategy's label (its name otherwise)."""
    if name in STRATEGIES:
        return strategy(name).label
    return _BASELINE_LABELS.get(name, name)


STYLES = {"random": ("tab:gray", "--"), "ordered": ("tab:blue", "-"),
          "interests": ("tab:green", "-"), "own_knowledge": ("tab:orange", "-"),
          "others_knowledge": ("tab:red", ":"), "own_knowledge_paper": ("tab:orange", "--")}


#: The bounds' labels (mrtm.evaluation.bound's models), as the figures draw them.
BOUND_LABELS = {"moves": "best possible, moving at will", "fixed": "best with groups "
                "chosen at the start", "given": "best with the groups as they come"}


def curve_figure(strategies: dict, names: tuple[str, ...], path: str | Path,
                 title: str, bounds: dict[str, float] | None = None) -> Path:
    """Curves of ``names`` from results.json's ``strategies`` into ``path`` (PNG), and
    ``bounds`` (model -> coverage) as level lines: what a curve could end at, at most."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2), dpi=120)
    for i, (model, value) in enumerate((bounds or {}).items()):
        ax.axhline(100 * value, color="black", linewidth=0.8, alpha=0.7,
                   linestyle=("-", "--", ":")[i % 3],
                   label=f"{BOUND_LABELS.get(model, model)} ({100 * value:.1f}%)")
    for name in names:
        if name not in strategies:
            continue
        xs = [100 * x for x, _ in strategies[name]["curve"]]
        ys = [100 * y for _, y in strategies[name]["curve"]]
        color, style = STYLES.get(name, (None, "-"))
        ax.plot(xs, ys, style, color=color, marker="o", markersize=3,
                label=f"{label(name)} ({100 * strategies[name]['coverage']:.1f}%)")
    ax.set_xlabel("Provided content (% of the content provided by the end of the tour)")
    ax.set_ylabel("ContentGain (% of relevant content the robots know)")
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 102)             # a bound at 100% stays in sight above the frame's edge
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def _pick(bounds: dict[str, float] | None, models: tuple[str, ...]) -> dict[str, float]:
    return {m: bounds[m] for m in models if bounds and m in bounds}


def fig9(strategies: dict, path: str | Path, bounds: dict[str, float] | None = None) -> Path:
    """Fig. 9: random against ordered, and a one-off exchange by interests; with the
    bounds of their groups (given, chosen at the start) and of moving at will."""
    return curve_figure(strategies, ("random", "ordered", "interests"), path,
                        "Fig. 9: random, ordered and exchange by interests",
                        _pick(bounds, ("moves", "fixed", "given")))


def fig10(strategies: dict, path: str | Path, bounds: dict[str, float] | None = None
          ) -> Path:
    """Fig. 10: the three exchange strategies, and own knowledge by the paper's rule;
    with the bound of moving at will and that of a one-off exchange."""
    return curve_figure(strategies, ("interests", "own_knowledge", "others_knowledge",
                                     "own_knowledge_paper"), path,
                        "Fig. 10: exchange by interests, own and others' knowledge",
                        _pick(bounds, ("moves", "fixed")))


def tradeoff_figure(points: dict[str, list[dict]], path: str | Path) -> Path:
    """Coverage (%) against transfers per participant, one line per strategy; each
    point is a transfer cost, annotated."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2), dpi=120)
    for name, rows in points.items():
        xs = [r["transfers_per_participant"] for r in rows]
        ys = [100 * r["coverage"] for r in rows]
        color, _ = STYLES.get(name, (None, "-"))
        ax.plot(xs, ys, "-o", color=color, markersize=4, label=label(name))
        for r, x, y in zip(rows, xs, ys):
            ax.annotate(f"{r['transfer_cost']:g}", (x, y), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))
    ax.set_xlabel("Transfers per participant")
    ax.set_ylabel("Coverage (% of the relevant content)")
    ax.grid(True, alpha=0.3)
    ax.set_title("Coverage against transfers as the transfer cost varies (labels: cost)",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def fairness_figure(rows: dict[str, dict[int, dict]], path: str | Path) -> Path:
    """Least-served participant's coverage (solid) and mean coverage (dotted) against the
    number of robots, one colour per strategy."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2), dpi=120)
    for name, by_robots in rows.items():
        ns = sorted(by_robots)
        color, _ = STYLES.get(name, (None, "-"))
        ax.plot(ns, [100 * by_robots[n]["least_served_coverage"] for n in ns], "-o",
                color=color, markersize=4, label=f"{label(name)}: least served")
        ax.plot(ns, [100 * by_robots[n]["coverage"] for n in ns], ":", color=color,
                label=f"{label(name)}: all")
    ax.set_xlabel("Robots")
    ax.set_ylabel("Coverage (% of the relevant content)")
    ax.set_ylim(0, 100)
    ax.grid(True, alpha=0.3)
    ax.set_title("Fairness: coverage of the least-served participant", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
