"""Free vibration of the (rotating) beam: natural frequencies, mode shapes and
labels.

With rotation the structural operator is gyroscopic (``G != 0``), so the
quadratic eigenproblem ``(lambda^2 M + lambda G + K) c = 0`` is solved in
first-order form; without rotation the symmetric problem ``K c = omega^2 M c``
is solved directly.  Labels: ``nF`` / ``nC`` / ``nT`` / ``nE`` = n-th flap /
chordwise / torsion / extension dominated, from the share of each group of
unknowns in the mode's kinetic energy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from twbgen.errors import NumericalError
from twbgen.structure import structural_model

GROUPS = {"F": ("v0", "theta_x"), "C": ("u0", "theta_y"), "T": ("phi",), "E": ("w0",)}


@dataclass
class ModesResult:
    frequencies_hz: list
    labels: list
    energy_fractions: list          # per mode: {"F": .., "C": .., "T": .., "E": ..}
    shapes: np.ndarray = field(repr=False)    # right eigenvectors (columns), displacement part
    model: object = field(repr=False, default=None)
    title: str = ""

    def to_json_dict(self):
        return {"frequencies_hz": [float(f) for f in self.frequencies_hz], "labels": list(self.labels),
                "frequencies_rad_s": [float(2 * np.pi * f) for f in self.frequencies_hz],
                "energy_fractions": self.energy_fractions, "variant": self.model.variant,
                "omega_rad_s": self.model.omega, "trial_functions": self.model.trial_functions,
                "basis": self.model.basis}

    def format_table(self):
        lines = [self.title, f"{'mode':>4} {'label':>5} {'freq (Hz)':>12} {'freq (rad/s)':>13}   energy F/C/T/E"]
        for i, (f, lab, fr) in enumerate(zip(self.frequencies_hz, self.labels, self.energy_fractions)):
            share = "/".join(f"{fr.get(g, 0.0):.2f}" for g in "FCTE")
            lines.append(f"{i + 1:>4} {lab:>5} {f:>12.4f} {2 * np.pi * f:>13.4f}   {share}")
        return "\n".join(lines)

    def plot(self, path):
        from twbgen.plotting import plot_modes
        plot_modes(self, path)


def _solve(M, G, K, hint=""):
    """Eigenvalues ``lambda = i omega`` and right eigenvectors (displacement
    part); ``hint`` is appended to a solver failure's message."""
    n = M.shape[0]
    if not np.all(np.isfinite(M)) or not np.all(np.isfinite(K)) or not np.all(np.isfinite(G)):
        raise NumericalError("structural matrices contain NaN or inf")
    if not np.any(G):
        try:
            w2, vec = sla.eigh(K, M)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise NumericalError(f"symmetric eigen-solver failed: {exc}{hint}") from exc
        return np.sqrt(np.abs(w2)) * np.sign(w2), vec
    Minv = np.linalg.solve(M, np.eye(n))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ G]])
    lam, vec = np.linalg.eig(A)
    keep = lam.imag > 1e-9 * max(1.0, np.abs(lam).max())
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(lam.imag)
    return lam.imag[order], vec[:, order]


def energy_fractions(model, vec):
    """Per mode (column of ``vec``), each group's share of the kinetic energy
    ``x^H M_g x`` (groups ``GROUPS``, mass blocks of their unknowns; negative
    shares, from coupling blocks left out, count as zero)."""
    shares = {}
    for g, names in GROUPS.items():
        slices = [model.field_slice(f) for f in names if f in model.fields]
        if slices:
            # the group's rows: one field's block is a slice (a view), several fields' an index
            idx = slices[0] if len(slices) == 1 else np.concatenate(
                [np.arange(*sl.indices(model.M.shape[0])) for sl in slices])
            xs = vec[idx]
            block = model.M[idx, idx] if len(slices) == 1 else model.M[idx][:, idx]
            # x^H M_g x over the group's mass block; np.sum's and np.real's
            # operations, unwrapped (conj of a real vector is the vector itself)
            energy = np.add.reduce((np.conj(xs) if xs.dtype.kind == "c" else xs) * (block @ xs), 0)
            shares[g] = np.maximum(energy.real, 0.0)
    if not shares:
        return [{} for _ in range(vec.shape[1])]
    groups = list(shares)
    parts = np.array([shares[g] for g in groups])            # [group, mode]
    total = parts.sum(axis=0)                                # the groups in order, as a running sum
    fractions = (parts / np.where(total == 0.0, 1.0, total)).T.tolist()
    return [dict(zip(groups, row)) for row in fractions]


def label_modes(fractions):
    counts = {g: 0 for g in GROUPS}
    labels = []
    for fr in fractions:
        g = max(fr, key=fr.get)
        counts[g] += 1
        labels.append(f"{counts[g]}{g}")
    return labels


def modes(case, count=None, omega=None, trial_functions=None, basis=None):
    """Natural frequencies (Hz), labels and shapes of the case's structure at
    ``[operating].omega`` (or ``omega``)."""
    model = structural_model(case, omega=omega, trial_functions=trial_functions, basis=basis)
    from twbgen.structure import conditioning_hint
    freq_rad, vec = _solve(model.M, model.G, model.K, conditioning_hint(model.basis, model.trial_functions))
    if np.any(freq_rad < -1e-6 * max(1.0, abs(freq_rad).max())):
        raise NumericalError("structure is not stable at this rotation speed (negative stiffness eigenvalue)")
    count = int(count or case.solver.modes)
    if count > freq_rad.size:   # never clip silently
        raise NumericalError(f"--count: {count} modes requested, but the eigen-solution has {freq_rad.size} "
                             f"vibration modes at this rotor speed")
    freq_rad, vec = freq_rad[:count], vec[:, :count]
    fractions = energy_fractions(model, vec)
    return ModesResult(list(freq_rad / (2 * np.pi)), label_modes(fractions), fractions, vec, model,
                       title=case.title)
