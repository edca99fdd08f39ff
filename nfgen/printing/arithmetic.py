"""SymPy's own printing of sums and products, at a fraction of its cost.

Printing was about a fifth of a spec's generation time, and most of it was SymPy deciding the
same things again and again: which print method an expression's class takes (a walk of its
MRO per node), and the precedence of each factor and term (for a product, `-expr` is built to
ask whether a minus sign can be extracted), several times per node.  `ArithmeticPrinting`
keeps SymPy's rules and texts exactly (`_print_Add` is `StrPrinter`'s, `_print_Mul`
`CodePrinter`'s, line for line) and remembers those answers: the method per class, the
precedence per expression, the order of a product's factors; a sum's terms it orders without
evalf of their coefficients (`ordered_terms`).  tests/test_printing_kernel.py holds it to the stock printers'
text on every expression of the committed specs and on random ones.
"""

from __future__ import annotations

from functools import lru_cache

from sympy import Add, Mul, Pow, S
from sympy.core.exprtools import decompose_power
from sympy.core.function import AppliedUndef, Function, UndefinedFunction
from sympy.core.mul import _keep_coeff
from sympy.core.numbers import Number, NumberSymbol
from sympy.core.sorting import default_sort_key
from sympy.printing.precedence import PRECEDENCE, precedence as _sympy_precedence


@lru_cache(maxsize=1 << 17)
def precedence(item) -> int:
    """SymPy's `precedence`, remembered (an expression's precedence never changes)."""
    return _sympy_precedence(item)


@lru_cache(maxsize=1 << 17)
def _ordered_factors(expr) -> tuple:
    """SymPy's `Mul.as_ordered_factors` (the printers' order of a product's factors), remembered:
    every target prints the same products."""
    return tuple(expr.as_ordered_factors())


def _method_name(printer_type: type, expr_type: type) -> str | None:
    """The print method SymPy's `Printer._print` would dispatch ``expr_type`` to (its MRO walk,
    with its exceptions for undefined and renamed functions), or None for its emptyPrinter."""
    classes = expr_type.__mro__
    if AppliedUndef in classes:
        classes = classes[classes.index(AppliedUndef):]
    if UndefinedFunction in classes:
        classes = classes[classes.index(UndefinedFunction):]
    if Function in classes:
        i = classes.index(Function)
        classes = tuple(c for c in classes[:i] if c.__name__ == classes[0].__name__
                        or c.__name__.endswith("Base")) + classes[i:]
    for cls in classes:
        name = "_print_" + cls.__name__
        if hasattr(printer_type, name):
            return name
    return None


def _complex(number) -> complex:
    """complex(number) as SymPy computes it (evalf to 53 bits, then float), without evalf for the
    numbers a kernel holds: a Float of 53 bits and a Rational convert exactly so (evalf rounds
    p/q to the nearest double, as Python's p / q does)."""
    if number.is_Float and number._prec == 53:
        return complex(float(number))
    if number.is_Rational:
        return complex(number.p / number.q)
    return complex(number)


def ordered_terms(expr, order=None) -> list:
    """`Expr.as_ordered_terms(order)` (the order the printers write a sum's terms in), with the
    terms' numeric coefficients converted without SymPy's evalf (`_complex`); the rest is SymPy's
    code: its special case of a positive number plus a negative multiple, `Expr.as_terms` and
    its sort key."""
    if order is None and expr.is_Add:
        key = lambda x: not isinstance(x, (Number, NumberSymbol))     # noqa: E731
        add_args = sorted(Add.make_args(expr), key=key)
        if len(add_args) == 2 and isinstance(add_args[0], (Number, NumberSymbol)) and isinstance(add_args[1], Mul):
            mul_args = sorted(Mul.make_args(add_args[1]), key=key)
            if (len(mul_args) == 2 and isinstance(mul_args[0], Number) and add_args[0].is_positive
                    and mul_args[0].is_negative):
                return add_args
    key, reverse = expr._parse_order(order)
    terms, gens = [], set()
    for term in Add.make_args(expr):
        if term.is_Order:
            return expr.as_ordered_terms(order)          # SymPy's own handling of O(x) terms
        coeff, rest = term.as_coeff_Mul()
        coeff = _complex(coeff)
        cpart, ncpart = {}, []
        if rest is not S.One:
            for factor in Mul.make_args(rest):
                if factor.is_number:
                    try:
                        coeff *= complex(factor)
                    except (TypeError, ValueError):
                        pass
                    else:
                        continue
                if factor.is_commutative:
                    base, exp = decompose_power(factor)
                    cpart[base] = exp
                    gens.add(base)
                else:
                    ncpart.append(factor)
        terms.append((term, ((coeff.real, coeff.imag), cpart, tuple(ncpart))))
    indices = {g: i for i, g in enumerate(sorted(gens, key=default_sort_key))}
    data = []
    for term, (coeff, cpart, ncpart) in terms:
        monom = [0] * len(indices)
        for base, exp in cpart.items():
            monom[indices[base]] = exp
        data.append((term, (coeff, tuple(monom), ncpart)))
    return [term for term, _ in sorted(data, key=key, reverse=reverse)]


