"""SymPy expressions rebuilt as CasADi SX graphs, for CasADi's own derivatives.

The expressions of the camera map c(q) and the NF phi(q) are translated node by node (no
derivative is translated); CasADi then differentiates them by AD, independently of SymPy's
symbolic `jacobian` and of nfgen's factor-by-factor chain rule.
"""

from __future__ import annotations

try:
    import casadi as ca
except ImportError as exc:  # pragma: no cover - the message is the point
    raise ImportError("nfgen.peers.casadi_peer needs CasADi, an optional peer: "
                      "python -m pip install -e '.[peers]' (the test extra includes it)") from exc
import sympy as sp

_FUNCTIONS = {
    sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.atan: ca.atan, sp.atan2: ca.atan2,
    sp.exp: ca.exp, sp.log: ca.log, sp.asin: ca.asin, sp.acos: ca.acos, sp.Abs: ca.fabs,
    sp.sign: ca.sign, sp.Min: ca.fmin, sp.Max: ca.fmax,
}


def _product(factors):
    """The CasADi product of ``factors`` in their order (1 for none)."""
    out = 1.0 if not factors else factors[0]
    for f in factors[1:]:
        out = out * f
    return out


def to_casadi(expr: sp.Expr, env: dict):
    """CasADi expression of ``expr``; ``env`` maps SymPy symbols to CasADi symbols."""
    cache: dict = {}

    def walk(e):
        if e in cache:
            return cache[e]
        if e.is_Symbol:
            out = env[e]
        elif e.is_Number:
            out = float(e)
        elif e.is_Add:
            out = walk(e.args[0])
            for a in e.args[1:]:
                out = out + walk(a)
        elif e.is_Mul:
            # the factors with a negative exponent as one denominator, a / (b c) rather than
            # a (1/b)(1/c): the rewrite nfgen's printers make (SymPy writes 1/(b c) as b^-1 c^-1),
            # given to the peer too, one division where there would be one per factor
            num = [a for a in e.args if not (a.is_Pow and a.exp.is_negative)]
            den = [a.base ** -a.exp for a in e.args if a.is_Pow and a.exp.is_negative]
            out = _product([walk(a) for a in num])
            if den:
                out = out / _product([walk(a) for a in den])
        elif e.is_Pow:
            base, exp = walk(e.base), e.exp
            if exp.is_Integer:
                out = ca.constpow(base, int(exp))
            elif exp.is_Rational and exp.q == 2:
                # the rewrite nfgen's printers make, given to the peer too: x^(k/2) as
                # x^floor(k/2) sqrt(x) (or its reciprocal), never pow(x, -0.5), whose AD adds pow(x, -1.5)
                whole, root = divmod(abs(int(exp.p)), 2)
                out = ca.sqrt(base) if root else 1.0
                if whole:
                    out = out * ca.constpow(base, whole)
                if exp < 0:
                    out = 1.0 / out
            else:
                out = ca.power(base, walk(exp))
        elif e.func in _FUNCTIONS:
            out = _FUNCTIONS[e.func](*[walk(a) for a in e.args])
        else:
            raise NotImplementedError(f"no CasADi counterpart for {e.func}")
        cache[e] = out
        return out

    return walk(expr)


def casadi_function(name: str, inputs: list[tuple[str, tuple[sp.Symbol, ...]]], outputs: list[sp.Expr],
                    bindings=()) -> ca.Function:
    """A CasADi Function of vector inputs returning one column of ``outputs``.

    ``bindings`` (symbol, definition) are named intermediates the outputs use: each is
    translated once, in order, so a six-joint chain becomes a CasADi graph of the same shape
    instead of one expanded expression (CasADi's AD differentiates through them; SymPy's
    derivatives of them are never used).
    """
    env, args = {}, []
    for arg_name, syms in inputs:
        x = ca.SX.sym(arg_name, len(syms))
        args.append(x)
        env.update({s: x[i] for i, s in enumerate(syms)})
    for b, definition in bindings:
        env[b] = to_casadi(definition, env)
    out = ca.vertcat(*[to_casadi(e, env) for e in outputs])
    return ca.Function(name, args, [out], {"cse": True})


