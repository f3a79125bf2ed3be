"""The feedforward filter tau_f decided on held-out seeds, with Table 2 chosen again.

tau_f (the time constant of the filtered derivative ``s / (tau_f s + 1)`` that realises
theta_ddot_d of Eq. 15) is not in the paper. A value that scores better on the seeds
Table 2 was chosen on may only be fitted to them, and Table 2 itself was chosen under
one tau_f. So for each candidate tau_f, :func:`feedforward_study` chooses Table 2 again
under it (:func:`beltsync_assembly_line.paper.seeds.selection_study` on the fitting seeds), then scores
that Table 2 on seeds that played no part in any choice: a held-out set of as many
seeds, and a confirmation set of twice as many after it. Each candidate is compared
with the model's own tau_f on the same seeds (a paired comparison: the same seed is the
same disturbance and noise sequence): the mean difference of the per-seed totals and its
standard error.

``beltsync reproduce --study feedforward`` runs it; docs/reproduction.md records it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["TAU_F", "model_tau_f", "paired", "feedforward_study", "feedforward_text",
           "write_table"]

#: Candidate time constants (s): the model's value before the study (1 ms), the value
#: the sensitivity study noticed (3 ms), and one each side of it.
TAU_F = (1e-3, 2e-3, 3e-3, 5e-3)
_PARAM = "controller.derivative_time_constant"


def model_tau_f(diagram) -> float:
    """tau_f (s) of the computed-torque controller of `diagram` as it loads."""
    from beltsync.diagram.resolve import load_model
    for _, block in load_model(diagram).leaves():
        if block.type.type_name == "computed_torque_pi":
            return float(block.params.derivative_time_constant)
    raise ValueError(f"{diagram}: no computed_torque_pi block")


def paired(ours: list, reference: list) -> dict:
    """Mean difference ``ours - reference`` over the same seeds, its standard error
    (sample sd over sqrt(n)) and their ratio ``z`` (None where the error is 0)."""
    d = np.asarray(ours, dtype=float) - np.asarray(reference, dtype=float)
    if d.size == 0:
        raise ValueError("no seeds to compare")
    se = float(np.std(d, ddof=1) / np.sqrt(d.size)) if d.size > 1 else 0.0
    mean = float(np.mean(d))
    return {"mean": mean, "se": se, "z": mean / se if se > 0 else None, "n": int(d.size)}


def feedforward_study(scenarios, taus=TAU_F, seeds: int = 20, jobs: int = 0,
                      progress: bool = True) -> dict:
    """Choose Table 2 under each tau_f and compare the choices on held-out seeds.

    Parameters
    ----------
    scenarios : Scenarios
        The scenario file: its diagram, seed and Table 2 (the model's).
    taus : sequence of float
        Candidate tau_f (s); the model's own value is added if missing.
    seeds : int
        n: Table 2 is chosen on the n seeds after the scenario's, held out on the next
        n, confirmed on the 2n after those.
    jobs : int
        Worker processes (0: all cores).
    progress : bool
        Report progress on stderr.

    Returns
    -------
    dict
        ``reference`` (the model's tau_f, s), ``fit``, ``held_out``, ``confirm`` (the
        seeds), ``table2_is_reference_choice`` (whether the scenario file's Table 2 is
        the one chosen under the model's tau_f), and ``taus``: per tau_f (key: its value
        in ms as text) ``tau_f``, ``chosen`` (``{conf: {parameters, mean, std, min,
        max}}`` on the fitting seeds), ``fit``, ``held_out``, ``confirm`` (per-seed
        totals), ``held_out_vs_reference`` and ``confirm_vs_reference`` (:func:`paired`).
    """
    from beltsync_assembly_line.paper.seeds import noise_seeds, selection_study
    if seeds < 2:
        raise ValueError(f"seeds = {seeds}: the feedforward study needs at least 2 "
                         "(a standard error over the seeds)")
    reference = model_tau_f(scenarios.diagram)
    values = sorted(set(float(t) for t in taus) | {reference})
    fit = noise_seeds(scenarios.seed, seeds)
    held = noise_seeds(fit[-1], seeds)
    confirm = noise_seeds(held[-1], 2 * seeds)
    out = {"reference": reference, "fit": fit, "held_out": held, "confirm": confirm,
           "taus": {}}
    for tau in values:
        study = selection_study(str(scenarios.diagram), fit, check_seeds=held + confirm,
                                jobs=jobs, progress=progress,
                                choices={_PARAM: repr(tau)})
        checked = study["check"]["chosen_totals"]
        out["taus"][_ms(tau)] = {
            "tau_f": tau,
            "chosen": {conf: {k: row[k] for k in ("parameters", "mean", "std", "min",
                                                  "max")}
                       for conf, row in study["chosen"].items()},
            "fit": study["chosen_totals"], "held_out": checked[:len(held)],
            "confirm": checked[len(held):]}
    ref = out["taus"][_ms(reference)]
    for entry in out["taus"].values():
        for part in ("held_out", "confirm"):
            entry[part + "_vs_reference"] = paired(entry[part], ref[part])
    table = {c.conf: dict(c.parameters) for c in scenarios.configurations}
    out["table2_is_reference_choice"] = all(
        {k: float(v) for k, v in ref["chosen"][conf]["parameters"].items()}
        == {k: float(v) for k, v in table[conf].items()} for conf in table)
    return out


def _ms(tau: float) -> str:
    return format(tau * 1e3, "g")


def feedforward_text(study: dict) -> str:
    """The study as ``beltsync reproduce --study feedforward`` prints it."""
    fit, held, conf = study["fit"], study["held_out"], study["confirm"]
    ref = _ms(study["reference"])
    lines = [f"Feedforward filter: Table 2 chosen again under each tau_f on seeds "
             f"{fit[0]}-{fit[-1]}, scored on held-out seeds {held[0]}-{held[-1]} and "
             f"{conf[0]}-{conf[-1]}; differences paired against the model's tau_f = "
             f"{ref} ms on the same seeds (mean, standard error)"]
    for key, e in study["taus"].items():
        table = ", ".join(f"{c}: {r['parameters']['v_belt']}/{r['parameters']['v_Pe']}"
                          for c, r in e["chosen"].items())
        h, c = e["held_out_vs_reference"], e["confirm_vs_reference"]
        lines.append(f"  tau_f {key:>3s} ms: Table 2 (belt/v_Pe) {table}")
        lines.append(f"      fit {np.mean(e['fit']):.2f}; held out {np.mean(e['held_out']):.2f}"
                     f" ({h['mean']:+.2f} +- {h['se']:.2f}); confirmation "
                     f"{np.mean(e['confirm']):.2f} ({c['mean']:+.2f} +- {c['se']:.2f}); per "
                     f"configuration on the fitting seeds: "
                     + " ".join(f"{r['mean']:.2f}" for r in e["chosen"].values()))
    lines.append("  the scenario file's Table 2 is the one chosen under tau_f = "
                 f"{ref} ms: {'yes' if study['table2_is_reference_choice'] else 'NO'}")
    return "\n".join(lines)


def write_table(study: dict, folder) -> Path:
    """``feedforward_select.csv`` in `folder`: one row per tau_f and configuration (the
    Table 2 chosen under it and its seed mean on the fitting seeds); the package keeps
    the recorded copy in ``beltsync/paper/data`` for the ceiling of the select study."""
    import csv
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "feedforward_select.csv"
    with path.open("w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["tau_f_ms", "conf", "v_belt", "v_Pe", "seeds", "mean", "sd", "min",
                    "max", "held_out_mean", "confirm_mean"])
        for key, e in study["taus"].items():
            for conf, r in e["chosen"].items():
                w.writerow([key, conf, r["parameters"]["v_belt"], r["parameters"]["v_Pe"],
                            len(study["fit"]), f"{r['mean']:.3f}", f"{r['std']:.3f}",
                            r["min"], r["max"], f"{np.mean(e['held_out']):.3f}",
                            f"{np.mean(e['confirm']):.3f}"])
    return path
