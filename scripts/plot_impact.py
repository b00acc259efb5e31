#!/usr/bin/python3
"""PNG plots of an impact run folder (usp impact): residual stress and
plastic strain versus depth, contact force history, and for a sweep the
restitution, print diameter and peak residual stress versus velocity.

    /usr/bin/python3 scripts/plot_impact.py RUN_FOLDER
"""
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(folder):
    path = os.path.join(folder, "impact.h5")
    with h5py.File(path, "r") as f:
        v = f["velocities_m_s"][:]
        depth = f["profiles/depth_m"][:] * 1e6
        rr = f["profiles/sigma_rr_centre_Pa"][:].reshape(len(v), -1) / 1e6
        zz = f["profiles/sigma_zz_centre_Pa"][:].reshape(len(v), -1) / 1e6
        avg = f["profiles/sigma_rr_print_average_Pa"][:].reshape(len(v), -1) / 1e6
        peeq = f["profiles/peeq_centre"][:].reshape(len(v), -1)
        hist = [(f[f"history/{i}/time_s"][:] * 1e6, f[f"history/{i}/force_N"][:],
                 f[f"history/{i}/penetration_m"][:] * 1e6) for i in range(len(v))]
        sc = {k: f["scalars/" + k][:] for k in f["scalars"].keys()}

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, vi in enumerate(v):
        c = f"C{i % 10}"
        a1.plot(depth, rr[i], c, label=f"{vi:g} m/s: $\\sigma_{{rr}}$ axis")
        if len(v) == 1:
            a1.plot(depth, avg[i], c + "--", label="$\\sigma_{rr}$ mean over print")
            a1.plot(depth, zz[i], c + ":", label="$\\sigma_{zz}$ axis")
        a2.plot(depth, peeq[i], c, label=f"{vi:g} m/s")
    a1.axhline(0, color="k", lw=0.5)
    a1.set_xlabel("depth (um)")
    a1.set_ylabel("residual stress (MPa)")
    a1.legend(fontsize=7)
    a1.set_title("residual stress under the print")
    a2.set_xlabel("depth (um)")
    a2.set_ylabel("equivalent plastic strain (-)")
    a2.set_title("plastic strain on the axis")
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "impact_profiles.png"), dpi=120)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, (t, F, d) in enumerate(hist):
        a1.plot(t, F, f"C{i % 10}", label=f"{v[i]:g} m/s")
        a2.plot(d, F, f"C{i % 10}")
    a1.set_xlabel("time (us)")
    a1.set_ylabel("contact force (N)")
    a1.legend(fontsize=7)
    a1.set_title("contact force")
    a2.set_xlabel("penetration (um)")
    a2.set_ylabel("contact force (N)")
    a2.set_title("force against penetration")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "impact_force.png"), dpi=120)
    plt.close(fig)

    if len(v) > 1:
        fig, ax = plt.subplots(1, 3, figsize=(13, 4))
        ax[0].loglog(v, sc["restitution"], "o-")
        ax[0].set_ylabel("restitution (-)")
        ax[1].plot(v, sc["print_diameter_m"] * 1e6, "o-")
        ax[1].set_ylabel("print diameter (um)")
        ax[2].plot(v, sc["peak_residual_stress_Pa"] / 1e6, "o-", label="peak")
        ax[2].set_ylabel("peak residual stress (MPa)")
        for a in ax:
            a.set_xlabel("impact velocity (m/s)")
        fig.tight_layout()
        fig.savefig(os.path.join(folder, "impact_sweep.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
