"""The SRB-MPC baseline (:mod:`.srb_mpc`). The learning baselines (ILC-MPC, PD-type ILC) are in
:mod:`jumpilc_core.ilc`.
"""
