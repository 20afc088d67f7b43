"""One value type for the polynomial invariants: :class:`LaurentPolynomial`.

A Laurent polynomial in one variable ``t`` with exact integer coefficients, whose exponents are
integers or half-integers (the Jones polynomial of a link with an even number of components
has half-integer exponents). :func:`knotgraph.alexander_polynomial` and
:func:`knotgraph.jones_polynomial` both return one.

It prints in KnotInfo's notation (``t^(-2)-t^(-1)+ 1-t+ t^2``: terms by increasing exponent,
``+ `` before a positive term after the first, ``*`` between a coefficient and ``t``, negative
and fractional exponents in parentheses), and :meth:`LaurentPolynomial.parse` reads that notation
back together with the other forms found in KnotInfo and LinkInfo (``47 + t^(-8) - 4/t^7``,
LinkInfo's Jones polynomials in ``x = t^(1/2)``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator, Mapping
from fractions import Fraction
from typing import TypeAlias

from knotgraph.exceptions import InputTypeError, InvalidArgumentError, InvalidCodeError

__all__ = ["Exponent", "LaurentPolynomial"]

Exponent: TypeAlias = int | Fraction
"""An exponent of ``t``: an integer or a half-integer (a :class:`~fractions.Fraction`)."""

Operand: TypeAlias = "LaurentPolynomial | int"


def _doubled(exponent: object) -> int:
    """Twice `exponent`, checking it is an integer or a half-integer."""
    if type(exponent) is int:
        return 2 * exponent
    if isinstance(exponent, Fraction):
        if exponent.denominator not in (1, 2):
            raise InvalidCodeError(
                f"exponent {exponent} is neither an integer nor a half-integer",
                rule="polynomial-exponent",
            )
        return int(2 * exponent)
    raise InputTypeError(
        f"an exponent must be an int or a Fraction, got {type(exponent).__name__} {exponent!r}"
    )


def _from_doubled(e2: int) -> Fraction:
    return Fraction(e2, 2)


class LaurentPolynomial:
    """An immutable Laurent polynomial in ``t`` with integer coefficients.

    Exponents are integers or half-integers; the zero coefficients are not stored, so two
    polynomials are equal exactly when they have the same terms.

    Parameters
    ----------
    terms : mapping of exponent to int, or str, default {}
        ``{exponent: coefficient}`` (exponents ``int`` or :class:`~fractions.Fraction` with
        denominator 1 or 2; repeated zero coefficients are dropped), or a string in KnotInfo's
        notation, read by :meth:`parse`.

    Raises
    ------
    InputTypeError
        For a coefficient that is not an ``int`` or an exponent that is neither ``int`` nor
        ``Fraction`` (also a ``TypeError``).
    InvalidCodeError
        For an exponent that is not a half-integer (rule ``"polynomial-exponent"``) or a string
        that is not a polynomial (rule ``"polynomial-text"``).

    Notes
    -----
    Equality, hashing and ordering look at the terms only. ``p == q`` is ``False`` for a ``q``
    that is not a :class:`LaurentPolynomial` (compare with ``LaurentPolynomial(...)``, or use
    :attr:`coefficients`). The order (``<``, ``sorted``) is a fixed total order for sorting and
    tables, *not* one compatible with arithmetic: the terms, lowest exponent first, compared as
    tuples ``(exponent, coefficient)``, a prefix before a longer sequence.

    Examples
    --------
    >>> p = LaurentPolynomial({-1: 1, 0: -1, 1: 1})
    >>> p
    LaurentPolynomial('t^(-1)-1+ t')
    >>> print(p * p)
    t^(-2)-2*t^(-1)+ 3-2*t+ t^2
    >>> p(2), p.normalised().coefficients
    (Fraction(3, 2), (1, -1, 1))
    >>> LaurentPolynomial.parse("t+ t^3-t^4") == LaurentPolynomial("t+ t^3-t^4")
    True
    """

    __slots__ = ("_hash", "_terms")

    _terms: tuple[tuple[int, int], ...]  # (2 * exponent, coefficient), exponents increasing
    _hash: int

    def __init__(
        self,
        terms: Mapping[int, int]
        | Mapping[Fraction, int]
        | Mapping[Exponent, int]
        | str
        | None = None,
    ) -> None:
        if isinstance(terms, str):
            self._set(LaurentPolynomial.parse(terms)._terms)
            return
        if terms is None:
            terms = {}
        if not isinstance(terms, Mapping):
            raise InputTypeError(
                "LaurentPolynomial takes a mapping {exponent: coefficient} or a string, got "
                f"{type(terms).__name__}"
            )
        self._set(self._collect((_doubled(e), c) for e, c in terms.items()))

    def _set(self, terms: tuple[tuple[int, int], ...]) -> None:
        object.__setattr__(self, "_terms", terms)
        object.__setattr__(self, "_hash", hash(("LaurentPolynomial", terms)))

    @staticmethod
    def _collect(pairs: Iterable[tuple[int, int]]) -> tuple[tuple[int, int], ...]:
        total: dict[int, int] = {}
        for e2, c in pairs:
            if type(c) is not int:
                raise InputTypeError(f"a coefficient must be an int, got {type(c).__name__} {c!r}")
            total[e2] = total.get(e2, 0) + c
        return tuple(sorted((e2, c) for e2, c in total.items() if c))

    @classmethod
    def _make(cls, terms: Iterable[tuple[int, int]]) -> LaurentPolynomial:
        """From ``(2 * exponent, coefficient)`` pairs, summing repeats."""
        out = cls.__new__(cls)
        out._set(cls._collect(terms))
        return out

    @classmethod
    def monomial(cls, exponent: Exponent = 0, coefficient: int = 1) -> LaurentPolynomial:
        """Return ``coefficient * t**exponent``.

        Examples
        --------
        >>> LaurentPolynomial.monomial(Fraction(-1, 2), 3)
        LaurentPolynomial('3*t^(-1/2)')
        """
        return cls._make([(_doubled(exponent), coefficient)])

    @classmethod
    def from_coefficients(cls, coefficients: Iterable[int], low: int = 0) -> LaurentPolynomial:
        """Return ``sum(c * t**(low + i))`` over the `coefficients` ``c``, ``i = 0, 1, ...``.

        Examples
        --------
        >>> print(LaurentPolynomial.from_coefficients((1, -3, 1), low=-1))
        t^(-1)-3+ t
        """
        return cls._make((2 * (low + i), c) for i, c in enumerate(coefficients))

    # -- reading ----------------------------------------------------------------------------

    @property
    def terms(self) -> tuple[tuple[Fraction, int], ...]:
        """The non-zero terms ``(exponent, coefficient)``, by increasing exponent."""
        return tuple((_from_doubled(e2), c) for e2, c in self._terms)

    def to_dict(self) -> dict[Fraction, int]:
        """The non-zero terms as ``{exponent: coefficient}``."""
        return {_from_doubled(e2): c for e2, c in self._terms}

    def coefficient(self, exponent: Exponent) -> int:
        """The coefficient of ``t**exponent`` (0 if absent)."""
        e2 = _doubled(exponent)
        return next((c for f, c in self._terms if f == e2), 0)

    @property
    def min_exponent(self) -> Fraction:
        """The lowest exponent with a non-zero coefficient (InvalidArgumentError for zero)."""
        if not self._terms:
            raise InvalidArgumentError("the zero polynomial has no exponents")
        return _from_doubled(self._terms[0][0])

    @property
    def max_exponent(self) -> Fraction:
        """The highest exponent with a non-zero coefficient (InvalidArgumentError for zero)."""
        if not self._terms:
            raise InvalidArgumentError("the zero polynomial has no exponents")
        return _from_doubled(self._terms[-1][0])

    @property
    def span(self) -> Fraction:
        """``max_exponent - min_exponent`` (0 for the zero polynomial)."""
        return _from_doubled(self._terms[-1][0] - self._terms[0][0]) if self._terms else Fraction(0)

    @property
    def coefficients(self) -> tuple[int, ...]:
        """The coefficients from :attr:`min_exponent` up in steps of 1 (``()`` for zero).

        Raises ``ValueError`` when the exponents are not all congruent modulo 1 (a half-integer
        next to an integer exponent).
        """
        if not self._terms:
            return ()
        low = self._terms[0][0]
        if any((e2 - low) % 2 for e2, _ in self._terms):
            raise InvalidArgumentError(f"{self} mixes integer and half-integer exponents")
        dense = [0] * ((self._terms[-1][0] - low) // 2 + 1)
        for e2, c in self._terms:
            dense[(e2 - low) // 2] = c
        return tuple(dense)

    def __iter__(self) -> Iterator[tuple[Fraction, int]]:
        return iter(self.terms)

    def __len__(self) -> int:
        return len(self._terms)

    def __bool__(self) -> bool:
        return bool(self._terms)

    # -- comparison ---------------------------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, LaurentPolynomial):
            return NotImplemented
        return self._terms == other._terms

    def __hash__(self) -> int:
        return self._hash

    def _key(
        self, other: object
    ) -> tuple[tuple[tuple[int, int], ...], tuple[tuple[int, int], ...]]:
        if not isinstance(other, LaurentPolynomial):
            raise InputTypeError(
                f"LaurentPolynomial is ordered only against LaurentPolynomial, not "
                f"{type(other).__name__}"
            )
        return self._terms, other._terms

    def __lt__(self, other: object) -> bool:
        a, b = self._key(other)
        return a < b

    def __le__(self, other: object) -> bool:
        a, b = self._key(other)
        return a <= b

    def __gt__(self, other: object) -> bool:
        a, b = self._key(other)
        return a > b

    def __ge__(self, other: object) -> bool:
        a, b = self._key(other)
        return a >= b

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"LaurentPolynomial is immutable (cannot set {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"LaurentPolynomial is immutable (cannot delete {name!r})")

    def __reduce__(self) -> tuple[type[LaurentPolynomial], tuple[dict[Fraction, int]]]:
        return (LaurentPolynomial, (self.to_dict(),))

    # -- arithmetic ---------------------------------------------------------------------------

    @staticmethod
    def _coerce(other: object) -> LaurentPolynomial | None:
        if isinstance(other, LaurentPolynomial):
            return other
        if type(other) is int:
            return LaurentPolynomial._make([(0, other)])
        return None

    def __add__(self, other: Operand) -> LaurentPolynomial:
        q = self._coerce(other)
        if q is None:
            return NotImplemented
        return self._make([*self._terms, *q._terms])

    __radd__ = __add__

    def __neg__(self) -> LaurentPolynomial:
        return self._make((e2, -c) for e2, c in self._terms)

    def __pos__(self) -> LaurentPolynomial:
        return self

    def __sub__(self, other: Operand) -> LaurentPolynomial:
        q = self._coerce(other)
        if q is None:
            return NotImplemented
        return self + (-q)

    def __rsub__(self, other: Operand) -> LaurentPolynomial:
        q = self._coerce(other)
        if q is None:
            return NotImplemented
        return q + (-self)

    def __mul__(self, other: Operand) -> LaurentPolynomial:
        q = self._coerce(other)
        if q is None:
            return NotImplemented
        return self._make((e + f, c * d) for e, c in self._terms for f, d in q._terms)

    __rmul__ = __mul__

    def __pow__(self, power: int) -> LaurentPolynomial:
        if type(power) is not int:
            return NotImplemented
        if power < 0:
            if len(self._terms) != 1 or abs(self._terms[0][1]) != 1:
                raise InvalidArgumentError(f"only a unit +-t^k has an inverse; {self} has none")
            e2, c = self._terms[0]
            return self._make([(e2 * power, c if power % 2 else 1)])
        result, base = self._make([(0, 1)]), self
        while power:
            if power & 1:
                result = result * base
            base, power = base * base, power >> 1
        return result

    def __call__(self, value: int | Fraction | float | complex) -> int | Fraction | float | complex:
        """Evaluate at ``t = value``.

        Exact (``int`` or :class:`~fractions.Fraction`) for an ``int`` or ``Fraction`` value
        when the exponents are integers; half-integer exponents use ``value ** 0.5`` (the
        principal square root, a ``float`` or ``complex``) unless `value` is the square of a
        rational, whose non-negative root is then used exactly. ``ZeroDivisionError`` at 0
        with a negative exponent.
        """
        if not self._terms:
            return 0
        if isinstance(value, bool) or not isinstance(value, int | Fraction | float | complex):
            raise InputTypeError(f"cannot evaluate at {type(value).__name__} {value!r}")
        if all(e2 % 2 == 0 for e2, _ in self._terms):
            root: int | Fraction | float | complex = value
            step = 2
        else:
            root = _exact_root(value) if isinstance(value, int | Fraction) else value**0.5
            step = 1
        total: int | Fraction | float | complex = 0
        for e2, c in self._terms:
            k = e2 // step
            if isinstance(root, int) and k < 0:
                total += c * Fraction(1, root**-k)
            else:
                total += c * root**k
        if isinstance(total, Fraction) and total.denominator == 1:
            return int(total)
        return total

    # -- invariants-specific ------------------------------------------------------------------

    def mirror(self) -> LaurentPolynomial:
        """``p(1/t)``: the Jones polynomial of the mirror image, for instance.

        Examples
        --------
        >>> print(LaurentPolynomial("t+ t^3-t^4").mirror())
        -t^(-4)+ t^(-3)+ t^(-1)
        """
        return self._make((-e2, c) for e2, c in self._terms)

    def normalised(self) -> LaurentPolynomial:
        """The canonical representative of ``p`` up to the units ``+-t**k``.

        The one with lowest exponent 0 and a positive coefficient there (KnotInfo's form of the
        Alexander polynomial, ``1-t+ t^2``); zero stays zero. Two polynomials differ by a unit
        exactly when their normalisations are equal.

        Examples
        --------
        >>> print(LaurentPolynomial("-t^(-1)+ 3-t").normalised())
        1-3*t+ t^2
        """
        if not self._terms:
            return self
        low, sign = self._terms[0][0], 1 if self._terms[0][1] > 0 else -1
        return self._make((e2 - low, sign * c) for e2, c in self._terms)

    # -- text ---------------------------------------------------------------------------------

    def __str__(self) -> str:
        return self.format()

    def format(self, variable: str = "t") -> str:
        """KnotInfo's notation in `variable` (``str(p)`` is ``p.format("t")``).

        Examples
        --------
        >>> LaurentPolynomial({-2: 1, 1: -3, 2: 1}).format("q")
        'q^(-2)-3*q+ q^2'
        """
        if not self._terms:
            return "0"
        parts: list[str] = []
        for i, (e2, c) in enumerate(self._terms):
            sign = "-" if c < 0 else ("" if i == 0 else "+ ")
            magnitude = abs(c)
            if e2 == 0:
                body = str(magnitude)
            else:
                exponent = _from_doubled(e2)
                if exponent == 1:
                    power = variable
                elif exponent.denominator == 1 and exponent > 0:
                    power = f"{variable}^{exponent}"
                else:
                    power = f"{variable}^({exponent})"
                body = power if magnitude == 1 else f"{magnitude}*{power}"
            parts.append(sign + body)
        return "".join(parts)

    def __repr__(self) -> str:
        return f"LaurentPolynomial({str(self)!r})"

    @classmethod
    def parse(cls, text: str, *, variable: str = "t", half: bool = False) -> LaurentPolynomial:
        """Read a polynomial in KnotInfo's or LinkInfo's notation.

        Accepts sums of terms ``c``, ``c*t``, ``c*t^k``, ``c*t^(k)``, ``c*t^(p/q)``, ``c/t``,
        ``c/t^k`` with optional signs and spaces (``"47 + t^(-8) - 4/t^7 - 37*t"``).

        Parameters
        ----------
        text : str
            The polynomial.
        variable : str, default "t"
            The variable's name (LinkInfo writes its Jones polynomials in ``x``).
        half : bool, default False
            Halve each exponent: the variable is ``t**(1/2)``, as LinkInfo's ``x``.

        Raises
        ------
        InvalidCodeError
            For text that is not such a polynomial (rule ``"polynomial-text"``) or an exponent
            that is not a half-integer (rule ``"polynomial-exponent"``).

        Examples
        --------
        >>> print(LaurentPolynomial.parse("-x^(-5)-x^(-1)", variable="x", half=True))
        -t^(-5/2)-t^(-1/2)
        """
        if not isinstance(text, str):
            raise InputTypeError(f"parse takes a str, got {type(text).__name__}")
        if not re.fullmatch(r"[A-Za-z]", variable):
            raise InputTypeError(f"a variable is one letter, got {variable!r}")
        compact = re.sub(r"\s*([+-])\s*", r"\1", text.strip())  # spaces around signs only
        v = re.escape(variable)
        exponent = r"(?:\^(?:\((-?\d+(?:/\d+)?)\)|(-?\d+)))?"
        term = re.compile(rf"([+-]?)(?:(\d*)\*?{v}{exponent}|(\d*)/{v}{exponent}|(\d+))")
        if not compact:
            raise InvalidCodeError("an empty string is no polynomial", rule="polynomial-text")
        pairs: list[tuple[int, int]] = []
        pos = 0
        while pos < len(compact):
            match = term.match(compact, pos)
            if match is None or match.end() == pos or (pos and not match.group(1)):
                raise InvalidCodeError(
                    f"cannot read {text!r} as a polynomial in {variable} "
                    f"(at character {pos}: {compact[pos : pos + 12]!r})",
                    rule="polynomial-text",
                )
            sign = -1 if match.group(1) == "-" else 1
            up, up_p, up_i, down, down_p, down_i, constant = match.groups()[1:]
            if constant is not None:
                coefficient, power = int(constant), Fraction(0)
            elif up is not None:
                coefficient = int(up) if up else 1
                written = up_p or up_i
                power = Fraction(written) if written else Fraction(1)
            else:
                coefficient = int(down) if down else 1
                written = down_p or down_i
                power = -(Fraction(written) if written else Fraction(1))
            if half:
                power /= 2
            pairs.append((_doubled(power), sign * coefficient))
            pos = match.end()
        return cls._make(pairs)


def _exact_root(value: int | Fraction) -> int | Fraction | float | complex:
    """The non-negative rational square root of `value` if there is one, else ``value**0.5``."""
    q = Fraction(value)
    if q >= 0:
        num, den = _isqrt_exact(q.numerator), _isqrt_exact(q.denominator)
        if num is not None and den is not None:
            return num if den == 1 else Fraction(num, den)
    return complex(value) ** 0.5 if q < 0 else float(q) ** 0.5


def _isqrt_exact(n: int) -> int | None:
    r = math.isqrt(n)
    return r if r * r == n else None
