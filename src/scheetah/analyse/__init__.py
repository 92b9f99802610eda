"""Analyses of trained policies that explain a training result (``scheetah analyse ...``)."""
