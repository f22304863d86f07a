"""The version of tyrefit (the ground floor: every module may import it)."""

__version__ = "0.1.0"
