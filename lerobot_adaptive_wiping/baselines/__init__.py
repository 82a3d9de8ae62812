"""The paper's baselines (admittance control; open-loop imitation to come)."""

from .admittance import AdmittanceGains, AdmittanceLaw, stability_limit

__all__ = ["AdmittanceGains", "AdmittanceLaw", "stability_limit"]
