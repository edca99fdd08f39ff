"""A hand-written C gradient of the box-torus NF (36)-(38), the bar nfgen's model_nf_gradient is
measured against: one reciprocal per box coordinate and, for a coupled K, one square root (with a
diagonal K, f_i enters only as f_i^2 and f_i f'_i, so none), one sine and cosine pair per angle
(1 - cos x = 2 sin^2(x/2) and sin x = 2 sin(x/2) cos(x/2)), and one division for sigma' = 1 / (1 + phi)^2.
Written as an engineer would for fixed n, m, K, kappa and goal; not used by generated code.
"""

from __future__ import annotations


def hand_gradient_c(name: str, n: int, m: int, K, kappa, z_goal) -> str:
    """C99 source of ``int NAME(const double *z, double *grad)`` (0, or 1 outside the model space)."""
    lit = lambda v: repr(float(v))  # noqa: E731
    diagonal = all(K[i][j] == 0 for i in range(n) for j in range(n) if i != j)
    lines = [f"static int {name}(const double *z, double *grad)", "{",
             f"    static const double K[{n * n}] = {{ {', '.join(lit(v) for row in K for v in row)} }};",
             f"    static const double goal[{n + m}] = {{ {', '.join(lit(v) for v in z_goal)} }};"]
    if m:
        lines.append(f"    static const double kappa[{m}] = {{ {', '.join(lit(v) for v in kappa)} }};")
    lines += [f"    double f[{n}], df[{n}], s[{max(m, 1)}], c[{max(m, 1)}], phi = 0.0, t;",
              "    int i, j;",
              f"    for (i = 0; i < {n}; ++i) {{",
              "        const double d = (1.0 - z[i]) * (1.0 + z[i]);",
              "        double r;",
              "        if (!(d > 0.0)) {",
              "            return 1;",
              "        }"]
    if diagonal:
        # K diagonal: f_i enters only as f_i^2 and f_i f'_i, so r = 1 / (1 - z_i^2) and no root
        lines += ["        r = 1.0 / d;",
                  "        f[i] = z[i] - goal[i];",
                  f"        df[i] = K[i * {n + 1}] * f[i] * (1.0 - z[i] * goal[i]) * r * r;",
                  f"        phi += 0.5 * K[i * {n + 1}] * f[i] * f[i] * r;",
                  "    }",
                  "    (void)j;"]
    else:
        lines += ["        r = 1.0 / sqrt(d);",
                  "        f[i] = (z[i] - goal[i]) * r;",
                  "        df[i] = (1.0 - z[i] * goal[i]) * r * r * r;",
                  "    }",
                  f"    for (i = 0; i < {n}; ++i) {{",
                  "        double kf = 0.0;",
                  f"        for (j = 0; j < {n}; ++j) {{",
                  f"            kf += K[i * {n} + j] * f[j];",
                  "        }",
                  "        df[i] *= kf;",
                  "        phi += 0.5 * f[i] * kf;",
                  "    }"]
    if m:
        lines += [f"    for (j = 0; j < {m}; ++j) {{",
                  f"        const double h = 0.5 * (z[{n} + j] - goal[{n} + j]);",
                  "        s[j] = sin(h);",
                  "        c[j] = cos(h);",
                  "        phi += 2.0 * kappa[j] * s[j] * s[j];",
                  "    }"]
    lines += ["    t = 1.0 / ((1.0 + phi) * (1.0 + phi));",
              f"    for (i = 0; i < {n}; ++i) {{",
              "        grad[i] = t * df[i];",
              "    }"]
    if m:
        lines += [f"    for (j = 0; j < {m}; ++j) {{",
                  f"        grad[{n} + j] = t * 2.0 * kappa[j] * s[j] * c[j];",
                  "    }"]
    else:
        lines += ["    (void)s;", "    (void)c;"]
    lines += ["    return 0;", "}", ""]
    return "\n".join(lines)
