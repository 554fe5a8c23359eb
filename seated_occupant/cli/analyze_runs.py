"""The subcommands of ``analyze``: options in, library calls, document, summary and figures out.

Each ``run_<subcommand>(args)`` returns a :class:`Run`; ``cli.analyze`` writes and prints it. The
analyses themselves live in :mod:`seated_occupant.analysis`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.analysis.provenance import AnalysisOccupant, json_ready, load_analysis_occupant, provenance
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable

__all__ = ["Run", "run_frf", "run_identify", "run_modes", "run_posture", "run_stiffness", "run_sweep", "run_veering"]

_COMMON = ("occupant", "backrest", "out", "json", "force", "no_plots", "command")
_PARAMETRIC_METHOD = ("linear analysis about the paper posture of each variant; free lengths re-solved with equal "
                      "seat compression so that the posture stays the static equilibrium")


@dataclass(frozen=True)
class Run:
    """What a subcommand produced: the JSON document, a summary for people, figure and extra-file writers."""

    document: dict[str, Any]
    summary: str
    figures: dict[str, Callable[[Path], object]] = field(default_factory=dict)
    extra_files: dict[str, Callable[[Path], object]] = field(default_factory=dict)


def _options(args: argparse.Namespace) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k not in _COMMON or
            k in ("occupant", "backrest")}


# Any: types from lazily imported modules (keep --help light)
def _occupant(args: argparse.Namespace, **overrides: Any) -> AnalysisOccupant:
    return load_analysis_occupant(args.occupant, backrest=args.backrest, **overrides)


def _title(occupant: AnalysisOccupant) -> str:
    p = occupant.params
    return f"{p.name} ({p.backrest.value} backrest, {p.seat_preload.value})"


# Any: JSON/YAML-ready values of mixed types
def _document(args: argparse.Namespace, occupant: AnalysisOccupant | None, results: dict[str, Any]) -> dict[str, Any]:
    document = json_ready({"provenance": provenance(f"analyze {args.command}", occupant, _options(args)),
                           "occupant": None if occupant is None else occupant.describe(), "results": results})
    return cast("dict[str, Any]", document)


def run_modes(args: argparse.Namespace) -> Run:
    """Natural frequencies, damping ratios, kinetic-energy shares and mode shapes."""
    from seated_occupant.analysis.modes import PAIRING_MAC, modal_analysis
    from seated_occupant.analysis.report import PAPER_TABLE_2_HZ
    from seated_occupant.occupant.model import build_model

    occupant = _occupant(args)
    result = modal_analysis(build_model(occupant.params))
    lines = [occupant.describe(), "",
             "mode   model Hz   paper Table 2   diff       " + "damped Hz   zeta".ljust(24) + "modal zeta"
             + "   mostly (KE share)"]
    share = result.modes.kinetic_energy_share
    for i, f in enumerate(result.frequencies_hz):
        j = int(np.argmax(share[:, i]))
        damped = result.damped_frequencies_hz[i]
        zeta = result.damping_ratios[i]
        damped_text = (f"{damped:9.3f}   {zeta:5.3f}" if math.isfinite(zeta) else result.damping_label(i)).ljust(24)
        paper = PAPER_TABLE_2_HZ[i]
        lines.append(f"{i + 1:>4}   {f:8.3f}   {paper:13.2f}   {100 * (f / paper - 1):+6.2f} %"
                     f"   {damped_text}{result.modal_damping_ratios[i]:10.3f}   "
                     f"{result.dominant_coordinates()[i]} ({share[j, i]:.2f})")
    lines.append(f"zeta: the damped pole whose shape matches the mode (mass-weighted MAC >= {PAIRING_MAC}); "
                 "modal zeta: v^T C v / (2 w)")
    lines.append("oscillatory poles: " + ", ".join(f"{f:.2f} Hz (zeta {z:.2f})" for f, z in result.poles_hz_zeta))

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures import plot_mode_shapes

        return plot_mode_shapes(result, path, title=_title(occupant))

    return Run(_document(args, occupant, result.as_dict()), "\n".join(lines), {"modes.png": figure})


def run_frf(args: argparse.Namespace) -> Run:
    """Linear responses of the chosen outputs, fixed and moving backrest."""
    from seated_occupant.analysis.frf import frf_study
    from seated_occupant.occupant.linear import Output

    names = [o.value for o in Output] if args.outputs is None else [s.strip() for s in args.outputs.split(",")]
    known = {o.value for o in Output}
    for name in names:
        if name not in known:
            msg = f"--outputs: {name!r} is not an output; outputs are {', '.join(sorted(known))}"
            raise ParameterError(msg)
        if names.count(name) > 1:  # each output once: a list of repeats would only multiply the work
            raise ParameterError(f"--outputs: {name!r} is given {names.count(name)} times; give each output once")
    if args.reference is not None and "head_vertical" not in names:
        raise ParameterError("--reference: the reference is an STH; --outputs must include head_vertical")
    occupant = _occupant(args)
    count = int(budget.frf_points(args.max_frequency))  # within the limit: the command checked it
    frequencies = np.round(budget.FRF_START_HZ + budget.FRF_STEP_HZ * np.arange(count), 6)
    study = frf_study(occupant.params, outputs=names, frequencies_hz=frequencies)
    lines = [occupant.describe(), "", "output            backrest   peak Hz   peak gain"]
    for backrest, per in study.peaks.items():
        for output, (fp, gp) in per.items():
            from seated_occupant.analysis.frf import OUTPUT_UNITS

            lines.append(f"{output.value:<17} {backrest.value:<9} {fp:8.3f}   {gp:8.4f} {OUTPUT_UNITS[output]}")
    results = study.as_dict()
    if args.reference is not None:
        from seated_occupant.analysis.iso5982 import reference_document

        results["reference_sth"] = reference_document(args.reference, study.frequencies_hz, {
            f"{b.value} backrest": per[Output.HEAD_VERTICAL] for b, per in study.curves.items()})
        lines += _reference_lines(results["reference_sth"])

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures import plot_frf

        return plot_frf(study, path, title=_title(occupant), reference=args.reference)

    figures: dict[str, Callable[[Path], object]] = {"frf.png": figure}
    if Output.HEAD_VERTICAL in study.outputs:
        def sth(path: Path) -> object:
            from seated_occupant.analysis.figures import plot_sth

            return plot_sth(study, path, title=_title(occupant), reference=args.reference)

        figures["sth.png"] = sth
    return Run(_document(args, occupant, results), "\n".join(lines), figures)


def _reference_lines(reference: dict[str, Any]) -> list[str]:  # Any: JSON/YAML-ready values of mixed types
    """Summary lines: how far each curve is from the reference STH, per band."""
    lines = ["", f"|STH| against the {reference['label']}: largest (r.m.s.) relative difference per band"]
    for label, bands in reference["errors_per_band"].items():
        lines.append(f"  {label:<16} " + "   ".join(
            f"{band} {100 * e['largest_relative_error']:+.0f} % ({100 * e['rms_relative_error']:.0f} %)"
            for band, e in bands.items()))
    return lines


def run_posture(args: argparse.Namespace) -> Run:
    """Natural frequencies against seat-pan, backrest and head angles."""
    from seated_occupant.analysis.parametric import posture_study

    occupant = _occupant(args)
    study = posture_study(occupant.params, step_deg=args.step)
    back = study["backrest_angle"]
    f80, f130 = back.at(math.radians(80.0))[0], back.at(math.radians(130.0))[0]
    base = back.baseline_frequencies_hz[0]
    spread = {name: np.nanmax(np.abs(s.relative_change()), axis=0) for name, s in study.items()}
    statement = {
        "paper": "f1 falls by approximately 20 % as the backrest angle increases from 80 to 130 deg; "
                 "seat-pan and head angles change every frequency by less than 5 %",
        "model_f1_80_deg_hz": f80, "model_f1_130_deg_hz": f130, "model_f1_baseline_hz": base,
        "model_f1_change_80_to_130": f130 / f80 - 1, "model_f1_80_vs_baseline": f80 / base - 1,
        "model_f1_130_vs_baseline": f130 / base - 1,
        "largest_change_per_angle": dict(spread),
    }
    results = {"method": _PARAMETRIC_METHOD,
               "sweeps": {name: s.as_dict(display_scale=180 / math.pi, display_unit="deg")
                          for name, s in study.items()},
               "paper_comparison": statement}
    lines = [occupant.describe(), "",
             f"backrest 80 -> 130 deg: f1 {f80:.3f} -> {f130:.3f} Hz ({100 * (f130 / f80 - 1):+.1f} % end to end; "
             f"{100 * (f80 / base - 1):+.1f} % / {100 * (f130 / base - 1):+.1f} % about the "
             f"{math.degrees(back.baseline):.0f} deg baseline)",
             "  paper: f1 falls 'by approximately 20 %' (docs/analyses.md explains the difference)"]
    for name in study:
        lines.append(f"{name:<15} largest change of f1..f5: " + ", ".join(f"{100 * v:.1f} %" for v in spread[name]))

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures import plot_posture

        return plot_posture(study, path, title=_title(occupant))

    return Run(_document(args, occupant, results), "\n".join(lines), {"posture.png": figure})


def run_stiffness(args: argparse.Namespace) -> Run:
    """Natural frequencies against each stiffness, 1/1000 to 2 x baseline, and the sensitivities."""
    from seated_occupant.analysis.parametric import log_sensitivity, stiffness_study

    occupant = _occupant(args)
    factors = np.unique(np.concatenate([np.geomspace(1e-3, 2.0, int(args.points)), [0.5, 1.0, 2.0]]))
    study = stiffness_study(occupant.params, factors=factors)
    sensitivity = log_sensitivity(occupant.params, list(study))
    symbols = [s.symbol for s in study.values()]
    dominant = [symbols[int(np.argmax(np.abs(sensitivity[:, m])))] for m in range(5)]
    results = {"method": _PARAMETRIC_METHOD,
               "sweeps": {name: s.as_dict(display_scale=1 / s.baseline, display_unit="x baseline")
                          for name, s in study.items()},
               "log_sensitivity": {"stiffness": symbols, "d_ln_f_d_ln_k": sensitivity,
                                   "dominant_stiffness_per_mode": dominant},
               "change_at_half_and_double": {s.symbol: {"x0.5": s.at(0.5 * s.baseline) / s.baseline_frequencies_hz - 1,
                                                        "x2": s.at(2 * s.baseline) / s.baseline_frequencies_hz - 1}
                                             for s in study.values()}}
    lines = [occupant.describe(), "", "d ln f / d ln k at the baseline:",
             "        " + "".join(f"{f'f{m + 1}':>8}" for m in range(5))]
    for symbol, row in zip(symbols, sensitivity, strict=True):
        lines.append(f"{symbol:<8}" + "".join(f"{v:8.3f}" for v in row))
    lines.append("most sensitive stiffness per mode: " + ", ".join(dominant))
    for s in study.values():
        if not np.all(s.stable):
            lines.append(f"{s.symbol}: statically unstable below {np.max(s.values[~s.stable]) / s.baseline:.3g} x "
                         "baseline (K not positive definite: the spring cannot hold its segment against gravity)")

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures import plot_stiffness

        return plot_stiffness(study, path, title=_title(occupant))

    return Run(_document(args, occupant, results), "\n".join(lines), {"stiffness.png": figure})


def run_veering(args: argparse.Namespace) -> Run:
    """Loci of modes 4 and 5 over (k2, kt2) and the veering index."""
    from seated_occupant.analysis.veering import veering_study

    occupant = _occupant(args)
    grid = np.unique(np.concatenate([np.linspace(1e-3, 2.0, int(args.points)), [1.0]]))
    study = veering_study(occupant.params, factors_k2=grid, factors_kt2=grid)
    document = study.as_dict()
    gap = document["smallest_gap"]
    peaks = {}
    for name, vi in study.veering_index.items():
        where = np.unravel_index(int(np.nanargmax(vi)), vi.shape)
        peaks[name] = {"veering_index": float(vi[where]), "factor_k2": float(study.factors_k2[where[0]]),
                       "factor_kt2": float(study.factors_kt2[where[1]])}
    document["largest_veering_index"] = peaks
    document["method"] = _PARAMETRIC_METHOD
    lines = [occupant.describe(), "",
             f"closest approach of f4 and f5: {gap['hz']:.3f} Hz at k2 x {gap['factor_k2']:.3f}, "
             f"kt2 x {gap['factor_kt2']:.3f}"]
    for name, p in peaks.items():
        lines.append(f"largest veering index w.r.t. {name}: {p['veering_index']:.3f} at k2 x {p['factor_k2']:.3f}, "
                     f"kt2 x {p['factor_kt2']:.3f}")

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures import plot_veering

        return plot_veering(study, path, title=_title(occupant))

    return Run(_document(args, occupant, document), "\n".join(lines), {"veering.png": figure})


def run_sweep(args: argparse.Namespace) -> Run:
    """Nonlinear stepped-sine responses up and down at each amplitude."""
    from seated_occupant.analysis.stepped_sine import MEASURED
    from seated_occupant.analysis.sweep import SweepSettings, amplitude_sweep
    from seated_occupant.occupant.model import build_model

    if len(args.frequencies) != 3:
        raise ParameterError(f"--frequencies: {args.frequencies!r}; give low,high,step in Hz")
    low, high, step = args.frequencies
    settings = SweepSettings(amplitudes_m=tuple(a * 1e-3 for a in args.amplitudes), low_hz=low, high_hz=high,
                             step_hz=step, dwell_s=args.dwell, measure_s=args.measure)
    occupant = _occupant(args, seat_preload=args.seat_preload, contact_model=args.contact_model)
    study = amplitude_sweep(build_model(occupant.params), settings, workers=args.workers)
    document = study.as_dict()
    summary = document["summary"]
    lines = [occupant.describe(), "",
             f"{len(settings.amplitudes_m)} amplitudes x {settings.frequencies_hz.size} steps of "
             f"{settings.dwell_s:g} s, up and down ({settings.simulated_s():.0f} s simulated)", "",
             "coordinate       amplitude   peak up Hz   peak down Hz   softening   up/down differ   linear peak Hz"]
    for name in MEASURED:
        c = summary["coordinates"][name]
        for k, a in enumerate(summary["amplitudes_mm"]):
            lines.append(f"{name:<16} {a:6.1f} mm   {c['peak_hz_up'][k]:10.3f}   {c['peak_hz_down'][k]:12.3f}   "
                         f"{100 * c['softening_from_smallest'][k]:+8.1f} %   "
                         f"{100 * c['largest_up_down_difference'][k]:10.2f} %"
                         f"{' (jump)' if c['jump'][k] else '       '}   {c['linear_peak_hz']:10.3f}")
    for e, touching in enumerate(summary["seat_contact_at_rest"]):
        if not touching:
            lines.append(f"seat-pan element {e + 1} is off the cushion at rest "
                         f"(free lengths {occupant.params.seat_preload.value})")
    for entry in summary["contact_loss"]:
        parts = []
        for element in entry["elements"]:
            freqs = element["frequencies_hz"]
            where = f"{min(freqs):g}-{max(freqs):g} Hz, up to {100 * element['largest_fraction']:.0f} % of the time" \
                if freqs else "never"
            parts.append(f"element {element['element']} {where}")
        lines.append(f"contact loss at {entry['amplitude_mm']:g} mm: " + "; ".join(parts))
    edge = [f"{name} at {a:g} mm" for name in MEASURED
            for a, at_end in zip(summary["amplitudes_mm"], summary["coordinates"][name]["peak_at_range_end"],
                                 strict=True) if at_end]
    if edge:
        lines.append("peak at the end of the frequency range (no resonance inside it): " + ", ".join(edge))
    jumps = any(any(c["jump"]) for c in summary["coordinates"].values())
    lines.append(f"jump (up and down differ by more than 5 % of the peak): {'yes' if jumps else 'none'}; "
                 "the paper reports one at high amplitude (docs/analyses.md explains)")

    def response(path: Path) -> object:
        from seated_occupant.analysis.figures_sweep import plot_sweep

        return plot_sweep(study, path, title=_title(occupant))

    def peaks(path: Path) -> object:
        from seated_occupant.analysis.figures_sweep import plot_sweep_peaks

        return plot_sweep_peaks(study, path, title=_title(occupant))

    return Run(_document(args, occupant, document), "\n".join(lines), {"sweep.png": response, "sweep_peaks.png": peaks})


def _groups(option: str, text: str) -> tuple[str, ...]:
    from seated_occupant.analysis.identify import STIFFNESS_GROUPS

    names = tuple(t.strip() for t in text.split(",") if t.strip())
    if not names:
        raise ParameterError(f"{option}: {text!r} names no group; give {', '.join(STIFFNESS_GROUPS)} or none")
    if names == ("none",):
        return ()
    for name in names:
        if name not in STIFFNESS_GROUPS:
            raise ParameterError(f"{option}: {name!r} is not a group; groups are {', '.join(STIFFNESS_GROUPS)} or none")
    return names


def run_identify(args: argparse.Namespace) -> Run:
    """Three-step identification of stiffness and damping."""
    from seated_occupant.analysis.identify import IdentifySettings, identify_occupant
    from seated_occupant.io.occupant_file import write_occupant_yaml
    from seated_occupant.io.targets import TargetCurve, read_target_csv

    name = Path(args.occupant_out).name
    if name != args.occupant_out or not name.endswith((".yaml", ".yml")):
        raise ParameterError(f"--occupant-out: {args.occupant_out!r} must be a file name ending in .yaml")
    if len(args.band) != 2:
        raise ParameterError(f"--band: {args.band!r}; give low,high in Hz")
    curve: TargetCurve | None = None
    if args.bag is not None:
        if not args.floor_topic or not args.head_topic:
            raise ParameterError("--bag needs --floor-topic and --head-topic (the seat-floor and head accelerations)")
        from seated_occupant.analysis.bag_sth import bag_transmissibility

        curve = bag_transmissibility(args.bag, floor_topic=args.floor_topic, head_topic=args.head_topic,
                                     resolution_hz=args.resolution or budget.IDENTIFY_RESOLUTION_HZ,
                                     band_hz=(max(args.band[0], 0.1), args.band[1]))
    elif args.target is not None:
        from seated_occupant.analysis.iso5982 import BUILTIN_TARGETS, builtin_target

        curve = builtin_target(args.target) if args.target in BUILTIN_TARGETS else read_target_csv(args.target)
        inside = int(np.sum((curve.frequencies_hz >= args.band[0]) & (curve.frequencies_hz <= args.band[1])))
        budget.require(f"--target {args.target}", inside, budget.IDENTIFY_MAX_CURVE_POINTS, "points in the band")
    if curve is None and args.frequencies is None:
        raise ParameterError("identify: give --frequencies, --target CSV or --bag (nothing to fit to)")
    damping = _groups("--fit-damping", args.fit_damping)  # checked also where no curve makes it apply
    settings = IdentifySettings(stiffness_groups=_groups("--fit-stiffness", args.fit_stiffness),
                                damping_groups=damping if curve is not None else (),
                                band_hz=(args.band[0], args.band[1]), curve_tolerance=args.curve_tolerance / 100,
                                start_from_paper_initial=args.start == "paper-initial")
    occupant = _occupant(args)
    result = identify_occupant(occupant.params, frequencies_hz=args.frequencies, curve=curve, settings=settings)
    fitted = result.fitted.replace(name=args.name or f"{occupant.params.name}_identified")
    document = result.as_dict()
    document["occupant_file"] = args.occupant_out
    lines = [occupant.describe(), "",
             f"target frequencies ({result.frequency_kind.replace('_', ' ')}): "
             + ", ".join(f"{t:.3f} Hz -> {g:.3f} Hz ({100 * (g / t - 1):+.2f} %)"
                         for t, g in zip(result.target_frequencies_hz, result.fitted_frequencies_hz, strict=True))]
    for label, step in (("stiffness", result.stiffness_step), ("damping", result.damping_step)):
        if step is None:
            continue
        for group in step.groups:
            state = ("determined" if step.determined[group]
                     else "NOT determined by the targets (the smallest change that meets them)")
            lines.append(f"{label} {group:<9} {step.start[group]:12.6g} -> {step.fitted[group]:12.6g}   {state}"
                         + ("   at a bound" if group in step.at_bound else ""))
    rms = result.curve_rms_error()
    if rms is not None:
        low, high = result.fit_band_hz
        lines.append(f"target STH met within {100 * document['sth_rms_error_fit_band']:.2f} % r.m.s. over "
                     f"{low:g}-{high:g} Hz (tolerance {args.curve_tolerance:g} %), {100 * rms:.2f} % over 1-10 Hz")
        lines.append("|STH| against the target per band: largest (r.m.s.) relative difference")
        for band, e in (result.band_errors() or {}).items():
            phase = (f", phase {e['largest_phase_error_deg']:+.1f} deg at most" if "largest_phase_error_deg" in e
                     else "")
            lines.append(f"  {band:<11} {100 * e['largest_relative_error']:+6.1f} % at {e['at_hz']:g} Hz "
                         f"({100 * e['rms_relative_error']:.1f} % r.m.s.){phase}")
    lines.append(f"identified occupant {fitted.name!r}: {args.occupant_out} (use with --occupant)")
    from seated_occupant import __version__

    provenance_lines = [f"identified by seated_occupant {__version__} (analyze identify) from {occupant.source} "
                        f"(sha256 {occupant.sha256})",
                        f"targets: {curve.source if curve is not None else 'frequencies only'}; "
                        f"frequencies {result.target_frequencies_hz}; determined by them: "
                        f"{', '.join(result.determined()) or 'none'}",
                        "units SI (angles in rad)"]

    def occupant_file(path: Path) -> object:
        return write_occupant_yaml(fitted, path, comments=provenance_lines)

    def figure(path: Path) -> object:
        from seated_occupant.analysis.figures_identify import plot_identification

        return plot_identification(result, path, title=fitted.name)

    return Run(_document(args, occupant, document), "\n".join(lines), {"identify.png": figure},
               {args.occupant_out: occupant_file})
