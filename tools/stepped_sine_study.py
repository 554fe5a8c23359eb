"""Stepped-sine study of the nonlinear occupant (paper Section 4): peak frequencies and a PNG.

    python tools/stepped_sine_study.py [--output DIR] [--dwell 6]

Base displacement amplitudes 3, 6, 9, 12 mm, 0.1-5 Hz in 0.1 Hz steps up then down (the paper's protocol,
with a shorter dwell than its 50 s by default), for both free-length choices of docs/model.md section 2, fixed backrest.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from seated_occupant.analysis.stepped_sine import stepped_sine
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, OccupantParameters, SeatPreload

AMPLITUDES_M = (3e-3, 6e-3, 9e-3, 12e-3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("out/stepped_sine"))
    parser.add_argument("--dwell", type=float, default=6.0, help="seconds per frequency step")
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    frequencies = np.round(np.arange(0.1, 5.001, 0.1), 3)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for col, preload in enumerate(SeatPreload):
        model = build_model(OccupantParameters(backrest=Backrest.FIXED, seat_preload=preload))
        print(f"free lengths: {preload.value}")
        print("  amplitude   zh peak up/down (Hz)   theta3 peak up/down (Hz)   zh peak amplitude (mm/mm)")
        for amp in AMPLITUDES_M:
            r = stepped_sine(model, amp, frequencies, dwell_s=args.dwell, measure_s=min(2.0, args.dwell / 2))
            zh_up, zh_down = (
                r.peak_frequency("hip_vertical", direction=1),
                r.peak_frequency("hip_vertical", direction=-1),
            )
            th_up, th_down = r.peak_frequency("head_angle", direction=1), r.peak_frequency("head_angle", direction=-1)
            gain = r.amplitudes["hip_vertical"].max() / amp
            print(f"  {amp * 1e3:5.0f} mm   {zh_up:6.1f} / {zh_down:<6.1f}          {th_up:6.1f} / {th_down:<6.1f}"
                  f"              {gain:.3f}")
            for row, name in enumerate(("hip_vertical", "head_angle")):
                up = r.direction == 1
                axes[row, col].plot(r.frequencies_hz[up], r.amplitudes[name][up] / amp, label=f"{amp * 1e3:.0f} mm")
        axes[0, col].set_title(f"free lengths: {preload.value}")
    axes[0, 0].set_ylabel("zh amplitude / base amplitude")
    axes[1, 0].set_ylabel("theta3 amplitude / base amplitude, rad/m")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("frequency, Hz")
    fig.tight_layout()
    fig.savefig(args.output / "stepped_sine.png", dpi=100)
    print(f"wrote {args.output / 'stepped_sine.png'}")


if __name__ == "__main__":
    main()
