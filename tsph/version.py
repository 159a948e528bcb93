"""The package version, one place (summary.json records it)."""
__version__ = "0.1.0"
