"""The resolution's default and valid range: one definition, read by the problem layer
(:class:`granflow.problem.HopperProblem`, which validates it) and the command line
(:mod:`granflow.config`, its ``--help`` line).  No imports, so that ``granflow --help`` loads no NumPy.
"""

#: Intervals along the initial data line when none is given.
DEFAULT_RESOLUTION = 24
#: The smallest and largest resolution accepted.
MIN_RESOLUTION = 4
MAX_RESOLUTION = 4096
