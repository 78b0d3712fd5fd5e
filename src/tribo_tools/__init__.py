"""tribo_tools: the lab's Python tools for the tribo_rig package.

bags (reading rig bags, simulated or recorded), fits (the docs/model.md section 6 fits with their
confidence intervals), analysis (tribo_analyze), sweep and slurm (tribo_sweep), calibration
(tribo_calibrate), plots. SI units inside; nC/g only where a human reads a figure.
"""


class UserError(Exception):
    """Bad input: one message for the user, exit status 1, nothing written half."""
