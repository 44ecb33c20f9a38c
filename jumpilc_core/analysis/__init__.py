"""Why a run ends where it does, from its folder only: the learner's asks against the trials' answers
(:mod:`.response`, ``jumpilc diagnose``) and where the motors clip (:mod:`.saturation`).
"""
