"""Bring-up: configuration, multirate batch simulator, metrics and the ``heli`` command."""
