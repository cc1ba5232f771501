"""Figures of a run file: growth curves (the paper's Fig. 1) and density maps."""

from __future__ import annotations

import numpy as np


def plot_run(run: dict, path, n_maps: int = 4) -> str:
    """Draw √KE and the mode amplitude against t (log axis) and density maps at a few times;
    with a short-range force, also the paper's Fig. 3 panel √(KE + ΔPE_sr), ΔPE_sr the change of
    the pair potential energy since t = 0.

    Args:
        run: ``jaxpic.io.read_run`` output.
        path: PNG file to write.
        n_maps: number of density snapshots to show (evenly spread over the saved ones).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d, attrs = run["diagnostics"], run["attrs"]
    snaps = run["snapshots"]
    picks = [snaps[i] for i in np.unique(np.linspace(0, len(snaps) - 1, n_maps).round().astype(int))]
    sr_panel = "short_range_energy" in d
    lead = [2.4, 2.4] if sr_panel else [2.4]
    fig = plt.figure(figsize=(4.2 * (len(picks) + 1.4 + 1.4 * sr_panel), 4.6), constrained_layout=True)
    gs = fig.add_gridspec(1, len(picks) + len(lead) + 1, width_ratios=lead + [1.0] * len(picks) + [0.06])
    ax = fig.add_subplot(gs[0, 0])
    t = d["t"]
    ske = np.sqrt(d["kinetic_energy"])
    ax.semilogy(t, ske, "k-", label=r"$\sqrt{KE}$")
    has_mode = "mode_amplitude" in d and d["mode_amplitude"][0] > 0  # a wave seeds no v_y mode
    if has_mode:
        amp = d["mode_amplitude"] * ske[0] / d["mode_amplitude"][0]
        ax.semilogy(t, amp, "C0-", lw=1, label=r"mode amplitude (scaled to $\sqrt{KE_0}$)")
    if "growth_rate" in attrs and "t_window" in attrs:
        t0, t1 = attrs["t_window"]
        sel = (t >= t0) & (t <= t1)
        if np.any(sel) and has_mode:
            ref = amp[sel][-1]
            for rate, style, label in (
                (attrs["growth_rate"], "C3--", f"fit γ = {attrs['growth_rate']:.4f}"),
                (attrs.get("growth_rate_theory", np.nan), "C2:", f"theory γ = {attrs.get('growth_rate_theory', np.nan):.4f}"),
            ):
                if np.isfinite(rate):
                    ax.semilogy(t[sel], ref * np.exp(rate * (t[sel] - t[sel][-1])), style, lw=2, label=label)
            ax.axvspan(t0, t1, color="0.9", zorder=-1)
    ax.set_xlabel(r"$t$ [$\Delta/c_s$]")
    ax.set_ylabel(r"$\sqrt{KE}$")
    ax.set_title(f"{attrs.get('scene', '')}: growth (paper Fig. 1)")
    ax.legend(fontsize=8, loc="lower right")
    if sr_panel:
        a3 = fig.add_subplot(gs[0, 1])
        e = d["kinetic_energy"] + d["short_range_energy"] - d["short_range_energy"][0]
        a3.semilogy(t, np.sqrt(np.maximum(e, 1e-300)), "C1-", label=r"$\sqrt{KE + \Delta PE_{sr}}$")
        a3.semilogy(t, ske, "k-", lw=0.8, label=r"$\sqrt{KE}$")
        a3.set_xlabel(r"$t$ [$\Delta/c_s$]")
        a3.set_title("kinetic + pair potential energy (paper Fig. 3)")
        a3.legend(fontsize=8, loc="lower right")
    vmax = max(float(np.max(s["density"])) for s in picks)
    for i, s in enumerate(picks):
        a = fig.add_subplot(gs[0, i + len(lead)])
        im = a.imshow(s["density"].T, origin="lower", cmap="viridis", vmin=0, vmax=vmax,
                      extent=(0, s["density"].shape[0], 0, s["density"].shape[1] - 1), aspect="equal")
        a.set_title(f"ρ at t = {s['t']:.0f}")
        a.set_xlabel("x")
        if i == 0:
            a.set_ylabel("y")
        else:
            a.set_yticklabels([])
    fig.colorbar(im, cax=fig.add_subplot(gs[0, -1]), label="particles per cell")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
