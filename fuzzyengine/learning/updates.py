"""The actor-critic equations (paper eqs. 14, 21-26; Barto, Sutton & Anderson 1983), on arrays.

Every function is pure and batched over ``N`` independent agents.  Shapes: ``M`` learned
actions, ``R`` rules.

- strengths μ, rule traces μ̄: ``(N, R)``
- critic weights v, actor weights ω, eligibilities e: ``(N, M, R)``
- predictions p, reinforcements r, TD errors r̂, actions u: ``(N, M)``

One learning step at time t, after the plant has produced x(t) (the order in which
:mod:`fuzzyengine.learning.loop` calls :mod:`fuzzyengine.learning.learner`):

1. μ(t) = firing strengths at x(t) (inference); r(t) and the failure conditions at x(t).
2. p(t) = G(Σ_n v_mn(t) μ_n(t))                             eq. 22 (0 at a failure if declared)
3. r̂(t) = r(t) + γ p(t) − p(t−1)                             eq. 21 (0 on a trial's first step)
4. v(t+1) = v(t) + β r̂(t) μ̄(t);  ω(t+1) = ω(t) + α r̂(t) e(t)     eqs. 23, 24
   μ̄(t) and e(t) are the traces up to μ(t−1) and u(t−1): the steps being credited.
   p(t−1) for the next step: p(t) as predicted in 2 (eq. 21 literally, ``as_predicted``), or
   G(Σ v(t+1) μ(t)) with the updated critic (``recomputed``: Sutton & Anderson's pole.c, where
   both predictions of a TD error come from the same weights).
5. μ̄(t+1) = λ μ̄(t) + (1 − λ) μ(t)                            eq. 14
   u(t) from ω(t+1) and μ(t): eq. 26 centres, defuzzified, or Barto's threshold unit; plus noise
   e(t+1) = ρ e(t) + (1 − ρ) u(t) μ(t)                         eq. 25
6. the plant applies u(t) and produces x(t+1).
7. where the trial ended at x(t) (a failure, or the world's step limit): that agent's μ̄, e and
   p(t−1) are reset to 0, its plant restarts, and u(t) is discarded; ω and v are kept.

So the action at x(t) already uses the weights corrected by r̂(t), as in pole.c.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray

Mask = NDArray[np.bool_]


def rule_traces(trace: FloatArray, strengths: FloatArray, lam: float) -> FloatArray:
    """Eq. 14: μ̄_n(t+1) = λ μ̄_n(t) + (1 − λ) μ_n(t), the critic's input trace."""
    return lam * trace + (1.0 - lam) * strengths


def weighted_sums(weights: FloatArray, strengths: FloatArray) -> FloatArray:
    """Σ_n w_mn μ_n for each agent and action: ``(N, M, R)`` · ``(N, R)`` → ``(N, M)``."""
    total: FloatArray = np.matmul(weights, strengths[:, :, None])[:, :, 0]
    return total


def bipolar_sigmoid(x: FloatArray, xi: float) -> FloatArray:
    """Eq. 22's G(x) = 2 / (1 + e^(−ξx)) − 1, a squashing onto (−1, 1)."""
    squashed: FloatArray = 2.0 / (1.0 + np.exp(-xi * x)) - 1.0
    return squashed


def predictions(critic: FloatArray, strengths: FloatArray, function: str, xi: float) -> FloatArray:
    """Eq. 22: p_m = G(Σ_n v_mn μ_n) (``bipolar_sigmoid``), or Barto's ACE p_m = Σ_n v_mn μ_n
    (``linear``)."""
    total = weighted_sums(critic, strengths)
    return bipolar_sigmoid(total, xi) if function == "bipolar_sigmoid" else total


def terminal_predictions(prediction: FloatArray, failed: Mask) -> FloatArray:
    """p(t) = 0 where a failure ends the trial (Barto et al.; declared ``failure_prediction:
    zero``): a terminal state has no future, so adding γ·p of the failure state is a bug."""
    return np.where(failed[:, None], 0.0, prediction)


def td_errors(reinforcement: FloatArray, prediction: FloatArray, previous: FloatArray, gamma: float,
              first: Mask) -> FloatArray:
    """Eq. 21: r̂_m(t) = r_m(t) + γ p_m(t) − p_m(t−1).

    ``first`` marks an agent's first step of a trial: there is no p(t−1), so r̂ = 0 (its
    traces are 0 then, so nothing would be learned from it anyway).
    """
    td = reinforcement + gamma * prediction - previous
    return np.where(first[:, None], 0.0, td)


