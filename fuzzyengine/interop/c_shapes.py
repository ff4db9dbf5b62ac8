"""The membership shapes and fuzzy operators in C99, for :mod:`fuzzyengine.interop.c_export`.

Each entry is the body of a ``static double`` function, written from the shape's scalar twin
(:mod:`fuzzyengine.fuzzy.shapes`) or the operator's formula (:mod:`fuzzyengine.fuzzy.norms`)
with the same arithmetic in the same order, so the C numbers are Python's to rounding (the
same where both round correctly: +, -, *, /, sqrt).  A shape's function is
``double NAME(double x, const double *p, double h)`` with ``p`` its parameters in declared
order and ``h`` its height; NaN inputs never reach it (the caller handles them first).
"""

from __future__ import annotations

SHAPES: dict[str, str] = {
    "triangle": """
    if (x < p[0] || x > p[2]) return 0.0;
    if (x == p[1]) return h;
    return h * (x < p[1] ? (x - p[0]) / (p[1] - p[0]) : (p[2] - x) / (p[2] - p[1]));""",
    "trapezoid": """
    if (x < p[0] || x > p[3]) return 0.0;
    if (p[1] <= x && x <= p[2]) return h;
    return h * (x < p[1] ? (x - p[0]) / (p[1] - p[0]) : (p[3] - x) / (p[3] - p[2]));""",
    "left_shoulder": """
    if (x <= p[0]) return h;
    return x >= p[1] ? 0.0 : h * ((p[1] - x) / (p[1] - p[0]));""",
    "right_shoulder": """
    if (x <= p[0]) return 0.0;
    return x >= p[1] ? h : h * ((x - p[0]) / (p[1] - p[0]));""",
    "gaussian": """
    double z = (x - p[0]) / p[1];
    return h * exp(-0.5 * (z * z));""",
    "bell": """
    double u = fabs((x - p[0]) / p[1]);
    if (u == 0.0 && p[2] < 0.0) return 0.0;
    return h * (1.0 / (1.0 + pow(u, 2.0 * p[2])));""",
    "sigmoid": """
    double z = p[1] != 0.0 ? -p[1] * (x - p[0]) : 0.0;
    return z > 709.0 ? 0.0 : h * (1.0 / (1.0 + exp(z)));""",
    "ramp": """
    int up = p[0] < p[1];
    if (up ? x >= p[1] : x <= p[1]) return h;
    if (up ? x > p[0] : x < p[0]) return h * ((x - p[0]) / (p[1] - p[0]));
    return 0.0;""",
    "rectangle": """
    return (p[0] <= x && x <= p[1]) ? h : 0.0;""",
    "singleton": """
    return x == p[0] ? h : 0.0;""",
}
"""Input shapes by name: the function body."""

TNORMS: dict[str, str] = {
    "min": "return a < b ? a : b;",
    "product": "return a * b;",
    "bounded_difference": "double d = a + b - 1.0; return d > 0.0 ? d : 0.0;",
    "drastic_product": "return (a > b ? a : b) == 1.0 ? (a < b ? a : b) : 0.0;",
    "einstein_product": "return (a * b) / (2.0 - (a + b - a * b));",
    "hamacher_product": "return a + b != 0.0 ? (a * b) / (a + b - a * b) : 0.0;",
    "nilpotent_minimum": "return a + b > 1.0 ? (a < b ? a : b) : 0.0;",
}
"""T-norms ``double f(double a, double b)``: conjunction and implication."""

SNORMS: dict[str, str] = {
    "max": "return a > b ? a : b;",
    "probabilistic_sum": "return a + b - a * b;",
    "bounded_sum": "double s = a + b; return s < 1.0 ? s : 1.0;",
    "drastic_sum": "return (a < b ? a : b) == 0.0 ? (a > b ? a : b) : 1.0;",
    "einstein_sum": "return (a + b) / (1.0 + a * b);",
    "hamacher_sum": ("if (a * b == 1.0) return 1.0;\n"
                     "    if ((a > b ? a : b) >= 0.5) return 1.0 - (1.0 - a) * (1.0 - b) / (1.0 - a * b);\n"
                     "    return (a + b - 2.0 * a * b) / (1.0 - a * b);"),
    "nilpotent_maximum": "return a + b < 1.0 ? (a > b ? a : b) : 1.0;",
    "normalized_sum": "double s = a + b; return s / (s > 1.0 ? s : 1.0);",
    "unbounded_sum": "return a + b;",
}
"""S-norms ``double f(double a, double b)``: disjunction and aggregation."""

HEDGES: dict[str, str] = {
    "not": "return 1.0 - x;",
    "very": "return x * x;",
    "somewhat": "return sqrt(x);",
    "extremely": "return x <= 0.5 ? 2.0 * x * x : 1.0 - 2.0 * (1.0 - x) * (1.0 - x);",
    "seldom": "return x <= 0.5 ? sqrt(0.5 * x) : 1.0 - sqrt(0.5 * (1.0 - x));",
}
"""Hedges ``double f(double x)``."""
