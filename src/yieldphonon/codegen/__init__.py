"""Code generation: SymPy expressions -> plain NumPy (and mpmath) modules.

One generator (:class:`~yieldphonon.codegen.generator.Generator`) owns the
argument order, the joint common-subexpression elimination, the check that
every free symbol is an argument, and the printers. The kernel definitions
(:mod:`~yieldphonon.codegen.kernels`) build their expressions from the
symbolic layer in numerically stable forms:

- 1 - cos x is written 2 sin^2(x/2);
- omega_-^2 = 2 det / (tr + sqrt(disc)), disc = (Lxx - Lyy)^2 + 4 Lxy^2;
- the overlap of a bond is xi = h s - (s^2 - 1)/(s + 1) (s = |R|/a), which
  keeps full relative accuracy when the bond nearly opens;
- fractional powers act on max(xi, 0), so an open contact gives exactly 0;
- the eigenvector has a branch for the degenerate case.

``yieldphonon codegen`` writes the built-in modules into
``yieldphonon/numeric/_generated``; ``yieldphonon codegen --check`` exits
non-zero if any committed module is stale.
"""
