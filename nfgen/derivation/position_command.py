"""The position command of Section 5.3: its step-size rule and the constants of its line search.

q_{k+1} = q_k - alpha M^-1 D_q phi-bar^T from the measured image, M = D(f o h)^T Hess phi~(z*)
D(f o h) at the measured pose (Hess phi(q*) at the goal).  These belong to the controller, not
to the model space: the kernels of `inverse` and the templates of `position_step` read them
from `POSITION_COMMAND`, the manifest's `paper` block reports them at render time.
"""

from __future__ import annotations

from dataclasses import dataclass

from nfgen.spec.model import Spec
from nfgen.spec.validate.controller import DEFAULT_STEP, STEP_LIMIT


@dataclass(frozen=True)
class PositionCommandSettings:
    """``default_step``: alpha when the spec gives none; near q* every mode of the error then
    shrinks by 1 - alpha per step (5 % after 4 to 5 steps).  ``step_limit``: alpha must be below
    it (2) to settle.  ``margin``: the margin in each box coordinate x_1..x_5 of f (a share of its
    half-width); a step may carry no coordinate further into its margin than it was measured.
    Image noise of 0.3 px moves the measured x_i by up to 0.03 (translation) and 0.2 (the tilts
    x_4, x_5), 99th percentile over D of the committed specs.  ``recovery_band``: the command
    recovers from measured poses as far outside D as the margin (|x_i| < 1 + m_i) and refuses
    poses beyond.  ``trust_radius``: the largest change of any x_1..x_5 one step may predict (the
    measured orientation errs by up to 0.2 rad at 0.3 px, and a step's prediction
    H W(q)^-1 W(q_next) carries that error through the lever arm of the motion).
    ``halvings``: the line search halves the step at most this many times, then holds q."""

    default_step: float = DEFAULT_STEP
    step_limit: float = STEP_LIMIT
    margin: tuple[float, ...] = (0.05, 0.05, 0.05, 0.25, 0.25)
    trust_radius: float = 0.5
    halvings: int = 30

    @property
    def recovery_band(self) -> tuple[float, ...]:
        return tuple(1 + m for m in self.margin)


POSITION_COMMAND = PositionCommandSettings()


def position_step_size(spec: Spec, settings: PositionCommandSettings = POSITION_COMMAND) -> float:
    """alpha of Section 5.3 in the metric M = Hess phi(q*): q_{k+1} - q* = (1 - alpha)(q_k - q*)
    near q*, so the command settles for 0 < alpha < 2 (the validator refuses any other: its
    `controller.step`); the default is 0.5."""
    return settings.default_step if spec.controller.step is None else spec.controller.step


def paper_entries(spec: Spec, settings: PositionCommandSettings = POSITION_COMMAND) -> dict:
    """The position command's entries of the manifest's `paper` block."""
    return {
        "step": position_step_size(spec, settings),
        "step_limit": settings.step_limit,
        "step_metric": "D(f o h)^T Hess phi~(z*) D(f o h) at the measured pose (= Hess phi(q*) at the goal)",
        "step_margin": list(settings.margin),
        "recovery_band": list(settings.recovery_band),
        "trust_radius": settings.trust_radius,
    }
