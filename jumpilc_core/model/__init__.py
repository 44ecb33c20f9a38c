"""The robot and its world as data: parameters and URDF (:mod:`.robot`), the 2D legs (:mod:`.legs`), the MuJoCo spec
writer (:mod:`.mujoco_spec`), ground, boxes and payload (:mod:`.world`) and the single-rigid-body model the learner
plans with (:mod:`.srb`). One source of truth for robot parameters: ``resources/<robot>.json`` and the URDF.
"""
