#!/usr/bin/env python3
"""Regular fraction and jumps per run against the paper's σ_k under both readings of its
amplitude noise (issue #15): σ_k absolute (SPEC, jobs/reading-sigma-k-abs.toml) and σ_k relative
to k_max − k_min (jobs/reading-sigma-k-rel.toml), one panel per initial condition.

    python scripts/readings_figure.py results/reading-sigma-k-abs results/reading-sigma-k-rel OUT.png

Prints the table it draws (mean ± standard error over the realizations).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import polars as pl


def summary(out: str, axis: str) -> pl.DataFrame:
    t = pl.read_parquet(f"{out}/tasks.parquet")
    return (
        t.group_by([axis, "x0", "v0"])
        .agg(
            pl.col("regular_fraction").mean().alias("rf"),
            (pl.col("regular_fraction").std() / pl.len().sqrt()).alias("rf_se"),
            pl.col("jumps").cast(pl.Float64).mean().alias("jumps"),
            (pl.col("jumps").cast(pl.Float64).std() / pl.len().sqrt()).alias("jumps_se"),
            pl.len().alias("n"),
        )
        .rename({axis: "sigma_k"})
        .sort(["x0", "v0", "sigma_k"], descending=[False, True, False])
    )


def main(abs_dir: str, rel_dir: str, png: str) -> None:
    readings = [
        ("σ_k absolute (SPEC)", summary(abs_dir, "model.stiffness.sigma_k"), "tab:blue"),
        ("σ_k × (k_max − k_min)", summary(rel_dir, "model.stiffness.sigma_k_rel"), "tab:orange"),
    ]
    starts = readings[0][1].select(["x0", "v0"]).unique(maintain_order=True).rows()
    fig, axes = plt.subplots(1, len(starts), figsize=(12, 4.8), sharey=True)
    for ax, (x0, v0) in zip(axes, starts):
        jumps_ax = ax.twinx()
        for name, df, colour in readings:
            d = df.filter((pl.col("x0") == x0) & (pl.col("v0") == v0))
            print(f"[{x0:g}, {v0:g}] {name}")
            print(d.select(["sigma_k", "rf", "rf_se", "jumps", "jumps_se", "n"]))
            ax.errorbar(d["sigma_k"], d["rf"], yerr=d["rf_se"].fill_null(0), color=colour, marker="o",
                        capsize=3, label=f"regular fraction, {name}")
            jumps_ax.errorbar(d["sigma_k"], d["jumps"], yerr=d["jumps_se"].fill_null(0), color=colour,
                              marker="s", linestyle="--", capsize=3, label=f"jumps per run, {name}")
        ax.set_title(f"[x₀, v₀] = [{x0:g}, {v0:g}]")
        ax.set_xlabel("the paper's σ_k")
        ax.set_ylim(-0.05, 1.05)
        jumps_ax.set_ylim(bottom=0)
        jumps_ax.set_ylabel("jumps per run of 2000 periods (dashed)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("regular fraction (solid)")
    handles = [h for a in (axes[0], axes[0].figure.axes[-1]) for h in a.get_legend_handles_labels()[0]]
    labels = [lab for a in (axes[0], axes[0].figure.axes[-1]) for lab in a.get_legend_handles_labels()[1]]
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8)
    fig.suptitle("Amplitude noise under two readings: regular fraction and jumps against the paper's σ_k")
    fig.tight_layout(rect=(0, 0.12, 1, 0.95))
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:4])
