"""Figures of a run file: growth curves (the paper's Fig. 1) and density maps."""

from __future__ import annotations

import textwrap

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
    if has_mode and "twin_mode_projection" in d:  # a thermal start: its rate is the twin difference's
        diff = np.abs(d["mode_projection"] - d["twin_mode_projection"])
        amp = diff * ske[0] / diff[0]
        ax.semilogy(t, amp, "C4-", lw=1.5, label=r"$|a - a_{twin}|$, seeded less unseeded (scaled)")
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
    status = attrs.get("growth_status", "clean")
    if status != "clean":  # a rate to distrust, or none: say so on the figure
        ax.text(0.02, 0.98, "\n".join(textwrap.wrap(f"caution: {status}", 48)), transform=ax.transAxes,
                va="top", ha="left", fontsize=7, color="C3")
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


def plot_sweep(sweep_file: dict, path) -> str:
    """Draw a sweep: measured growth rate (± spread) against the first varied parameter, one
    curve per value of the others, beside the scene's linear theory; for scenes without a growth
    rate, √KE(t) of every member.

    Args:
        sweep_file: ``jaxpic.io.read_sweep`` output.
        path: PNG file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, varied = sweep_file["sweep"], sweep_file["attrs"]["varied"]
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    if "growth_rate" in s:
        x_name, others = varied[0], varied[1:]
        x = np.asarray(s[x_name], float)
        keys = [tuple(s[o][i] for o in others) for i in range(len(x))]
        for c, key in enumerate(dict.fromkeys(keys)):
            sel = np.asarray([k == key for k in keys])
            order = np.argsort(x[sel])
            label = ", ".join(f"{o} = {v:g}" for o, v in zip(others, key, strict=True))
            ax.errorbar(x[sel][order], s["growth_rate"][sel][order], yerr=s["growth_rate_spread"][sel][order],
                        fmt="o", color=f"C{c}", capsize=3, label=f"measured {label}".strip())
            ax.plot(x[sel][order], s["growth_rate_theory"][sel][order], "-", color=f"C{c}", lw=1,
                    label=f"theory {label}".strip())
        ax.set_xlabel(x_name)
        ax.set_ylabel(r"growth rate $\gamma$ [$c_s/\Delta$]")
        ax.set_title(f"{sweep_file['attrs'].get('scene', '')}: sweep against linear theory")
    else:
        for i, m in enumerate(sweep_file["members"]):
            d = m["diagnostics"]
            label = ", ".join(f"{v} = {m['settings'][v]:g}" for v in varied)
            ax.semilogy(d["t"], np.sqrt(d["kinetic_energy"]), label=label, color=f"C{i % 10}")
        ax.set_xlabel(r"$t$ [$\Delta/c_s$]")
        ax.set_ylabel(r"$\sqrt{KE}$")
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def plot_cross_fit(fit_file: dict, path) -> str:
    """Draw a virial-route fit (``jaxpic.io.write_cross_fit``): the measured σ of each run against
    its χ, with its standard error, the target and the fitted χ."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f, attrs = fit_file["fit"], fit_file["attrs"]
    (name, chi), = fit_file["params"].items()
    fitted = fit_file["fitted"][name]
    fig, ax = plt.subplots(figsize=(6.0, 4.2), constrained_layout=True)
    ax.errorbar(chi, f["sigma"], yerr=f["sigma_err"], fmt="C0o", capsize=3, label="runs (± block s.e.)")
    for i, (c, s) in enumerate(zip(chi, f["sigma"], strict=True)):
        ax.annotate(str(i), (c, s), textcoords="offset points", xytext=(5, 4), fontsize=8)
    ax.axhline(attrs["sigma_target"], color="C2", lw=1, label=f"target σ = {attrs['sigma_target']:g}")
    ax.axvline(fitted, color="C3", ls="--", lw=1, label=f"fitted {name} = {fitted:.4g}")
    ax.set_xlabel(name)
    ax.set_ylabel(r"$\sigma$ of the running interface [(particles/cell) $c_s^2 \Delta$]")
    ax.set_title(f"virial route at T = {attrs['temperature']:.3g}" + ("" if attrs["converged"] else " (not converged)"))
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def plot_fit(fit_file: dict, path) -> str:
    """Draw a fit: the loss history, and the growth rates against k — the target theory γ_σ(k)
    (and σ = 0), the start and the fitted simulation.

    Args:
        fit_file: ``jaxpic.io.read_fit`` output.
        path: PNG file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f, c, attrs = fit_file["fit"], fit_file["curves"], fit_file["attrs"]
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    a0.semilogy(f["loss"], "k.-")
    a0.set_xlabel("accepted step")
    a0.set_ylabel(r"loss  mean$_m(\gamma/\gamma_\sigma - 1)^2$")
    fitted = ", ".join(f"{n} = {v:.4g}" for n, v in fit_file["fitted"].items())
    a0.set_title(f"fit: {fitted}")
    if "k" in c:
        a1.plot(c["k"], c["gamma_sigma"], "C2-", label=f"theory, σ = {attrs['sigma_target']:g} (target)")
        a1.plot(c["k"], c["gamma_0"], "C7--", lw=1, label="theory, σ = 0")
    a1.plot(f["k"], f["gamma_start"], "C0s", mfc="none", label="simulated, start")
    a1.errorbar(f["k"], f["gamma_fitted"], yerr=f["gamma_seed_spread"], fmt="C3o", capsize=3,
                label="simulated, fitted (± seed spread)")
    a1.set_xlabel(r"$k$ [1/$\Delta$]")
    a1.set_ylabel(r"growth rate $\gamma$ [$c_s/\Delta$]")
    a1.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
