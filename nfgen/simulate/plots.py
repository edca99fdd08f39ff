"""The figures of a simulation (matplotlib, Agg backend, PNG bytes):

- ``image_<law>.png``: the features' image-plane traces of the kept trials, with the image box
  (the FOV edge), the collar boundary and, where the image of the features is 2-D as for the
  pointer (Figure 8), the level sets of the NF over the image at the goal's angle;
- ``time_<law>.png``: against time, the pixel error, phi (and eta on a second-order plant) and
  the visibility margin;
- ``summary.png``: the outcomes per controller and the path-length ratios (Tables 1 and 2).
"""

from __future__ import annotations

import io

import numpy as np

COLOURS = {"success": "tab:green", "visibility_lost": "tab:red", "stalled": "tab:orange", "timeout": "tab:gray", "diverged": "tab:purple"}


def _figure(*args, **kw):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.subplots(*args, **kw)


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _box(ax, lo, hi, **kw):
    ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], **kw)


def image_panel(ax, problem, traces, title: str, level_sets: bool = True) -> None:
    """One controller's feature traces in the image plane."""
    t = problem.truth
    if t.kind == "se2":
        for tr in traces:
            y = np.array(tr["y"])
            for i in range(y.shape[1]):
                ax.plot(tr["t"], y[:, i], lw=1)
        ax.axhline(t.y_min[0], color="k", lw=1)
        ax.axhline(t.y_max[0], color="k", lw=1)
        for yg in problem.y_goal:
            ax.axhline(yg, color="k", ls=":", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("image coordinate")
        ax.set_title(title)
        return
    lo, hi = t.y_min, t.y_max
    if t.feature_kind == "pointer" and level_sets and hasattr(problem.batch, "image_to_model"):
        u, v = np.meshgrid(np.linspace(lo[0], hi[0], 160), np.linspace(lo[1], hi[1], 160))
        y = np.stack([u.ravel(), v.ravel(), np.full(u.size, problem.y_goal[2])], 1)
        z = problem.batch.image_to_model(y)
        phi = problem.batch.model_nf(np.nan_to_num(z, nan=0.0))
        phi[~np.all(np.isfinite(z), 1)] = np.nan
        ax.contour(u, v, phi.reshape(u.shape), levels=np.linspace(0.05, 0.95, 10), cmap="Blues", linewidths=0.7)
    _box(ax, lo, hi, color="k", lw=1.2, label="FOV edge")
    if t.collars is not None and t.feature_kind == "pointer":
        rho = np.array(t.collars, dtype=float)
        _box(ax, lo + rho, hi - rho, color="k", ls="--", lw=0.8, label="collar")
    for tr in traces:
        y = np.array(tr["y"])
        pts = y[:, :2] if t.feature_kind == "pointer" else y
        for i in range(0, pts.shape[1], 2):
            line, = ax.plot(pts[:, i], pts[:, i + 1], lw=1)
            ax.plot(pts[0, i], pts[0, i + 1], "o", ms=3, color=line.get_color())
            ax.plot(pts[-1, i], pts[-1, i + 1], "x", ms=4, color=line.get_color())
    g = problem.y_goal[:2] if t.feature_kind == "pointer" else problem.y_goal
    ax.plot(g[0::2], g[1::2], "k*", ms=7, label="goal")
    pad = 0.15 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(hi[1] + pad[1], lo[1] - pad[1])          # image rows grow downwards
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_title(title)


def image_figure(problem, law: str, traces) -> bytes:
    fig, ax = _figure(figsize=(6, 5))
    image_panel(ax, problem, traces, f"{problem.name}: {law}, image plane")
    if problem.truth.kind != "se2" and ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return _png(fig)


def time_figure(problem, law: str, traces, plant: str) -> bytes:
    second_order = plant == "second"
    rows = 4 if second_order else 3
    fig, axes = _figure(rows, 1, figsize=(6.5, 2.1 * rows), sharex=True)
    for tr in traces:
        t = np.array(tr["t"])
        q = np.array(tr["q"])
        axes[0].semilogy(t, np.maximum(np.array(tr["error"]), 1e-6))
        phi = problem.batch.nf(q)
        axes[1].plot(t, phi)
        if second_order and tr["qdot"]:
            eta = problem.batch.energy(q, np.array(tr["qdot"]))
            axes[2].plot(t, eta)
        axes[-1].plot(t, tr["fov"])
    axes[0].set_ylabel("pixel error")
    axes[1].set_ylabel("phi")
    if second_order:
        axes[2].axhline(problem.Kp, color="k", ls="--", lw=0.8)
        axes[2].set_ylabel("eta (E: < Kp)")
    axes[-1].axhline(0.0, color="r", lw=0.8)
    axes[-1].set_ylabel("FOV margin")
    axes[-1].set_xlabel("iteration" if plant == "position" else "t [s]")
    axes[0].set_title(f"{problem.name}: {law}")
    fig.tight_layout()
    return _png(fig)


def summary_figure(report: dict) -> bytes:
    laws = list(report["controllers"])
    fig, axes = _figure(1, 3, figsize=(12, 3.6))
    bottom = np.zeros(len(laws))
    for outcome, colour in COLOURS.items():
        key = "succeeded" if outcome == "success" else outcome
        vals = np.array([report["controllers"][k][key] for k in laws], dtype=float)
        axes[0].bar(laws, vals, bottom=bottom, color=colour, label=outcome)
        bottom += vals
    axes[0].set_ylabel("trials")
    axes[0].set_title(f"{report['spec']}, {report['plant']} order: outcomes" if report["plant"] != "position"
                      else f"{report['spec']}, position command: outcomes")
    axes[0].legend(fontsize=7)
    for ax, space in zip(axes[1:], ("joint", "pixel")):
        for law in laws:
            r = [t["path_ratio"][space] for t in report["controllers"][law]["per_trial"]
                 if t["outcome"] == "success" and t["path_ratio"][space] is not None]
            if r:
                ax.hist(np.clip(r, 1, 5), bins=np.linspace(1, 5, 33), alpha=0.5, label=law)
        ax.set_xlabel(f"{space}-space path / straight line (successes)")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "no successful trial", ha="center", va="center", transform=ax.transAxes)
    fig.tight_layout()
    return _png(fig)


def figures(problem, report: dict, traces: dict) -> dict[str, bytes]:
    out = {"summary.png": summary_figure(report)}
    for law, kept in traces.items():
        if kept:
            slug = law.replace("-", "")
            out[f"image_{slug}.png"] = image_figure(problem, law, kept)
            out[f"time_{slug}.png"] = time_figure(problem, law, kept, report["plant"])
    return out
