"""Which form a model's jacobians (E, J, Bu, Bw) take: the whole residual's (``ca.jacobian``, functions.lin) or
its cut form's local blocks (block_jacobian.py), by a rule on the model's parts and size."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class JacobianForm(Enum):
    """How a model's (E, J, Bu, Bw) are built: WHOLE, ``ca.jacobian`` of the whole residual (functions.lin);
    BLOCKS, the local blocks of its cut form and the chain rule (block_jacobian.py)."""

    WHOLE = "whole"
    BLOCKS = "blocks"


@dataclass(frozen=True)
class JacobianRule:
    """The form a model's jacobians take: BLOCKS for a model with a cut form (exact beams), unless one of its
    aerodynamic parts couples every point (AeroPart.couples_every_point: the panel lattices) and its exact beams
    have ``max_whole_elements`` elements or fewer in all, WHOLE. Measured (CPU, the clamped uniform wing of
    tests/test_control_reversal.py, 6 x 16 vortex-lattice panels, build and one (E, J, Bu) evaluation): 8
    elements blocks 12.0 s / 61 ms, whole 0.9 s / 7.6 ms; 16: 16.3 s / 76 ms, 2.7 s / 19 ms; 32: 18.1 s / 72 ms,
    4.0 s / 25 ms; 64: 15.3 s / 80 ms, 13.6 s / 85 ms (the crossing); with strips alone the blocks are the
    cheaper at every size (16 elements: 0.5 s against 1.2 s)."""

    max_whole_elements: int = 32

    def form(self, model) -> JacobianForm:
        """The form of ``model``'s jacobians (a build.Model)."""
        if model.symbols.blocks is None:
            return JacobianForm.WHOLE
        dense = any(part.couples_every_point for part in model.aero_parts)
        elements = sum(c.n_elements for c in model.spec.components if c.beam == "exact")
        return JacobianForm.WHOLE if dense and elements <= self.max_whole_elements else JacobianForm.BLOCKS
