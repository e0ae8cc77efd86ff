"""Code generation: SymPy expressions -> plain NumPy (and mpmath) modules.

One generator (:class:`~yieldphonon.codegen.generator.Generator`) owns the
argument order, the joint common-subexpression elimination, the check that
every free symbol is an argument, and the printers. The kernel specifications
(:mod:`~yieldphonon.codegen.kernels`) are the potential's pair functions in
the gap xi = r_c - r (fractional powers act on max(xi, 0), an open bond gives
exact zeros) and the stable eigen-solvers of symmetric 2x2 and 3x3 matrices.

``yieldphonon codegen`` writes the built-in modules into
``yieldphonon/numeric/_generated``; ``yieldphonon codegen --check``
regenerates them in memory and fails if any committed module differs.
User potentials are compiled into the per-user cache
(:func:`~yieldphonon.codegen.user.compile_potential`).
"""

from yieldphonon.codegen.user import compile_potential

__all__ = ["compile_potential"]
