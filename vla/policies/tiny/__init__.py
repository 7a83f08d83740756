"""Tiny TinyVLA-like policy for tests and the CPU demo."""
