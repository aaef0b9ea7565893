"""The package version (one place: logs and reports read it without importing the whole package)."""
__version__ = "0.1.0"
