"""Two sweeps of one robot by two transcriptions, compared like with like (``gaitopt report --against``).

The paper's numbers are optima of its own parameterisation (cubic splines, Section III); a richer
transcription (dt's Hermite-Simpson) has more freedom and can only cost less at an optimum of the same
problem. So each claim of Section V-C (:func:`gaitopt.sweep.report.claims`) is evaluated on each sweep,
and the verdicts say whether a claim holds for both, for one only (then it is a property of that
transcription, not of the robot), or for neither. Point by point, at every (gait, speed) verified in
both sweeps, the costs J_1 and J_2 and their ratio; :meth:`MethodComparison.above` lists the points
where the first sweep's optimum costs more than the second's (for dt against the splines, a dt point
above its spline point: a local minimum of dt's that a start from the spline optimum would improve).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from gaitopt.sweep.layout import speed_key
from gaitopt.sweep.report import Claim, claims


@dataclass(frozen=True)
class MethodComparison:
    """labels: the two sweeps' transcriptions (e.g. "dt", "spline"); verdicts: claim key -> (Claim of the
    first sweep, Claim of the second); pairs: (gait, speed m/s, J_1, J_2) at every point verified in both,
    in gait and speed order."""

    labels: tuple[str, str]
    verdicts: dict[str, tuple[Claim, Claim]]
    pairs: list[tuple[str, float, float, float]]

    def holds_for(self, key: str) -> str:
        """"both", one label, "neither", or "not measurable" (either sweep cannot measure it)."""
        a, b = (c.holds for c in self.verdicts[key])
        if a is None or b is None:
            return "not measurable"
        if a and b:
            return "both"
        if a or b:
            return self.labels[0] if a else self.labels[1]
        return "neither"

    def above(self, rel: float = 1e-6) -> list[tuple[str, float, float, float]]:
        """The pairs where J_1 > J_2 (1 + rel)."""
        return [p for p in self.pairs if p[2] > p[3] * (1.0 + rel)]


def compare_sweeps(rows_1: list[dict], rows_2: list[dict], labels: tuple[str, str]) -> MethodComparison:
    """The claims of each sweep's rows (CSV rows as strings, :func:`gaitopt.sweep.store.read_csv`) and
    the costs of the points verified in both."""
    c1 = {c.key: c for c in claims(rows_1)}
    c2 = {c.key: c for c in claims(rows_2)}

    def verified(rows):  # (gait, the store's speed key) -> (speed, cost)
        return {(r["gait"], speed_key(float(r["speed"]))): (float(r["speed"]), float(r["cost"]))
                for r in rows if r["status"] == "optimal"}

    v1, v2 = verified(rows_1), verified(rows_2)
    both = sorted(set(v1) & set(v2), key=lambda k: (k[0], v1[k][0]))
    pairs = [(k[0], v1[k][0], v1[k][1], v2[k][1]) for k in both]
    return MethodComparison(tuple(labels), {k: (c1[k], c2[k]) for k in c1 if k in c2}, pairs)


def method_label(csv_path) -> str:
    """The transcription of the sweep whose CSV is ``csv_path``: ``method`` of the ``sweep.json`` beside it
    ("dt" when the settings name none, as sweeps before the spline method did)."""
    from gaitopt.sweep.integrity import read_manifest

    manifest = Path(csv_path).parent / "sweep.json"
    return str(read_manifest(manifest).get("method", "dt")) if manifest.exists() else "dt"


def render_comparison(cmp: MethodComparison, source: str) -> list[str]:
    """Markdown lines: the verdicts side by side, then the point-by-point costs."""
    a, b = cmp.labels
    mark = {True: "holds", False: "does not hold", None: "not measurable"}
    lines = [f"## Against the {b} sweep (`{source}`)", "",
             "Each claim on each sweep; a claim that holds for one transcription only is a property of that "
             "transcription, not of the robot.", "",
             f"| claim | {a} | {b} | holds for |", "| --- | --- | --- | --- |"]
    for key, (c1, c2) in cmp.verdicts.items():
        lines.append(f"| {key} | {mark[c1.holds]}: {c1.measured} | {mark[c2.holds]}: {c2.measured} | "
                     f"{cmp.holds_for(key)} |")
    lines += ["", f"Every (gait, speed) verified by both: {len(cmp.pairs)} points; {a} above {b} at "
              f"{len(cmp.above())}.", "", f"| gait | m/s | J {a} | J {b} | ratio |", "| --- | --- | --- | --- | --- |"]
    lines += [f"| {g} | {v:g} | {j1:.1f} | {j2:.1f} | {j1 / j2:.3f} |" for g, v, j1, j2 in cmp.pairs]
    return lines


__all__ = ["MethodComparison", "compare_sweeps", "method_label", "render_comparison"]
