"""The `goal` and `controller` sections: q*, the gains of (12) and (13), gravity compensation
(docs/spec.md, "`goal` and `controller`")."""

from __future__ import annotations

from nfgen import exact
from nfgen.spec.model import Controller
from nfgen.spec.reader import Invalid, Reader
from nfgen.spec.source import Located
from nfgen.spec.validate.parameters import identity_matrix


#: The smallest step alpha of the position command accepted (below it the command cannot move).
MIN_STEP = 1e-6
#: alpha must be below this for the position command to settle (Section 5.3: in the metric
#: M = Hess phi(q*) it multiplies the error near q* by 1 - alpha), and its default.
STEP_LIMIT, DEFAULT_STEP = 2.0, 0.5
#: The largest damping ratio of `Kd: critical` accepted (beyond it the loop only crawls).
MAX_DAMPING_RATIO = 10.0


def read_goal(r: Reader, node: Located, nq: int | None) -> tuple[float, ...]:
    m = r.mapping(node, "goal", ["q"])
    q = r.numbers(m["q"], "goal.q", length=nq)
    return tuple(float(v) for v in q)


def read_controller(r: Reader, node: Located, nq: int | None) -> Controller:
    m = r.mapping(node, "controller", ["Kd"], ["metric", "step", "Kp", "gravity_compensation", "damping_ratio",
                                                         "horizon"])
    zeta = None
    if m["Kd"].value == "critical":          # tuned at the goal when the problem is built (Section 5.2)
        zeta = r.number(m["damping_ratio"], "controller.damping_ratio", gt=0.0, le=MAX_DAMPING_RATIO,
                        what="a damping ratio zeta", fix="1 is critical damping; 0.7 a little overshoot") \
            if "damping_ratio" in m else 1.0
        kd = identity_matrix(nq) if nq is not None else None
    else:
        if "damping_ratio" in m:
            r.fail(m["damping_ratio"].mark, "controller.damping_ratio", "a damping ratio tunes `Kd: critical` only",
                   "write `Kd: critical` (K_d computed at the goal), or remove damping_ratio")
        kd = read_gain(r, m["Kd"], "controller.Kd", nq)
    metric = read_gain(r, m["metric"], "controller.metric", nq) if "metric" in m else None
    step = r.number(m["step"], "controller.step", ge=MIN_STEP, what="a step size alpha",
                    fix=f"choose alpha between {MIN_STEP:g} and 2, e.g. 0.5") if "step" in m else None
    if step is not None and not step < STEP_LIMIT:
        r.fail(m["step"].mark, "controller.step",
               f"the position command q_(k+1) = q_k - alpha M^-1 D_q phi-bar^T cannot settle at the goal with "
               f"alpha = {step:g}: in the metric M = Hess phi(q*) it multiplies the error near q* "
               f"by 1 - alpha, so alpha must be below {STEP_LIMIT:g}",
               f"choose step in (0, {STEP_LIMIT:g}), e.g. {DEFAULT_STEP} (5 % of the error left "
               f"after 5 steps), or leave `step` out")
    kp = r.number(m["Kp"], "controller.Kp", gt=0.0, what="a positive potential gain Kp",
                  fix="give Kp in the plant's energy units (N m for an arm), e.g. 1.0") if "Kp" in m else 1.0
    compensate = r.boolean(m["gravity_compensation"], "controller.gravity_compensation",
                           fix="write `gravity_compensation: true` or `false`") if "gravity_compensation" in m else False
    horizon = r.number(m["horizon"], "controller.horizon", gt=0.0, what="a time in seconds",
                       fix="the time the loop may take to settle, e.g. 10") if "horizon" in m else None
    if kd is None or nq is None:
        raise Invalid("controller")
    return Controller(Kd=kd, metric=metric or identity_matrix(nq), step=None if step is None else float(step),
                      Kp=float(kp), gravity_compensation=compensate, damping_ratio=zeta,
                      horizon=None if horizon is None else float(horizon))


def refuse_uncompensated(r: Reader, top, dynamics) -> None:
    """u adds g(q) only where the spec gives the plant's gravity."""
    if dynamics is None or dynamics.gravity is None:
        node = top["controller"].value["gravity_compensation"]
        r.fail(node.mark, "controller.gravity_compensation",
               "gravity compensation needs the plant's gravity torque g(q), and the spec gives no `dynamics.gravity`",
               "add `dynamics:` with the links' masses and `gravity: [0, 0, -9.81]`, or remove gravity_compensation")


def read_gain(r: Reader, node: Located, path: str, n: int | None):
    """A positive scalar, a positive vector (diagonal) or a symmetric positive definite matrix."""
    if n is None:
        return None
    if isinstance(node.value, str):
        r.fail(node.mark, path, f"expected a positive gain, a diagonal or a matrix, got {node.value!r}",
               "give numbers" + (", or `critical` (K_d tuned at the goal, Section 5.2)" if path.endswith("Kd") else ""))
    if not isinstance(node.value, list):
        g = r.number(node, path, gt=0.0, what="a positive gain")
        return tuple(tuple(float(g) if i == j else 0.0 for j in range(n)) for i in range(n))
    kinds = [isinstance(item.value, list) for item in node.value]
    if kinds and 0 < sum(kinds) < len(kinds):
        # a matrix is all rows, a diagonal all numbers: point at the entries that are neither
        rows_win = sum(kinds) * 2 > len(kinds)
        for i, is_row in enumerate(kinds):
            if is_row != rows_win:
                r.note(node.value[i].mark, f"{path}[{i}]",
                       f"expected {'a row of numbers' if rows_win else 'a number'} like the other entries "
                       f"({'a matrix written as rows' if rows_win else 'the diagonal of the gain'}), got a "
                       f"{node.value[i].kind}", "write every entry the same way: all numbers, or all rows")
        raise Invalid(path)
    if node.value and isinstance(node.value[0].value, list):
        rows = r.matrix(node, path, n, n)
        if any(rows[i][j] != rows[j][i] for i in range(n) for j in range(i)):
            r.fail(node.mark, path, "expected a symmetric matrix", "make the matrix equal to its transpose")
        if not exact.is_positive_definite(rows):
            r.fail(node.mark, path, f"expected a positive definite matrix, smallest eigenvalue "
                   f"{exact.eigenvalues_symmetric(rows)[0]:.3g}",
                   "use positive diagonal gains or a matrix with positive eigenvalues")
        return tuple(tuple(float(v) for v in row) for row in rows)
    diag = r.numbers(node, path, length=n, gt=0.0)
    return tuple(tuple(float(diag[i]) if i == j else 0.0 for j in range(n)) for i in range(n))
