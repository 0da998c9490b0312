"""Symbolic rigid-body dynamics of the biped: CasADi code over the Pinocchio model."""
