"""Lattice(...) built directly: exact expression vectors only; numbers are refused in one line that points to
Lattice.custom (they used to fail with AttributeError: 'float' object has no attribute 'names')."""

import numpy as np
import pytest

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.expressions import parse
from yieldphonon.model.lattices import LATTICES, Lattice


@pytest.mark.parametrize("vectors", [
    ((1.0, 0.0), (0.5, 0.8660254037844386)),
    ((1, 0), (0, 1)),
    (("1", "0"), ("0", "1")),
    [[parse("1"), parse("0")], [parse("0"), parse("1")]],  # lists: unhashable, refused too
    np.eye(3),
    ((parse("1"), parse("0")), (parse("0"),)),
    ((parse("1"),),),
    "fcc",
    None,
])
def test_direct_construction_with_numbers_is_refused_pointing_to_custom(vectors):
    with pytest.raises(ParameterError) as e:
        yp.Lattice("mine", vectors)
    assert e.value.name == "lattice" and "Lattice.custom" in str(e.value) and "\n" not in str(e.value)


def test_exact_vectors_and_the_built_ins_still_construct():
    vecs = tuple(tuple(parse(x) for x in r) for r in (("1", "0"), ("1/2", "sqrt(3)/2")))
    lat = Lattice("mine", vecs)
    assert lat.dim == 2 and np.allclose(lat.primitive, LATTICES["triangular"].primitive)
    assert Lattice.custom([[1.0, 0.0], [0.5, 0.8660254037844386]], "mine").dim == 2
    for lat in LATTICES.values():
        assert Lattice(lat.name, lat.vectors, lat.gram, lat.cubic) == lat
