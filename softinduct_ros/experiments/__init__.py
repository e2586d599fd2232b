"""Experiments of the seed: tracking metrics of step protocols and the closed-loop runs (pure)."""
