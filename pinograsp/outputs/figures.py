"""The static figures of a run: grasp_initial.png, grasp_final.png, convergence.png."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .base import OutputWriter, RunOutputs


def read_history(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(evaluations, best quality) of a history.csv (:class:`RunRecordError` when unusable)."""
    from ..record import RunRecordError

    try:
        rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if rows.shape[1] != 3 or not np.isfinite(rows[:, 0]).all():
            raise ValueError(f"expected 3 numeric columns, got shape {rows.shape}")
    except (OSError, ValueError) as exc:
        raise RunRecordError(
            f"{path} is missing or corrupt ({exc}); the convergence figure needs it"
        ) from exc
    return rows[:, 0], rows[:, 2]


class FiguresWriter(OutputWriter):
    """matplotlib figures of the initial and final grasps and of the convergence."""

    name = "figures"

    def write(self, run: RunOutputs) -> list[Path]:
        from ..contact import Contact
        from ..viz import save_convergence_figure, save_grasp_figure

        setup, record, out_dir = run.setup, run.record, Path(run.out_dir)
        c = setup.config
        model = setup.evaluator.contact_model
        written = []
        for key in ("initial", "final"):
            g = getattr(record, key)
            if g is None:
                continue
            q, palm = g.configuration(setup.hand)
            contacts = [Contact(k.finger, k.point, k.normal) for k in g.contacts]
            nc = g.condition_number
            title = (
                f"{c.name}: {key} Q = {g.quality:.4g}, eps = {g.epsilon:.3g}, "
                f"n_c = {'inf' if nc is None else format(nc, '.4g')}"
            )
            path = out_dir / f"grasp_{key}.png"
            save_grasp_figure(
                path, setup.hand, setup.object, q, palm, contacts, model.mu, model.num_edges, title
            )
            written.append(path)
        if run.history is None:
            evals, best = read_history(out_dir / "history.csv")
        else:
            evals = [h.evaluations for h in run.history]
            best = [h.best_quality for h in run.history]
        path = out_dir / "convergence.png"
        save_convergence_figure(
            path, evals, best, f"{c.name} ({c.optimizer.method}, {c.objective.kind})"
        )
        return [*written, path]
