"""The paper's baselines.

* Open-loop imitation (Aoyama et al. 2023, the paper's "Baseline"): ``height_control="open_loop"`` of the
  ``adaptive_wiping`` policy, trained by ``lerobot-train`` (``configs/train_baseline_open_loop_2.5hz.json``).
* Admittance control ("AC"), Eq. (8): ``height_control="admittance"`` (as written) or
  ``"admittance_stable"`` (our stable variant); nothing to train, so ``python -m
  lerobot_adaptive_wiping.baselines admittance`` builds the checkpoint from a trained policy (whose planar
  motion it reuses).
"""

from .admittance import AdmittanceGains, AdmittanceLaw, stability_limit

__all__ = ["AdmittanceGains", "AdmittanceLaw", "stability_limit"]
