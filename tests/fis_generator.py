"""Random MATLAB .fis files that both fuzzyengine's ``octave`` dialect and Octave's
fuzzy-logic-toolkit evaluate: every MF type, norm, defuzzifier and hedge code they share.

``random_fis(rng, name)`` is the text of one system, names with hyphens and dots included
(so the identifier mapping is exercised); ``ranges(text)`` the input ranges to draw rows in.
"""

from __future__ import annotations

import re

import numpy as np

TNORMS = ("min", "prod", "algebraic_product", "einstein_product", "hamacher_product",
          "bounded_difference")
SNORMS = ("max", "algebraic_sum", "bounded_sum", "einstein_sum", "hamacher_sum")
"""The norms both know (fuzzyengine refuses the toolkit's n-ary drastic ones)."""
MAMDANI_DEFUZZ = ("centroid", "mom", "som", "lom")
SUGENO_DEFUZZ = ("wtaver", "wtsum")
MFS = ("trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "dsigmf", "psigmf", "pimf",
       "smf", "zmf")
PREMISE_HEDGES = (0.0, 0.0, 0.05, 0.1, 0.2, 0.4, 0.8, 0.3, 0.15, 0.07)
"""Fractions of a premise code: exponents 0.5, 1, 2, 4, 8 (very, somewhat) and 3, 1.5, 0.7
(the power hedge; Octave: round(100 f)/10)."""
SUGENO_HEDGES = (0.0, 0.0, 0.05, 0.2, 0.4, 0.3, 0.15, 0.07)
"""Fractions of a Sugeno conclusion: the degree to the power 2, 1/2, 1/4, 1/3, 1/1.5, 1/0.7."""
NAMES = ("Low-Level", "Mid.Level", "High", "2nd", "if", "a-b", "a_b", "Very-High")
"""Term names: hyphens, a dot, a digit first, a keyword, two that map alike (Octave's readfis
splits names at spaces, so none has one)."""


def _params(rng: np.random.Generator, kind: str, low: float, high: float) -> list[float]:
    """Valid parameters of ``kind`` within (a margin around) [low, high]."""
    span = high - low

    def points(n: int) -> list[float]:
        return sorted(float(v) for v in rng.uniform(low - 0.1 * span, high + 0.1 * span, n))

    def width() -> float:
        return float(rng.uniform(0.05, 0.4) * span)

    slope = float(rng.uniform(2, 20) / span) * (1 if rng.random() < 0.5 else -1)
    centre = float(rng.uniform(low, high))
    return {
        "trimf": lambda: points(3), "trapmf": lambda: points(4), "pimf": lambda: points(4),
        "smf": lambda: points(2), "zmf": lambda: points(2),
        "gaussmf": lambda: [width(), centre],
        "gauss2mf": lambda: (lambda c: [width(), c[0], width(), c[1]])(points(2)),
        "gbellmf": lambda: [width(), float(rng.integers(1, 5)), centre],  # Octave: b whole
        "sigmf": lambda: [slope, centre],
        "dsigmf": lambda: (lambda c: [abs(slope), c[0], abs(slope), c[1]])(points(2)),
        "psigmf": lambda: (lambda c: [abs(slope), c[0], -abs(slope), c[1]])(points(2)),
    }[kind]()


def _numbers(values: list[float]) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def random_fis(rng: np.random.Generator, name: str) -> str:
    """One random system (mamdani or sugeno) in the FIS format."""
    sugeno = bool(rng.random() < 0.5)
    n_in, n_out = int(rng.integers(1, 4)), int(rng.integers(1, 3))
    methods = {"AndMethod": rng.choice(TNORMS), "OrMethod": rng.choice(SNORMS),  # 'sum': degrees > 1
               "ImpMethod": rng.choice(TNORMS), "AggMethod": rng.choice((*SNORMS, "sum")),
               "DefuzzMethod": rng.choice(SUGENO_DEFUZZ if sugeno else MAMDANI_DEFUZZ)}
    if methods["DefuzzMethod"] in ("mom", "som", "lom"):
        # Their maxima must be exact ties: a plateau clipped (min) or scaled (prod), merged by
        # max.  Other norms put one-ulp noise on a plateau, differently in each engine.
        methods["ImpMethod"], methods["AggMethod"] = rng.choice(("min", "prod")), "max"
    n_rules = int(rng.integers(2, 7))
    lines = ["[System]", f"Name='{name}'", f"Type='{'sugeno' if sugeno else 'mamdani'}'",
             "Version=2.0", f"NumInputs={n_in}", f"NumOutputs={n_out}", f"NumRules={n_rules}",
             *(f"{key}='{value}'" for key, value in methods.items())]
    counts = []
    for section, n in (("Input", n_in), ("Output", n_out)):
        for k in range(1, n + 1):
            low = float(rng.uniform(-10, 10))
            high = low + float(rng.uniform(1, 20))
            m = int(rng.integers(2, 5))
            counts.append(m)
            lines += ["", f"[{section}{k}]", f"Name='{section}-{k}'",
                      f"Range=[{_numbers([low, high])}]", f"NumMFs={m}"]
            names = rng.permutation(NAMES)[:m]
            values = rng.permutation(np.linspace(low, high, 8))[:m]  # distinct constants
            for j in range(m):
                if section == "Input" or not sugeno:
                    kind = str(rng.choice(MFS))
                    params = _params(rng, kind, low, high)
                elif rng.random() < 0.5:
                    kind, params = "constant", [float(values[j])]
                else:
                    kind, params = "linear", [float(c) for c in rng.normal(0, 1, n_in + 1)]
                lines.append(f"MF{j + 1}='{names[j]}':'{kind}',[{_numbers(params)}]")
    lines += ["", "[Rules]"]
    for _ in range(n_rules):
        premise = []
        for i in range(n_in):
            index = int(rng.integers(0, counts[i] + 1)) or (1 if i == 0 else 0)
            code = index + float(rng.choice(PREMISE_HEDGES)) if index else 0.0
            premise.append(-code if rng.random() < 0.25 else code)
        conclusion = []
        for o in range(n_out):
            index = int(rng.integers(1, counts[n_in + o] + 1))
            conclusion.append(index + (float(rng.choice(SUGENO_HEDGES)) if sugeno else 0.0))
        weight = float(rng.choice([1.0, rng.uniform(0.1, 1.0)]))
        lines.append(f"{_numbers(premise)}, {_numbers(conclusion)} ({weight:.6g}) : "
                     f"{int(rng.integers(1, 3))}")
    return "\n".join(lines) + "\n"


def ranges(text: str) -> np.ndarray:
    """The (inputs, 2) ranges of a FIS text's inputs."""
    inputs = re.findall(r"\[Input\d+\][^\[]*?Range\s*=\s*\[([^\]]*)\]", text)
    return np.array([[float(v) for v in found.split()] for found in inputs])
