"""Gymnasium environments of the libration problem."""
