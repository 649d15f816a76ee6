# SPDX-License-Identifier: GPL-3.0-or-later
"""The Slurm launcher (launch.py), imported by pipelines/sweep.py as slurm.launch."""
