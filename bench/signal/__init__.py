"""Orbit pipeline (integration, speed, orbits), filled by a later issue."""
