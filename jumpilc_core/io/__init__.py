"""Files: atomic writes and digests (:mod:`.files`), the trial log every trial becomes (:mod:`.trial_log`), and the
readers and writers of what a lab records (:mod:`.mocap`: Motive CSV takes, robot logs, clock alignment).
"""