#: (printer class, expression class) -> the name of its print method (None: emptyPrinter)
_DISPATCH: dict[tuple[type, type], str | None] = {}


class ArithmeticPrinting:
    """Mixin of the expression printers (before SymPy's printer classes in the MRO)."""

    def _print(self, expr, **kwargs) -> str:
        """`Printer._print` with its dispatch remembered per (printer class, expression class);
        an object that prints itself (the printer's ``printmethod``) goes SymPy's way."""
        if self.printmethod and hasattr(expr, self.printmethod):
            return super()._print(expr, **kwargs)
        key = (type(self), type(expr))
        if key not in _DISPATCH:
            _DISPATCH[key] = _method_name(*key)
        name = _DISPATCH[key]
        self._print_level += 1
        try:
            return getattr(self, name)(expr, **kwargs) if name is not None else self.emptyPrinter(expr)
        finally:
            self._print_level -= 1

    def parenthesize(self, item, level, strict=False):
        p = precedence(item)
        if p < level or (not strict and p <= level):
            return "(%s)" % self._print(item)
        return self._print(item)

    def _print_Add(self, expr, order=None):
        terms = self._as_ordered_terms(expr, order=order)
        prec = precedence(expr)
        out = []
        for term in terms:
            t = self._print(term)
            if t.startswith('-') and not term.is_Add:
                sign = "-"
                t = t[1:]
            else:
                sign = "+"
            if precedence(term) < prec or term.is_Add:
                out.extend([sign, "(%s)" % t])
            else:
                out.extend([sign, t])
        sign = out.pop(0)
        if sign == '+':
            sign = ""
        return sign + ' '.join(out)

    def _print_Mul(self, expr, **kwargs):
        if expr in getattr(self, "math_macros", ()):     # C's M_PI and the like: its own way
            return super()._print_Mul(expr, **kwargs)
        prec = precedence(expr)
        c, e = expr.as_coeff_Mul()
        if c.is_extended_negative:          # c < 0 for the Number it is, without sympifying 0
            expr = _keep_coeff(-c, e)
            sign = "-"
        else:
            sign = ""
        a = []          # the factors of the numerator
        b = []          # those of the denominator
        pow_paren = []  # powers with exponent -1 of a product
        args = _ordered_factors(expr) if self.order not in ('old', 'none') else Mul.make_args(expr)
        for item in args:
            if item.is_commutative and item.is_Pow and item.exp.is_Rational and item.exp.is_negative:
                if item.exp != -1:
                    b.append(Pow(item.base, -item.exp, evaluate=False))
                else:
                    if len(item.args[0].args) != 1 and isinstance(item.base, Mul):
                        pow_paren.append(item)
                    b.append(Pow(item.base, -item.exp))
            else:
                a.append(item)
        a = a or [S.One]
        if len(a) == 1 and sign == "-":
            a_str = [self.parenthesize(a[0], 0.5 * (PRECEDENCE["Pow"] + PRECEDENCE["Mul"]))]
        else:
            a_str = [self.parenthesize(x, prec) for x in a]
        b_str = [self.parenthesize(x, prec) for x in b]
        for item in pow_paren:
            if item.base in b:
                b_str[b.index(item.base)] = "(%s)" % b_str[b.index(item.base)]
        if not b:
            return sign + '*'.join(a_str)
        if len(b) == 1:
            return sign + '*'.join(a_str) + "/" + b_str[0]
        return sign + '*'.join(a_str) + "/(%s)" % '*'.join(b_str)
