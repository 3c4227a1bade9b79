"""The package's version, in a module of its own: what records it (the robot cache's keys,
a batch's manifest) imports it from here, not from the package that imports everything."""

__all__ = ["__version__"]

__version__ = "0.1.0"
