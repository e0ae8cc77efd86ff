"""Subcommands built on the numeric layer (registered by :mod:`yieldphonon.cli`)."""

from __future__ import annotations


def register(sub, finite_float, integer):
    """Add the numeric subcommands to the subparsers ``sub``."""
    return sub
