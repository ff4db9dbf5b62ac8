"""The membership shapes and fuzzy operators in C99, for :mod:`fuzzyengine.interop.c_export`.

Each entry is the body of a ``static double`` function, written from the shape's scalar twin
(:mod:`fuzzyengine.fuzzy.shapes`; for fuzzylite's curves, whose twin is their kernel on one
point, from the kernel) or the operator's formula (:mod:`fuzzyengine.fuzzy.norms`) with the
same arithmetic in the same order, clipping and limits at infinite inputs included, so the C
numbers are Python's to rounding (the same where both round correctly: +, -, *, /, sqrt; the C
library's exp, cos and pow may differ from numpy's in the last bit).  A shape's function is
``double NAME(double x, const double *p, double h)`` with ``p`` its parameters in declared
order and ``h`` its height; NaN inputs never reach it (the caller handles them first).  A
``discrete`` term's points come as ``x1, y1, x2, y2, ...`` ended by a NaN (the exporter adds
one after the longest list of a group, whose shorter lists the compiler pads with NaN).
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
    "s_shape": """
    double u;
    if (x <= p[0]) return 0.0;
    if (x >= p[1]) return h;
    if (x <= 0.5 * (p[0] + p[1])) {
        u = (x - p[0]) / (p[1] - p[0]);
        return h * (2.0 * (u * u));
    }
    u = (x - p[1]) / (p[1] - p[0]);
    return h * (1.0 - 2.0 * (u * u));""",
    "z_shape": """
    double u;
    if (x <= p[0]) return h;
    if (x >= p[1]) return 0.0;
    if (x < 0.5 * (p[0] + p[1])) {
        u = (x - p[0]) / (p[1] - p[0]);
        return h * (1.0 - 2.0 * (u * u));
    }
    u = (x - p[1]) / (p[1] - p[0]);
    return h * (2.0 * (u * u));""",
    "pi_shape": """
    double s = 0.0, z = 0.0, u;
    if (x >= p[1]) {
        s = 1.0;
    } else if (x > p[0] && x <= 0.5 * (p[0] + p[1])) {
        u = (x - p[0]) / (p[1] - p[0]);
        s = 2.0 * (u * u);
    } else if (x > p[0]) {
        u = (x - p[1]) / (p[1] - p[0]);
        s = 1.0 - 2.0 * (u * u);
    }
    if (x <= p[2]) {
        z = 1.0;
    } else if (x < 0.5 * (p[2] + p[3])) {
        u = (x - p[2]) / (p[3] - p[2]);
        z = 1.0 - 2.0 * (u * u);
    } else if (x < p[3]) {
        u = (x - p[3]) / (p[3] - p[2]);
        z = 2.0 * (u * u);
    }
    return h * (s * z);""",
    "spike": """
    return h * exp(-fabs(10.0 / p[1] * (x - p[0])));""",
    "cosine": """
    if (x < p[0] - 0.5 * p[1] || x > p[0] + 0.5 * p[1]) return 0.0;
    return h * (0.5 * (1.0 + cos(2.0 / p[1] * 3.141592653589793 * (x - p[0]))));""",
    "concave": """
    if (p[0] <= p[1] && x < p[1]) return h * ((p[1] - p[0]) / (2.0 * p[1] - p[0] - x));
    if (p[0] >= p[1] && x > p[1]) return h * ((p[0] - p[1]) / (p[0] - 2.0 * p[1] + x));
    return h;""",
    "semi_ellipse": """
    double r = (p[1] - p[0]) / 2.0, d = x - (p[0] + r), q = r * r - d * d;
    if (x < p[0] || x > p[1]) return 0.0;
    return h * (sqrt(q > 0.0 ? q : 0.0) / r);""",
    "arc": """
    double r = fabs(p[1] - p[0]), d = x - p[1], q = r * r - d * d;
    int up = p[0] < p[1];
    if (up ? (p[0] <= x && x <= p[1]) : (p[1] <= x && x <= p[0]))
        return h * (sqrt(q > 0.0 ? q : 0.0) / r);
    return (up ? x > p[1] : x < p[1]) ? h : 0.0;""",
    "sigmoid_difference": """
    double a = 1.0 / (1.0 + exp(-p[1] * (x - p[0]))), b = 1.0 / (1.0 + exp(-p[2] * (x - p[3])));
    return h * fabs(a - b);""",
    "sigmoid_product": """
    double a = 1.0 / (1.0 + exp(-p[1] * (x - p[0]))), b = 1.0 / (1.0 + exp(-p[2] * (x - p[3])));
    return h * (a * b);""",
    "gaussian_product": """
    double a = 1.0, b = 1.0, z;
    if (x < p[0]) {
        z = (x - p[0]) / p[1];
        a = exp(-0.5 * (z * z));
    }
    if (x > p[2]) {
        z = (x - p[2]) / p[3];
        b = exp(-0.5 * (z * z));
    }
    return h * (a * b);""",
    "binary": """
    return ((p[1] > p[0] && x >= p[0]) || (p[1] < p[0] && x <= p[0])) ? h : 0.0;""",
    "discrete": """
    int n = 0, j = 0;
    while (!isnan(p[2 * n])) n++;
    if (x <= p[0]) return h * p[1];
    if (x >= p[2 * (n - 1)]) return h * p[2 * n - 1];
    while (x >= p[2 * (j + 1)]) j++;
    return h * ((p[2 * j + 3] - p[2 * j + 1]) / (p[2 * j + 2] - p[2 * j]) * (x - p[2 * j])
                + p[2 * j + 1]);""",
}
"""Input shapes by name: the function body."""

INVERSES: dict[str, str] = {
    "ramp": "return p[0] + (p[1] - p[0]) * y / h;",
    "right_shoulder": "return p[0] + (p[1] - p[0]) * y / h;",
    "left_shoulder": "return p[1] + (p[0] - p[1]) * y / h;",
    "sigmoid": "return p[0] + log(h / y - 1.0) / -p[1];",
    "s_shape": ("return y <= h / 2.0 ? p[0] + (p[1] - p[0]) * sqrt(y / (2.0 * h))\n"
                "                    : p[1] - (p[1] - p[0]) * sqrt((h - y) / (2.0 * h));"),
    "z_shape": ("return y <= h / 2.0 ? p[1] - (p[1] - p[0]) * sqrt(y / (2.0 * h))\n"
                "                    : p[0] + (p[1] - p[0]) * sqrt((h - y) / (2.0 * h));"),
    "concave": "return h * (p[0] - p[1]) / y + 2.0 * p[1] - p[0];",
    "arc": ("double r = p[1] - p[0], d = y * r / h, q = r * r - d * d;\n"
            "    return p[1] + (p[0] < p[1] ? -1.0 : 1.0) * sqrt(q > 0.0 ? q : 0.0);"),
}
"""Inverses of the monotonic output shapes, for Tsukamoto: ``double f(double y, const double
*p, double h)``, the x at which the term's membership is ``y`` (``Shape.inverse``)."""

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
