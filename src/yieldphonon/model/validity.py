"""Placeholder (filled in below)."""


def check_potential(model):
    return None