def critic_step(critic: FloatArray, td: FloatArray, trace: FloatArray, beta: float) -> FloatArray:
    """Eq. 23: v_mn(t+1) = v_mn(t) + β r̂_m(t) μ̄_n(t)."""
    return critic + beta * td[:, :, None] * trace[:, None, :]


def actor_step(actor: FloatArray, td: FloatArray, eligibility: FloatArray, alpha: float,
               learnable: Mask) -> FloatArray:
    """Eq. 24: ω_mn(t+1) = ω_mn(t) + α r̂_m(t) e_mn(t), only where ``learnable`` (M, R) is set
    (frozen expert seeds and rules without a consequent for action m keep ω = 0)."""
    return actor + alpha * td[:, :, None] * eligibility * learnable


def eligibility_step(eligibility: FloatArray, signal: FloatArray, strengths: FloatArray,
                     rho: float) -> FloatArray:
    """Eq. 25: e_mn(t+1) = ρ e_mn(t) + (1 − ρ) u_m(t) μ_n(t).

    ``signal`` is u(t) for the ``centres`` mapping and Barto's y(t) = ±1 for ``threshold``.
    """
    return rho * eligibility + (1.0 - rho) * signal[:, :, None] * strengths[:, None, :]


def rule_centres(actor: FloatArray, scale: FloatArray, sharpness: FloatArray,
                 offset: FloatArray) -> FloatArray:
    """Eq. 26: f_mn = ω_mn F_m / (K_m max_l |ω_ml| + |ω_mn|) + g_mn, shape ``(N, M, R)``.

    ``scale`` F and ``sharpness`` K are ``(M,)``; ``offset`` is ``(M, R)``: g_m, or a seed
    rule's given centre.  Where the denominator is 0 (every ω_m· is 0: the formula's 0/0) the
    centre is the offset, as declared by ``zero_weights: offset``.
    """
    magnitude = np.abs(actor)
    denominator = sharpness[None, :, None] * magnitude.max(axis=2, keepdims=True) + magnitude
    positive = denominator > 0.0
    fraction = np.where(positive, actor / np.where(positive, denominator, 1.0), 0.0)
    centres: FloatArray = offset[None, :, :] + scale[None, :, None] * fraction
    return centres


def clip_centres(centres: FloatArray, universe: FloatArray) -> FloatArray:
    """Centres ``(N, M, R)`` clipped into each action's universe ``(M, 2)`` (NaN stays NaN).

    A set centred beyond the universe has no point on its discrete grid (eqs. 12-13): its
    rule's output would be undefined, not merely extreme.
    """
    clipped: FloatArray = np.clip(centres, universe[None, :, 0:1], universe[None, :, 1:2])
    return clipped


def snap_to_zero(values: FloatArray, tolerance: float) -> FloatArray:
    """Values within ``tolerance`` of 0 become exactly 0.

    The centroid of a symmetric output set is ~1e-17, not 0, and eq. 26 is scale-invariant:
    without this guard such round-off alone makes eligibilities and then full-size centres.
    """
    if tolerance <= 0.0:
        return values
    return np.where(np.abs(values) < tolerance, 0.0, values)


def threshold_signal(activation: FloatArray, noise: FloatArray) -> FloatArray:
    """Barto's ASE output y = f(Σ ω μ + noise), f(s) = +1 for s ≥ 0, −1 otherwise."""
    return np.where(activation + noise >= 0.0, 1.0, -1.0)


def linear_schedule(ratio: float, fraction: FloatArray) -> FloatArray:
    """σ(k)/σ(0) = 1 + (ratio − 1) f: a straight line to ``ratio`` = final/σ(0) at f = 1."""
    scale: FloatArray = 1.0 + (ratio - 1.0) * fraction
    return scale


def exponential_schedule(ratio: float, fraction: FloatArray) -> FloatArray:
    """σ(k)/σ(0) = ratio^f: the same factor every step, reaching ``ratio`` at f = 1."""
    scale: FloatArray = np.power(ratio, fraction)
    return scale


SCHEDULES: dict[str, Callable[[float, FloatArray], FloatArray]] = {
    "linear": linear_schedule, "exponential": exponential_schedule}
"""Exploration schedules by their declared ``kind``: (final/σ(0), f = min(k/over_steps, 1)) →
σ(k)/σ(0)."""
