"""Example plugin for powdercompact: J2 plasticity with power-law hardening."""
