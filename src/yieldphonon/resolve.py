"""The model as users build it: :class:`Model`, which also compiles a user potential's kernels.

:class:`yieldphonon.model.Model` is pure data and never imports the code
generator; this subclass (``yieldphonon.Model``, and what the command line
builds) compiles the kernels of a user potential when the model is resolved
(that step needs SymPy, once per potential: afterwards they load from the
per-user cache without it). Built-in potentials need nothing.
"""

from __future__ import annotations

from yieldphonon.errors import ParameterError
from yieldphonon.model import model as _model

__all__ = ["Model"]


class Model(_model.Model):
    __doc__ = _model.Model.__doc__

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if self.potential.kernel == "user":
            from yieldphonon.model.kernels import pair_kernel

            try:
                pair_kernel(self.potential)  # this process, or the cache (no SymPy)
            except ParameterError:
                from yieldphonon.codegen import compile_potential

                compile_potential(self.potential)