def jacobian_function(fn: ca.Function) -> ca.Function:
    """d out / d in of a one-input, one-output Function, by CasADi's AD."""
    x = ca.SX.sym("x", fn.size1_in(0))
    return ca.Function(f"jac_{fn.name()}", [x], [ca.jacobian(fn(x), x)], {"cse": True})


def fair_peer(problem, formulation: str = "chart", prefix: str = "peer") -> list[ca.Function]:
    """CasADi in its best form for nf, nf_gradient and control (u = -Kp D_q phi^T - K_d qdot, + g(q)
    with gravity compensation): the NF phi(q) rebuilt node by node
    from the same named intermediates (with the square-root rewrite nfgen's printers make),
    differentiated by CasADi's reverse-mode AD, each Function with CasADi's own ``cse`` option.
    Inputs (q, qdot) for all three, so one C calling convention serves.

    ``formulation`` "chart" takes the model space's bindings as nfgen's functions of q read them
    (a circle's 1 - cos and sin from the point whose atan2 is the angle, `box_torus.circle_terms`);
    "angle" takes them as written in z (the angle by atan2, then the sine and cosine of its half),
    as one would from the paper: `nfgen bench` times both and measures nfgen against the faster
    (`formulations` lists which a model space has).  Functions are named PREFIX_nf, ..."""
    import numpy as np

    g, model, spec = problem.geometry, problem.model, problem.spec
    model_bindings = model.of_q_bindings if formulation == "chart" else model.model_bindings
    if model.pose_chart is not None:
        bindings = tuple(b for layer in model.pose_chart.from_q for b in layer) + model_bindings
    else:
        bindings = g.q_bindings + model.image_bindings + tuple(zip(model.z, model.image_to_model)) + model_bindings
    limits = model.limits.bindings if model.limits else ()
    phi_bar = casadi_function("phi_bar", [("q", g.q)], [model.phi_bar if model.phi_bar is not None else model.nf],
                              bindings=bindings + tuple(limits))
    q, qd = ca.SX.sym("q", g.nq), ca.SX.sym("qd", g.nq)
    if model.phi_bar is not None:
        total = phi_bar(q)
        if model.limits is not None:
            env = {s: q[i] for i, s in enumerate(g.q)}
            for b, definition in model.limits.bindings:
                env[b] = to_casadi(definition, env)
            total = total + to_casadi(model.limits.beta, env)
        phi = total / (1 + total)
    else:
        phi = phi_bar(q)
    grad = ca.gradient(phi, q)
    kd = ca.DM(np.array(spec.controller.Kd, dtype=float))
    u = -spec.controller.Kp * grad - ca.mtimes(kd, qd)
    if spec.controller.gravity_compensation:
        # + g(q), from the plant's same named intermediates
        from nfgen.dynamics import build_plant
        plant = build_plant(spec, g)
        env = {s: q[i] for i, s in enumerate(g.q)}
        for layer in plant.layers + plant.gravity_layers:
            for b, definition in layer:
                env[b] = to_casadi(definition, env)
        u = u + ca.vertcat(*[to_casadi(e, env) for e in plant.gravity])
    opts = {"cse": True}
    return [ca.Function(f"{prefix}_nf", [q, qd], [phi], opts), ca.Function(f"{prefix}_nf_gradient", [q, qd], [grad], opts),
            ca.Function(f"{prefix}_control", [q, qd], [u], opts)]


def formulations(model) -> tuple[str, ...]:
    """The formulations `fair_peer` can build for a model space: "chart" always, "angle" where the
    chart reads a circle differently from z."""
    return ("chart",) if model.chart_bindings is None else ("chart", "angle")
