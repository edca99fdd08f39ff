"""The sample of D the verifier's checks share: uniform in the model space (nfgen.simulate's
starts), points pushed towards dD along rays from q*, and the coverage a pass is read with."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nfgen.simulate import starts

#: the fractions of the way from q* to dD of the near-boundary points
FRACTIONS = (0.9, 0.99, 0.999, 0.9999, 1 - 1e-6, 1 - 1e-9)


@dataclass
class Sample:
    q: np.ndarray                 # (N, n) configurations of D, uniform in Z
    edge: np.ndarray              # (M, n) points near dD: rays from q* through q, at FRACTIONS
    edge_fraction: np.ndarray     # (M,) their fraction of the way to dD
    direction: np.ndarray         # (M, n) the unit ray directions
    reach: np.ndarray             # (M,) the distance from q* to dD along each ray

    @classmethod
    def draw(cls, problem, n: int, seed: int) -> "Sample":
        rng = np.random.default_rng(seed)
        q = starts.uniform(problem, n, rng)
        k = max(8, n // 10)
        edge, frac, dirs, reach = [], [], [], []
        for qi in q[:k]:
            d = problem.wrap(qi - problem.q_goal)
            r = np.linalg.norm(d)
            if r < 1e-9:
                continue
            d = d / r
            far = 4 * r + 1.0
            s = starts.edge_distance(problem, problem.q_goal, d, far)
            if s >= far:              # a ray along which D does not end (round a circle): no edge
                continue
            for f in FRACTIONS:
                edge.append(problem.q_goal + f * s * d)
                frac.append(f)
                dirs.append(d)
                reach.append(s)
        return cls(q, np.array(edge), np.array(frac), np.array(dirs), np.array(reach))

    def coverage(self, problem) -> dict:
        closest = (1 - self.edge_fraction) * self.reach
        return {"samples": int(len(self.q) + len(self.edge)), "uniform": int(len(self.q)),
                "near_boundary": int(len(self.edge)), "boundary_fraction": float(FRACTIONS[-1]),
                "min_distance_to_boundary": float(closest.min()) if len(closest) else None}

    def all(self) -> np.ndarray:
        return np.concatenate([self.q, self.edge])
