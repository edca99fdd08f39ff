"""`nfgen verify`: the paper's hypotheses checked on a spec instance before a robot moves.

Validation proves what can be proved exactly and cheaply (k > (2n+3)/2, an empty W_{delta,rho},
the goal inside D); the rest holds or fails with the user's numbers and is checked here over a
seeded sample of D, one module per hypothesis:

- `goal`: q* in the interior of D, its margins to each image edge, collar and joint limit, and
  Hess phi(q*) positive definite (Section 3);
- `diffeomorphism`: g o c (for an arm f o h) a local diffeomorphism on D -- the smallest singular
  value and the sign of det D(g o c) over the sample and a search towards singular sets -- and
  one-to-one (Section 3, Proposition 1's hypothesis);
- `admissibility`: phi a navigation function in q -- the critical points found by Newton's method
  on grad phi from many starts, each classified by its Hessian against Proposition 4's 2^m - 1
  saddles; phi -> 1 and the gradient pointing out at sampled points of dD (Proposition 1);
- `energy`: with dynamics, the largest kinetic energy still in E (15) over the sample, and the
  step of the position command against Hess phi(q*) (Section 5.3).

docs/verify.md says what each check proves and what it does not.
"""

from __future__ import annotations

from nfgen.verify.sample import Sample

__all__ = ["Sample", "verify", "table"]


def verify(spec_data: dict, files: dict, samples: int = 2000, seed: int = 0, progress=None) -> dict:
    """The report of every check on one spec (plain data, see docs/verify.md)."""
    from nfgen.simulate.problem import load_problem
    from nfgen.verify import admissibility, diffeomorphism, energy, goal

    problem = load_problem(spec_data, files, plant=False)
    sample = Sample.draw(problem, samples, seed)
    checks = []
    for stage in (goal.check, diffeomorphism.local, diffeomorphism.injective, admissibility.critical_points,
                  admissibility.boundary, energy.check):
        out = stage(problem, sample, seed)
        checks.extend(out)
        if progress:
            progress(1)
    return {"spec": spec_data["name"], "spec_file": spec_data["path"], "seed": seed,
            "coverage": sample.coverage(problem), "passed": all(c["passed"] for c in checks), "checks": checks}


def table(report: dict) -> str:
    """The report as text: a row per hypothesis."""
    cov = report["coverage"]
    out = [f"{report['spec']}: {cov['samples']} samples of D ({cov['uniform']} uniform in Z, {cov['near_boundary']} on "
           f"rays to dD, the closest {cov['min_distance_to_boundary']:.1e} from it), seed {report['seed']}",
           f"{'hypothesis':48} {'':5} {'measured':56} worst configuration"]
    for c in report["checks"]:
        worst = "" if c.get("worst_q") is None else "q = (" + ", ".join(f"{x:.3f}" for x in c["worst_q"]) + ")"
        verdict = "FAIL" if not c["passed"] else "warn" if c.get("warning") else "pass"
        out.append(f"{c['hypothesis']:48} {verdict:5} {c['measured']:56} {worst}")
    return "\n".join(out)
